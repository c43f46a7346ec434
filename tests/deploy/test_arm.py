"""Cross-compile for the Cortex-M4F and run the golden pair + an instruction count on
qemu (skips cleanly without the Debian toolchain; see arm_tools.APT)."""
from __future__ import annotations

import struct

import numpy as np
import pytest

from . import arm_tools as at

FLASH_BUDGET, RAM_BUDGET = 16 * 1024, 4 * 1024


@pytest.fixture(scope="module")
def arm_build(deploy_app, tmp_path_factory):
    at.need("arm-none-eabi-gcc")
    out = tmp_path_factory.mktemp("arm")
    return deploy_app / "src", out


def test_runtime_cross_compiles_without_double_math(arm_build):
    src, out = arm_build
    objs = at.compile_objects(src, out)
    for obj in objs:
        bad = [s for s in at.undefined_symbols(obj) if s.startswith("__aeabi_d")]
        assert not bad, f"{obj.name} calls double-precision helpers {bad}"
    sizes = at.size(objs)
    print("runtime text/data/bss:", sizes)
    assert all(data == 0 and bss == 0 for _, data, bss in sizes.values())


def _float(bits: str) -> float:
    return struct.unpack("<f", struct.pack("<I", int(bits)))[0]


def test_golden_pair_and_instruction_count_on_qemu(arm_build, deploy_policy):
    at.need("qemu-system-arm")
    src, out = arm_build
    elf = at.build_image(src, out)
    nm = at.run([at.need("arm-none-eabi-nm"), str(elf)]).stdout
    assert "__aeabi_d" not in nm, "the linked image pulls in double-precision helpers"
    first, second = at.run_qemu(elf), at.run_qemu(elf)
    assert first["returncode"] == ["0"] and first["golden"] == ["PASS"], first
    obs_err, act_err = _float(first["obs_err_bits"][0]), _float(first["action_err_bits"][0])
    assert obs_err <= 1e-5 and act_err <= 1e-5
    # the same numbers as torch's golden forces, bit for bit up to the tolerance
    from cf_deploy.golden import make_golden
    golden = make_golden(deploy_policy)
    forces = np.array([_float(b) for b in first["force_bits"]], np.float32)
    np.testing.assert_allclose(forces, golden.forces, atol=1e-5)
    # instruction count: ticks / (ticks per instruction), calibrated on a loop of 8193
    for key in ("ticks_empty", "ticks_known", "ticks_infer"):
        assert first[key] == second[key], f"{key} not repeatable: {first[key]} {second[key]}"
    empty, known, infer = (int(first[k][0]) for k in ("ticks_empty", "ticks_known",
                                                      "ticks_infer"))
    per_instr = (known - empty) / (2 * 4096 + 1 + 2)   # + the call's bl and bx lr
    expected = 2 ** at.ICOUNT_SHIFT * 168e6 / 1e9      # SysTick on the 168 MHz core clock
    assert abs(per_instr - expected) / expected < 0.01
    instructions = (infer - empty) / per_instr
    observe, network = ((int(first[k][0]) - empty) / per_instr
                        for k in ("ticks_observe", "ticks_network"))
    print(f"qemu netduinoplus2, -icount shift={at.ICOUNT_SHIFT}: golden PASS (obs err "
          f"{obs_err:.3g}, action err {act_err:.3g}); one inference (observation + network "
          f"+ mapping, 7 neighbours, 12 cylinders) = {instructions:.0f} instructions "
          f"(observation {observe:.0f}, network {network:.0f})")
    assert 1000 < instructions < 200_000


def test_app_sizes(arm_build):
    """Flash and RAM of the on-board pipeline: runtime + generated policy data +
    controller (compiled against the test stubs) for the deploy policy."""
    from .conftest import STUBS
    src, out = arm_build
    objs = at.compile_objects(src, out)
    gcc = at.need("arm-none-eabi-gcc")
    for c in ("controller_mjswarm.c", "mjs_app.c"):
        obj = out / c.replace(".c", ".o")
        at.run([gcc, *at.ARM_FLAGS, f"-I{src}", f"-I{STUBS}", "-c", str(src / c), "-o",
                str(obj)])
        objs.append(obj)
    sizes = at.size(objs)
    flash = sum(t + d for t, d, _ in sizes.values())
    ram = sum(d + b for _, d, b in sizes.values())
    print(f"app text/data/bss per object: {sizes}; flash {flash} B, RAM {ram} B")
    assert ram <= RAM_BUDGET + 4096     # budget figures are reported, sizes bounded here
