"""Cross-compiling the runtime for the Crazyflie's STM32F405 and running it on qemu's
netduinoplus2 (a modelled STM32F405). Tests skip when the Debian tools are absent:
apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

QEMU_DIR = Path(__file__).parent / "qemu"
ARM_FLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-Os",
             "-std=c11", "-Wall", "-Wextra", "-Werror", "-Wdouble-promotion",
             "-ffunction-sections", "-fdata-sections"]
ICOUNT_SHIFT = 4          # 2^4 ns of virtual time per instruction
RUNTIME = ("mjs_nn", "mjs_obs", "mjs_policy")
APT = "apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"


def need(tool: str) -> str:
    path = shutil.which(tool)
    if path is None:
        pytest.skip(f"{tool} not found (Debian: {APT})")
    return path


def run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    res = subprocess.run(cmd, capture_output=True, text=True, **kw)
    assert res.returncode == 0, f"{' '.join(cmd)}\n{res.stdout}\n{res.stderr}"
    return res


def compile_objects(src: Path, out: Path, extra: list[str] = ()) -> list[Path]:
    gcc = need("arm-none-eabi-gcc")
    objs = []
    for name in RUNTIME:
        obj = out / f"{name}.o"
        run([gcc, *ARM_FLAGS, *extra, "-c", str(src / f"{name}.c"), "-o", str(obj)])
        objs.append(obj)
    return objs


def size(paths: list[Path]) -> dict[str, tuple[int, int, int]]:
    """{file name: (text, data, bss)} from arm-none-eabi-size (Berkeley format)."""
    res = run([need("arm-none-eabi-size"), *map(str, paths)])
    table = {}
    for line in res.stdout.splitlines()[1:]:
        parts = line.split()
        table[Path(parts[5]).name] = (int(parts[0]), int(parts[1]), int(parts[2]))
    return table


def undefined_symbols(obj: Path) -> list[str]:
    res = run([need("arm-none-eabi-nm"), "-u", str(obj)])
    return [line.split()[-1] for line in res.stdout.splitlines() if line.strip()]


def build_image(src: Path, out: Path) -> Path:
    gcc = need("arm-none-eabi-gcc")
    objs = compile_objects(src, out)
    for c in ("startup.c", "qemu_main.c"):
        obj = out / c.replace(".c", ".o")
        run([gcc, *ARM_FLAGS, f"-I{src}", "-c", str(QEMU_DIR / c), "-o", str(obj)])
        objs.append(obj)
    elf = out / "image.elf"
    run([gcc, *ARM_FLAGS, "-nostartfiles", "-T", str(QEMU_DIR / "link.ld"),
         "-Wl,--gc-sections", *map(str, objs), "-lm", "-lc", "-o", str(elf)])
    return elf


def run_qemu(elf: Path, shift: int = ICOUNT_SHIFT) -> dict[str, list[str]]:
    qemu = need("qemu-system-arm")
    res = subprocess.run([qemu, "-M", "netduinoplus2", "-nographic", "-monitor", "none",
                          "-serial", "none", "-semihosting-config",
                          "enable=on,target=native", "-icount", f"shift={shift}",
                          "-kernel", str(elf)], capture_output=True, text=True, timeout=60)
    values: dict[str, list[str]] = {}
    for key, value in re.findall(r"^(\w+)=(.*)$", res.stdout + res.stderr, flags=re.M):
        values.setdefault(key, []).append(value)
    values["returncode"] = [str(res.returncode)]
    return values
