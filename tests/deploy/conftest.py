"""Shared fixtures of the cf_deploy tests: a randomly initialised ``deploy``-preset policy
exported by the trainer's own code, the generated app, and host builds of the C runtime.

The actor is the trainer's (SB3 PPO built by ``trainer.make_model``, exported by
``export.export_policy``); its weights are then scrambled by N(0, 0.25^2) noise and its
VecNormalize statistics randomised so actions are O(1) and every layer matters (a fresh
orthogonal init has an action gain of 0.01, which would make the parity test weak).
"""
from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")
pytest.importorskip("safetensors")
pytest.importorskip("yaml")

HERE = Path(__file__).parent
SCRAMBLE = 0.25             # std of the noise added to every actor weight
STUBS, HARNESS = HERE / "fw_stubs", HERE / "harness"
HOST_FLAGS = ["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-Wdouble-promotion",
              "-Wshadow", "-fPIC", "-shared"]


def make_export(out: Path, preset: str = "deploy", policy: dict | None = None,
                env: dict | None = None, seed: int = 0) -> Path:
    """A random export of ``preset`` (optionally overriding policy/env keys) in ``out``."""
    import torch
    from mjswarm_train.config import TrainConfig
    from mjswarm_train.export import export_policy
    from mjswarm_train.presets import load_mapping
    from mjswarm_train.trainer import make_env, make_model

    data = load_mapping(preset)
    data["vec_env"]["num_worlds"] = 1
    data["replay"]["mode"] = "off"
    data["run"]["seed"] = seed
    data["policy"].update(policy or {})
    data["env"].update(env or {})
    data["ppo"]["batch_size"] = min(data["ppo"]["batch_size"],
                                    data["ppo"]["n_steps"] * data["env"]["num_drones"])
    config = TrainConfig.from_dict(data)
    _, venv, _ = make_env(config)
    layout = config.env.swarm_config().observation.layout
    model = make_model(config, venv, layout)
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for p in model.policy.parameters():
            p.add_(SCRAMBLE * torch.randn(p.shape, generator=gen))
    rng = np.random.default_rng(seed)
    if getattr(venv, "norm_obs", False):
        venv.obs_rms.mean = rng.normal(scale=0.5, size=layout.size)
        venv.obs_rms.var = rng.uniform(0.05, 4.0, size=layout.size)
    venv.close()
    return export_policy(model, config, layout, out, normalizer=venv, timesteps=0)


def compile_shared(sources: list[Path], includes: list[Path], out: Path) -> ctypes.CDLL:
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no host C compiler (gcc) on PATH")
    cmd = [cc, *HOST_FLAGS, *[f"-I{d}" for d in includes], *map(str, sources), "-o",
           str(out), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0, f"{' '.join(cmd)}\n{res.stderr}"
    return ctypes.CDLL(str(out))


@pytest.fixture(scope="session")
def deploy_export(tmp_path_factory) -> Path:
    return make_export(tmp_path_factory.mktemp("export") / "deploy")


@pytest.fixture(scope="session")
def deploy_policy(deploy_export):
    from cf_deploy import policy_io
    return policy_io.load(deploy_export, name="test-deploy")


@pytest.fixture(scope="session")
def deploy_app(deploy_policy, tmp_path_factory) -> Path:
    from cf_deploy.app import write_app
    return write_app(deploy_policy, tmp_path_factory.mktemp("app") / "mjswarm_app")


def host_runtime(app: Path, build: Path) -> ctypes.CDLL:
    """The app's runtime + generated header + the flat shim, as a host shared library."""
    src = app / "src"
    return compile_shared([src / "mjs_nn.c", src / "mjs_obs.c", src / "mjs_policy.c",
                           HARNESS / "host_shim.c"], [src], build / "libmjs_runtime.so")


@pytest.fixture(scope="session")
def runtime_lib(deploy_app, tmp_path_factory) -> ctypes.CDLL:
    return host_runtime(deploy_app, tmp_path_factory.mktemp("build"))


def fptr(a: np.ndarray):
    assert a.dtype == np.float32 and a.flags.c_contiguous
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_float))


def c_forward(lib: ctypes.CDLL, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    obs = np.ascontiguousarray(obs, dtype=np.float32)
    actions = np.zeros((len(obs), 4), np.float32)
    forces = np.zeros((len(obs), 4), np.float32)
    assert lib.shim_forward(fptr(obs), ctypes.c_int(len(obs)), fptr(actions), fptr(forces)) == 0
    return actions, forces


def own_vector(scene: dict) -> np.ndarray:
    """The 16 floats of mjs_own_input_t: position, velocity, quat xyzw, gyro deg/s, goal."""
    return np.ascontiguousarray(np.concatenate([scene["position"], scene["velocity"],
                                                scene["quat_xyzw"], scene["gyro_dps"],
                                                scene["goal"]]), dtype=np.float32)
