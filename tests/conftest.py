import os

# Offscreen rendering in tests and CI: no display here.
os.environ.setdefault("MUJOCO_GL", "egl")
