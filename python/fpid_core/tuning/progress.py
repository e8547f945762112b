"""The progress bar of a tuning run: one status line on stderr."""

from __future__ import annotations

import math
import sys
import time
from typing import Any


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class _ProgressBar:
    """One status line on a stream, redrawn in place with a carriage return at most every ``interval`` s."""

    def __init__(self, generations: int, stream: Any, start_generation: int = 0, interval: float = 0.1) -> None:
        self.generations, self.stream, self.interval = generations, stream, interval
        self.start_generation = start_generation
        self.t0 = time.perf_counter()
        self.last_draw = -math.inf
        self.width = 0

    def update(self, nit: int, nfev: int, best: float, force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self.last_draw < self.interval and nit < self.generations:
            return
        self.last_draw = now
        frac = min(1.0, nit / self.generations)
        filled = int(round(24 * frac))
        elapsed = now - self.t0
        done = nit - self.start_generation
        eta = elapsed / done * (self.generations - nit) if done > 0 else math.inf
        line = (
            f"tune [{'#' * filled}{'.' * (24 - filled)}] {nit}/{self.generations} gen  {nfev} evals  "
            f"best {best:.4g}  {_duration(elapsed)} elapsed  eta {_duration(eta)}"
        )
        pad = " " * max(0, self.width - len(line))
        self.width = len(line)
        try:
            self.stream.write("\r" + line + pad)
            self.stream.flush()
        except (OSError, ValueError):  # a closed or broken stderr must not stop the run
            pass

    def close(self, message: str) -> None:
        try:
            self.stream.write(f"  ({message})\n")
            self.stream.flush()
        except (OSError, ValueError):
            pass


class Progress:
    """The bar of one run; ``Progress(total, show=False)`` draws nothing."""

    def __init__(self, generations: int, show: bool, start_generation: int = 0) -> None:
        self._bar = _ProgressBar(generations, sys.stderr, start_generation) if show else None

    def update(self, nit: int, nfev: int, best: float) -> None:
        if self._bar is not None:
            self._bar.update(nit, nfev, best)

    def close(self, nit: int, nfev: int, best: float, message: str) -> None:
        if self._bar is not None:
            self._bar.update(nit, nfev, best, force=True)
            self._bar.close(message)
