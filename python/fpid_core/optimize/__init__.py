"""Derivative-free optimizers over a box: Yang's firefly and a constriction PSO, both run in C++.

Stage 4 of the data flow; the functions know nothing of robots (any vectorised cost works).
"""

from .optimizers import BUILTIN_FUNCTIONS, OptimizeResult, benchmark_function, firefly, pso

__all__ = ["BUILTIN_FUNCTIONS", "OptimizeResult", "benchmark_function", "firefly", "pso"]
