"""Derivative-free optimizers over a box: Yang's firefly and a constriction PSO, both run in C++.

Stage 4 of the data flow; the functions know nothing of robots (any vectorised cost works).
"""

from .optimizers import BUILTIN_FUNCTIONS, OptimizeResult, benchmark_function, firefly, pso

__all__ = ["BUILTIN_FUNCTIONS", "OptimizeResult", "benchmark_function", "firefly", "pso"]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
