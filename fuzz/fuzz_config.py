"""Coverage-guided fuzzing of the TOML configuration loader (atheris, libFuzzer for Python).

Each input is decoded as text and given to ``fpid_core.cli.config.loads``; an accepted document then goes through
the builders that ``fpid tune`` and ``fpid simulate`` call (``seed``, ``threads``, ``reference()``, ``robot()``,
``disturbance()``, ``controller_kind()``, ``controller_options()``, ``controller()``), each on its own. The target
fails (and libFuzzer saves the input) when any of them raises anything but ``ConfigError``, when a
``ConfigError`` does not start with the source name, when an accepted reference has non-finite samples, or when
the interpreter crashes.

The builders build real paths, so inputs that would ask for a long one (more than about 1e5 samples) are skipped
rather than built; the extremes (1e308, 1e-300, inf, NaN) still go through, as they fail at once. File keys
(``file``, ``fis``, ``gains_from``) are resolved in an empty temporary folder, so no real file is ever read.

Usage (see fuzz/README.md)::

    python fuzz/fuzz_config.py -max_total_time=10       # seeds: the packaged default.toml
    python fuzz/fuzz_config.py WORK_DIR SEED_DIR ... [libFuzzer flags]
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
from pathlib import Path

import atheris

with atheris.instrument_imports(include=["fpid_core.cli.config"]):
    from fpid_core.cli.config import ConfigError, loads

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SEED_FILES = [ROOT / "python" / "fpid_core" / "cli" / "default.toml"]
SOURCE = "<fuzz>"
MAX_SAMPLES = 1e5


def _expensive(cfg) -> bool:
    """True for a reference that would be built with very many samples, or a file key outside the sandbox."""
    for name in ("reference", "controller"):
        sec = cfg.data.get(name)
        if not isinstance(sec, dict):
            continue
        for key in ("file", "fis", "gains_from"):
            v = sec.get(key)
            if isinstance(v, str) and (os.path.isabs(v) or ".." in v or v.startswith("~")):
                return True
    ref = cfg.data.get("reference")
    if not isinstance(ref, dict):
        return False
    reals = {k: float(v) for k, v in ref.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    duration = abs(reals.get("duration", 60.0))
    dt = abs(reals.get("dt", 0.1))
    speed = abs(reals.get("speed", 1.0))
    if not (math.isfinite(duration) and math.isfinite(dt) and dt > 0 and speed > 0):
        return False  # refused or overflowing at once
    # Waypoint paths: length / speed; bound the length by the largest coordinate.
    extent = 0.0
    points = ref.get("points")
    if isinstance(points, list):
        try:
            extent = float(np.nanmax(np.abs(np.asarray(points, dtype=float)))) if points else 0.0
        except (TypeError, ValueError):
            extent = 0.0
    n = max(duration, 4.0 * extent * len(points or []) / speed) / dt
    return math.isfinite(n) and MAX_SAMPLES < n < 1e250


def _check(exc: ConfigError) -> None:
    if not str(exc).startswith(SOURCE + ": "):
        raise AssertionError(f"ConfigError without its source: {exc}") from exc


def TestOneInput(data: bytes) -> None:  # noqa: N802 - atheris' name
    text = data.decode("utf-8", errors="replace")
    try:
        cfg = loads(text, SOURCE)
    except ConfigError as exc:
        _check(exc)
        return
    if _expensive(cfg):
        return

    def attempt(fn, *args):
        try:
            return fn(*args)
        except ConfigError as exc:
            _check(exc)
            return None

    attempt(lambda: cfg.seed)
    attempt(lambda: cfg.threads)
    ref = attempt(cfg.reference)
    if ref is not None and not np.all(np.isfinite(ref.as_array())):
        raise AssertionError("an accepted reference has non-finite samples")
    attempt(cfg.robot, ref)
    attempt(cfg.disturbance)
    attempt(cfg.controller_kind)
    attempt(cfg.controller_options)
    attempt(cfg.controller)
    attempt(cfg.controller, [1.0] * 24)


def main(argv: list[str]) -> None:
    has_corpus = any(not a.startswith("-") for a in argv[1:])
    if not has_corpus:
        work = tempfile.mkdtemp(prefix="fpid-fuzz-config-")
        for f in SEED_FILES:
            (Path(work) / f.name).write_bytes(f.read_bytes())
        argv = [argv[0], work, *argv[1:]]
        print(f"fuzz_config: new inputs go to {work}", file=sys.stderr)
    if not any(a.startswith("-timeout=") for a in argv):
        argv.append("-timeout=20")  # one input taking this long [s] is a hang
    if not any(a.startswith("-dict=") for a in argv):
        argv.append(f"-dict={Path(__file__).resolve().parent / 'config.dict'}")
    # Relative file keys resolve here: an empty folder, so nothing on the machine is read.
    os.chdir(tempfile.mkdtemp(prefix="fpid-fuzz-config-cwd-"))
    atheris.Setup(argv, TestOneInput)
    atheris.Fuzz()


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main(sys.argv)
