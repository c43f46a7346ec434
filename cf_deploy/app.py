"""Write the Crazyflie out-of-tree app folder for one validated policy.

Layout of the folder (``out``)::

    Makefile  Kbuild  app-config  README.md
    src/Kbuild  src/controller_mjswarm.c  src/mjs_app.[ch]       (templates)
    src/mjs_nn.[ch]  src/mjs_obs.[ch]  src/mjs_policy.[ch]       (the fixed runtime)
    src/mjs_policy_config.h  src/mjs_policy_data.h               (generated)
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from . import cwriter
from .golden import make_golden
from .policy_io import DeployPolicy

RUNTIME_FILES = ("mjs_nn.h", "mjs_nn.c", "mjs_obs.h", "mjs_obs.c", "mjs_policy.h",
                 "mjs_policy.c")
TEMPLATE_TOP = {"Makefile": "Makefile", "Kbuild": "Kbuild", "app-config": "app-config",
                "README.md": "README.md"}
TEMPLATE_SRC = {"src_Kbuild": "Kbuild", "controller_mjswarm.c": "controller_mjswarm.c",
                "mjs_app.h": "mjs_app.h", "mjs_app.c": "mjs_app.c"}


def package_text(folder: str, name: str) -> str:
    return resources.files("cf_deploy").joinpath(folder, name).read_text()


def runtime_dir() -> Path:
    """The directory of the hand-written C runtime (package data)."""
    return Path(str(resources.files("cf_deploy").joinpath("runtime")))


def write_app(policy: DeployPolicy, out: str | Path, *, max_neighbors: int = 16,
              max_obstacles: int = 32, golden_seed: int = 0) -> Path:
    """Write the app folder into ``out`` (created; existing files overwritten)."""
    if not 1 <= max_neighbors <= 255 or not 1 <= max_obstacles <= 255:
        raise ValueError(f"max_neighbors = {max_neighbors}, max_obstacles = {max_obstacles}; "
                         f"allowed: 1 to 255 each (ids and indices are one byte)")
    root = Path(out)
    src = root / "src"
    src.mkdir(parents=True, exist_ok=True)
    golden = make_golden(policy, golden_seed, max_neighbors, max_obstacles)
    config_text, data_text = cwriter.header(policy, golden, max_neighbors, max_obstacles)
    for name, target in TEMPLATE_TOP.items():
        (root / target).write_text(package_text("templates", name))
    for name, target in TEMPLATE_SRC.items():
        (src / target).write_text(package_text("templates", name))
    for name in RUNTIME_FILES:
        (src / name).write_text(package_text("runtime", name))
    (src / "mjs_policy_config.h").write_text(config_text)
    (src / "mjs_policy_data.h").write_text(data_text)
    return root
