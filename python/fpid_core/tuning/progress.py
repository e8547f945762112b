"""The progress bar of a tuning run: one tqdm line on stderr.

It shows the generation out of the total (and the share done), the evaluations and the best cost so far,
the elapsed time and an estimate of the time left; when the run ends, the line is drawn a last time with
why it stopped, e.g. ``tune 100%|████| 30/30 gen [00:04<00:00, 180 evals, best 0.0123 (maximum number of
generations reached)]``. A resumed run starts the bar at the generation it resumes from.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from tqdm import tqdm


class _Bar(tqdm):
    monitor_interval = 0  # no monitor thread: the bar is redrawn by the run's own updates


class Progress:
    """The bar of one run; ``Progress(total, show=False)`` draws nothing.

    A closed or broken stderr turns the bar off instead of stopping the run.
    """

    def __init__(self, generations: int, show: bool, start_generation: int = 0) -> None:
        self._bar = None
        if show:
            self._bar = self._guard(lambda: _Bar(
                total=generations, initial=start_generation, desc="tune", file=sys.stderr, mininterval=0.1,
                miniters=1, bar_format="{desc} {percentage:3.0f}%|{bar:24}| {n_fmt}/{total_fmt} gen "
                                       "[{elapsed}<{remaining}{postfix}]",
            ))

    def _guard(self, draw: Callable[[], Any]) -> Any:
        try:
            return draw()
        except (OSError, ValueError):
            self._bar = None
            return None

    def update(self, nit: int, nfev: int, best: float, message: str | None = None) -> None:
        """Generation ``nit`` done, ``nfev`` evaluations in all, ``best`` the best cost so far."""
        bar = self._bar
        if bar is None:
            return
        text = f"{nfev} evals, best {best:.4g}" + ("" if message is None else f" ({message})")
        self._guard(lambda: (bar.set_postfix_str(text, refresh=False), bar.update(nit - bar.n)))

    def close(self, nit: int, nfev: int, best: float, message: str) -> None:
        """The last line: the final counts and why the run ended."""
        bar = self._bar
        if bar is None:
            return
        self.update(nit, nfev, best, message)
        self._guard(bar.close)
        self._bar = None
