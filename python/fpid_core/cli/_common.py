"""What every command shares: exit codes, the one-line error, run metadata."""

from __future__ import annotations

import os
import sys
from importlib import resources
from pathlib import Path
from typing import Any

from .. import _names
from .._version import __version__
from ..rollout import WINDOWS

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class CommandError(Exception):
    """An error to report in one line, without a traceback."""


def output_file(value: str, what: str) -> Path:
    """The ``--out`` of a command that writes one file (``surface``, ``bound``). Every other command's ``--out`` is a
    folder; here an existing folder is refused rather than written beside (``<folder>.png``)."""
    from .._io import output_target

    out = Path(value)
    if out.is_dir():
        raise CommandError(f"--out {value!r} is a folder; this command writes one {what}: give the file's path")
    return output_target(out, "--out")


def default_config_text() -> str:
    """The embedded starting-point configuration (TOML)."""
    return resources.files("fpid_core.cli").joinpath("default.toml").read_text(encoding="utf-8")


def current_option(command: str, option: str, kind: str, value: str) -> str:
    """``value`` of ``--option`` with a 0.1 spelling replaced by its current name, saying so on stderr."""
    new = _names.current(kind, value, warn=False)
    if new != value:
        print(f"fpid {command}: {option} {value} is now {option} {new}; the old name will be refused in fpid 0.3",
              file=sys.stderr)
    return new


def print_metrics(title: str, result: Any) -> None:
    print(title)
    if result.diverged:
        print(f"  diverged at sample {result.diverged_at}")
    elif result.lost:
        print(f"  LOST the path: position error up to {result.metrics['all_samples']['max_position_error']:.3g} m "
              f"(docs/protocol.md, \"Lost runs\")")
    for window in WINDOWS:
        m = result.metrics[window]
        print(
            f"  {window:18s} MSE x {m['mse_x']:.4e}  y {m['mse_y']:.4e}  theta {m['mse_theta']:.4e}"
            f"  path {m['mse_path']:.4e}"
        )


def run_metadata(command: str) -> dict[str, Any]:
    import platform

    import numpy as np

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), cpu)
    except OSError:
        pass
    machine = f"{cpu}, {os.cpu_count()} logical cores" + (f", load {load:.1f} at start" if load is not None else "")
    return {"version": __version__, "numpy": np.__version__, "python": platform.python_version(), "machine": machine,
            "command": command}


def close_figures() -> None:
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")
