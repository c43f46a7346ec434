"""The generated app folder: its files, and its controller compiled on the host against
the firmware stubs (golden check, 100 Hz gating, goal sources, the radio interface)."""
from __future__ import annotations

import ctypes
import struct

import numpy as np

from cf_deploy.reference import env_observation, random_scene
from cf_deploy.cwriter import torch_actions

from .conftest import HARNESS, STUBS, compile_shared, fptr


def test_app_folder_files(deploy_app):
    mk = (deploy_app / "Makefile").read_text()
    assert "CRAZYFLIE_BASE" in mk and "OOT_CONFIG" in mk and "tools/make/oot.mk" in mk
    assert "obj-y += src/" in (deploy_app / "Kbuild").read_text()
    cfg = (deploy_app / "app-config").read_text().split()
    assert "CONFIG_APP_ENABLE=y" in cfg and "CONFIG_CONTROLLER_OOT=y" in cfg
    kbuild = (deploy_app / "src" / "Kbuild").read_text()
    for c in (deploy_app / "src").glob("*.c"):
        assert f"{c.stem}.o" in kbuild
    ctrl = (deploy_app / "src" / "controller_mjswarm.c").read_text()
    for word in ("controllerOutOfTreeInit", "controllerOutOfTreeTest", "RATE_DO_EXECUTE",
                 "RATE_100_HZ", "controlModeForce", "normalizedForces"):
        assert word in ctrl
    assert "CRAZYFLIE_BASE" in (deploy_app / "README.md").read_text()


def _app_lib(app, tmp_path):
    src = app / "src"
    return compile_shared([src / "controller_mjswarm.c", src / "mjs_app.c", src / "mjs_nn.c",
                           src / "mjs_obs.c", src / "mjs_policy.c", HARNESS / "app_driver.c"],
                          [src, STUBS], tmp_path / "libapp.so")


def test_controller_on_host(deploy_app, deploy_policy, tmp_path):
    lib = _app_lib(deploy_app, tmp_path)
    lib.driver_log.restype = ctypes.c_char_p
    lib.controllerOutOfTreeInit()
    assert lib.controllerOutOfTreeTest() == 1
    assert b"PASS" in lib.driver_log()
    rng = np.random.default_rng(3)
    scene = random_scene(rng, 5, 9)
    own = np.ascontiguousarray(np.concatenate([scene["position"], scene["velocity"],
                                               scene["quat_xyzw"], scene["gyro_dps"]]),
                               dtype=np.float32)
    goal = np.ascontiguousarray(scene["goal"], np.float32)
    forces = np.ones(4, np.float32)
    # no goal yet: motors off (this also tells the interface the time: tick 100)
    assert lib.driver_step(fptr(own), fptr(goal), 0, 100, fptr(forces)) == 2
    assert (forces == 0).all()
    for j, row in enumerate(scene["neighbors"]):
        pkt = struct.pack("<BB6f", 1, j, *row)
        assert lib.mjsAppHandlePacket(pkt, len(pkt)) == 0
    for j, row in enumerate(scene["cylinders"]):
        pkt = struct.pack("<BBB3f", 3, j, len(scene["cylinders"]), *row)
        assert lib.mjsAppHandlePacket(pkt, len(pkt)) == 0
    assert lib.mjsAppHandlePacket(b"\x09", 1) == -1
    assert lib.mjsAppHandlePacket(b"\x01\x00", 2) == -1
    # goal from the position setpoint
    assert lib.driver_step(fptr(own), fptr(goal), 1, 110, fptr(forces)) == 2
    obs = env_observation(deploy_policy.obs_config, **scene)
    expected = 0.5 * (np.clip(torch_actions(deploy_policy.actor, obs[None])[0], -1, 1) + 1)
    np.testing.assert_allclose(forces, expected, atol=1e-5)
    # between 100 Hz ticks the output is left alone
    before = forces.copy()
    other = own.copy()
    other[:3] += 1.0
    lib.driver_step(fptr(other), fptr(goal), 1, 111, fptr(forces))
    np.testing.assert_array_equal(forces, before)
    # goal by radio, no setpoint position
    pkt = struct.pack("<B3f", 4, *goal)
    assert lib.mjsAppHandlePacket(pkt, len(pkt)) == 0
    lib.driver_step(fptr(own), fptr(goal), 0, 120, fptr(forces))
    np.testing.assert_allclose(forces, expected, atol=1e-5)
    # neighbours time out after MJS_NEIGHBOR_TIMEOUT_TICKS: then the drone sees none
    lib.driver_step(fptr(own), fptr(goal), 0, 120 + 600, fptr(forces))
    alone = env_observation(deploy_policy.obs_config, **{**scene, "neighbors": np.zeros((0, 6))})
    exp_alone = 0.5 * (np.clip(torch_actions(deploy_policy.actor, alone[None])[0], -1, 1) + 1)
    np.testing.assert_allclose(forces, exp_alone, atol=1e-5)
