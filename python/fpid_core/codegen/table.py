"""A two-input FLC as a lookup table with bilinear interpolation (``form="table"``), for targets too small for the
exact inference.

The table holds the engine's outputs at an ``n0 x n1`` grid of nodes spanning the input ranges; between nodes the
output is interpolated bilinearly and outside the ranges it is the value at the nearest edge (the inputs are
clipped to the ranges). How far that is from the exact FLC is measured at export time over a grid eight times
finer than the table's (at least 801 x 801 points), with the same interpolation in numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _checks
from ..fuzzy import FIS
from ..fuzzy.compiled import refuse_stateful
from . import _c
from .fis import FisSettings

FORMS = ("exact", "table")
# 65 x 65 nodes: the paper FLC's narrow sets (sigma 0.14 on [-1, 1]) leave 0.96 % of its range as the largest
# deviation (1.8 % at 33 x 33), and the table is 33 kB in double, 16.5 kB in float (tools/codegen_tolerances.py).
DEFAULT_GRID = 65


def checked_grid(grid: object) -> tuple[int, int]:
    """``grid`` as (nodes along input 1, along input 2): an int n (n x n) or a pair, each >= 2."""
    if isinstance(grid, (tuple, list)):
        if len(grid) != 2:
            raise ValueError(f"grid must be an integer or a pair of integers, got {_checks.shown(grid)}")
        return (_checks.integer("grid[0]", grid[0], 2), _checks.integer("grid[1]", grid[1], 2))
    n = _checks.integer("grid", grid, 2)
    return (n, n)


def checked_form(form: object) -> str:
    return _checks.choice("form", form, FORMS)


@dataclass(frozen=True)
class Table:
    """The nodes and values of a lookup-table FLC, and its measured deviation from the exact one."""

    lo: tuple[float, float]
    hi: tuple[float, float]
    values: np.ndarray  # (n0, n1): the engine's output at the nodes
    deviation: float  # max |table - exact| over the dense grid of the input ranges
    dense: tuple[int, int]  # the dense grid's size

    @classmethod
    def of(cls, fis: FIS, settings: FisSettings, grid: tuple[int, int]) -> Table:
        if fis.n_inputs != 2 or fis.n_outputs != 1:
            raise ValueError(f"form 'table' needs a FIS with 2 inputs and 1 output; '{fis.name}' has "
                             f"{fis.n_inputs} inputs and {fis.n_outputs} outputs")
        refuse_stateful(fis, "a lookup table")
        lo = (fis.inputs[0].range[0], fis.inputs[1].range[0])
        hi = (fis.inputs[0].range[1], fis.inputs[1].range[1])
        nodes = [np.linspace(lo[i], hi[i], grid[i]) for i in range(2)]
        X = np.stack(np.meshgrid(*nodes, indexing="ij"), axis=-1).reshape(-1, 2)
        values = np.asarray(fis.evaluate(X, settings.samples, settings.sampling), dtype=float).reshape(grid)
        dense = (max(801, 8 * (grid[0] - 1) + 1), max(801, 8 * (grid[1] - 1) + 1))
        D = np.stack(np.meshgrid(np.linspace(lo[0], hi[0], dense[0]), np.linspace(lo[1], hi[1], dense[1]),
                                 indexing="ij"), axis=-1).reshape(-1, 2)
        t = cls(lo, hi, values, 0.0, dense)
        exact = np.asarray(fis.evaluate(D, settings.samples, settings.sampling), dtype=float)
        return cls(lo, hi, values, float(np.max(np.abs(t.interpolate(D) - exact))), dense)

    @property
    def grid(self) -> tuple[int, int]:
        return int(self.values.shape[0]), int(self.values.shape[1])

    def _steps(self, x: np.ndarray, i: int) -> np.ndarray:
        n = self.grid[i]
        u = (x - self.lo[i]) * ((n - 1) / (self.hi[i] - self.lo[i]))
        return np.clip(u, 0.0, n - 1)

    def interpolate(self, X: np.ndarray) -> np.ndarray:
        """What the generated table code computes, in double (NaN inputs give NaN)."""
        X = np.asarray(X, dtype=float)
        u, v = self._steps(X[:, 0], 0), self._steps(X[:, 1], 1)
        bad = np.isnan(u) | np.isnan(v)
        u, v = np.where(bad, 0.0, u), np.where(bad, 0.0, v)
        i = np.minimum(u.astype(int), self.grid[0] - 2)
        j = np.minimum(v.astype(int), self.grid[1] - 2)
        s, t = u - i, v - j
        T = self.values
        y = (1 - s) * ((1 - t) * T[i, j] + t * T[i, j + 1]) + s * ((1 - t) * T[i + 1, j] + t * T[i + 1, j + 1])
        return np.where(bad, np.nan, y)

    def describe(self) -> str:
        return (f"Lookup table of {self.grid[0]} x {self.grid[1]} nodes over the input ranges, bilinear between them, "
                f"inputs clipped to the ranges; max deviation from the exact FLC over a {self.dense[0]} x "
                f"{self.dense[1]} grid of the ranges: {self.deviation:.3g}.")


def table_chunk(table: Table, prefix: str, real: _c.Real, public: bool) -> str:
    """C source of the table and of ``int PREFIX_eval(const R in[2], R out[1])`` (static unless ``public``)."""
    R, P = real.type, prefix
    n0, n1 = table.grid
    one, zero = real.lit(1.0), real.lit(0.0)
    rows = ",\n    ".join("{" + real.array(r) + "}" for r in table.values)
    axes = []
    for i, n in enumerate((n0, n1)):
        lo, scale = real.lit(table.lo[i]), real.lit((n - 1) / (table.hi[i] - table.lo[i]))
        axes.append(f"""    u[{i}] = (in[{i}] - {lo}) * {scale}; /* in grid steps */
    if (isnan(u[{i}])) {{
        out[0] = u[{i}]; /* NaN in, NaN out */
        return 0;
    }}
    u[{i}] = u[{i}] < {zero} ? {zero} : u[{i}] > {real.lit(n - 1)} ? {real.lit(n - 1)} : u[{i}];
    k[{i}] = (int)u[{i}] > {n - 2} ? {n - 2} : (int)u[{i}];
    f[{i}] = u[{i}] - ({R})k[{i}];""")
    return f"""static const {R} {P}_table[{n0}][{n1}] = {{
    {rows}
}};

{'' if public else 'static '}int {P}_eval(const {R} in[2], {R} out[1])
{{
    {R} u[2], f[2];
    int k[2];
{chr(10).join(axes)}
    out[0] = ({one} - f[0]) * (({one} - f[1]) * {P}_table[k[0]][k[1]] + f[1] * {P}_table[k[0]][k[1] + 1]) +
             f[0] * (({one} - f[1]) * {P}_table[k[0] + 1][k[1]] + f[1] * {P}_table[k[0] + 1][k[1] + 1]);
    return 0;
}}
"""
