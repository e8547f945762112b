"""Sizes and stack use of generated C on a Cortex-M4 (the README's "Deploying" numbers).

Compiles the paper's fuzzy PID (the paper FLC in all six blocks, feed-forward; the gains do not change the code's
size) as exported by fpid_core.codegen, in each form and precision, with Debian's gcc-arm-none-eabi:
``-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os -fstack-usage``, and prints the object's
.text / .data / .bss sizes and the stack use per function (.su files: bytes, and whether it is static).
Single precision is what this FPU computes in hardware; double runs in software.

Run: ``python tools/codegen_cortex_m4.py`` (needs arm-none-eabi-gcc; libnewlib-dev for <math.h>).
"""

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core import codegen

CC = "arm-none-eabi-gcc"
FLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-Os", "-fstack-usage",
         *codegen.STRICT_FLAGS]


def measure(src: codegen.CSource, folder: Path) -> tuple[dict[str, int], list[tuple[str, int, str]]]:
    """(.text, .data, .bss) of the object, and (function, bytes, kind) from its stack-usage file."""
    src.write(folder, force=True)
    obj = folder / f"{src.name}.o"
    subprocess.run([CC, *FLAGS, "-c", str(folder / f"{src.name}.c"), "-o", str(obj)], check=True, cwd=folder)
    out = subprocess.run(["arm-none-eabi-size", "-A", str(obj)], check=True, capture_output=True, text=True).stdout
    sections = {}
    for ln in out.splitlines():
        parts = ln.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            key = next((k for k in (".text", ".data", ".bss", ".rodata") if parts[0].startswith(k)), None)
            if key:
                sections[key] = sections.get(key, 0) + int(parts[1])
    stack = []
    for ln in (folder / f"{src.name}.su").read_text().splitlines():
        where, size, kind = ln.rsplit("\t", 2) if ln.count("\t") >= 2 else (ln, "0", "?")
        stack.append((where.rsplit(":", 1)[-1], int(size), kind))
    return sections, stack


def main() -> int:
    if shutil.which(CC) is None:
        print(f"{CC} not found (Debian: apt-get install gcc-arm-none-eabi libnewlib-dev)")
        return 1
    ctl = fpid_core.FuzzyPID(np.ones(24), feedforward=True)
    version = subprocess.run([CC, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    print(f"{version}; {' '.join(FLAGS[:6])}")
    with tempfile.TemporaryDirectory() as tmp:
        for form, precision in (("exact", "double"), ("exact", "single"), ("table", "single")):
            src = codegen.export_controller(ctl, "ctl", precision, form=form)
            sec, stack = measure(src, Path(tmp))
            # tables live in .rodata (flash), the state in the caller's memory: .data and .bss stay 0
            print(f"FuzzyPID, {form} {precision}: .text {sec.get('.text', 0)} B, .rodata {sec.get('.rodata', 0)} B, "
                  f".data {sec.get('.data', 0)} B, .bss {sec.get('.bss', 0)} B; stack: "
                  + ", ".join(f"{f} {n} B ({k})" for f, n, k in stack))
    return 0


if __name__ == "__main__":
    sys.exit(main())
