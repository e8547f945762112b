"""A C2 piecewise-cubic interpolating spline, written against numpy alone (no scipy at runtime)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _checks

BOUNDARY_CONDITIONS = ("not-a-knot", "natural")


def _solve_tridiagonal(sub: np.ndarray, diag: np.ndarray, sup: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Thomas algorithm for ``sub[i] s[i-1] + diag[i] s[i] + sup[i] s[i+1] = rhs[i]``, rhs of shape (n, k).

    No pivoting: the spline systems built below have positive pivots (interior rows are strictly
    diagonally dominant and the not-a-knot end rows were checked to keep the first and last pivots
    positive), so elimination in order is stable.
    """
    n = diag.size
    c = np.empty(n)
    d = np.empty_like(rhs)
    c[0] = sup[0] / diag[0]
    d[0] = rhs[0] / diag[0]
    for i in range(1, n):
        pivot = diag[i] - sub[i] * c[i - 1]
        c[i] = sup[i] / pivot
        d[i] = (rhs[i] - sub[i] * d[i - 1]) / pivot
    for i in range(n - 2, -1, -1):
        d[i] -= c[i] * d[i + 1]
    return d


class CubicSpline:
    """Piecewise cubic through ``(knots[i], values[i])`` with continuous first and second derivatives.

    Parameters
    ----------
    knots : array_like, shape (n,)
        Strictly increasing abscissae, ``n >= 2``.
    values : array_like, shape (n,) or (n, k)
        Ordinates; a 2-D array interpolates ``k`` columns at once.
    bc : {"not-a-knot", "natural"}
        End conditions. ``"not-a-knot"`` (third derivative continuous at the second and the last-but-one
        knot) reproduces any cubic exactly and is the accurate choice for resampling smooth signals;
        ``"natural"`` (zero second derivative at both ends) is the minimum-curvature interpolant.
        Two knots give the straight line; three knots with not-a-knot give the parabola through them.

    Notes
    -----
    The spline is stored in Hermite form: the unknowns are the slopes ``s[i]`` at the knots, found from
    the tridiagonal system that makes the second derivative continuous at the interior knots.
    Evaluation outside ``[knots[0], knots[-1]]`` extends the end cubics.
    """

    def __init__(self, knots: Any, values: Any, bc: str = "not-a-knot") -> None:
        x = _checks.column("knots", knots)
        y = _checks.float_array("values", values)
        _checks.choice("bc", bc, BOUNDARY_CONDITIONS)
        if x.size < 2:
            raise ValueError(f"knots needs at least 2 entries, got {x.size}")
        if y.ndim not in (1, 2) or y.shape[0] != x.size:
            raise ValueError(f"values must have shape ({x.size},) or ({x.size}, k), got {y.shape}")
        _checks.finite("values", y)
        _checks.strictly_increasing("knots", x)
        self._scalar = y.ndim == 1
        y2 = y.reshape(x.size, -1)
        h = np.diff(x)
        delta = np.diff(y2, axis=0) / h[:, None]
        n = x.size
        if n == 2:
            slopes = np.vstack([delta, delta])
        elif n == 3 and bc == "not-a-knot":
            # Both not-a-knot conditions collapse into one: the single parabola through three points.
            curv = (delta[1] - delta[0]) / (x[2] - x[0])
            slopes = delta[0] + curv * (2.0 * x[:, None] - x[0] - x[1])
        else:
            sub = np.zeros(n)
            diag = np.zeros(n)
            sup = np.zeros(n)
            rhs = np.zeros_like(y2)
            # Interior rows: second derivative continuous at knot i.
            sub[1:-1] = h[1:]
            diag[1:-1] = 2.0 * (h[:-1] + h[1:])
            sup[1:-1] = h[:-1]
            rhs[1:-1] = 3.0 * (h[1:, None] * delta[:-1] + h[:-1, None] * delta[1:])
            if bc == "natural":
                diag[0], sup[0] = 2.0, 1.0
                rhs[0] = 3.0 * delta[0]
                sub[-1], diag[-1] = 1.0, 2.0
                rhs[-1] = 3.0 * delta[-1]
            else:
                # Third derivative continuous at knot 1, with s[2] eliminated through interior row 1.
                span = h[0] + h[1]
                diag[0], sup[0] = h[1], span
                rhs[0] = (h[1] * (3.0 * h[0] + 2.0 * h[1]) * delta[0] + h[0] ** 2 * delta[1]) / span
                # The mirror image at knot n-2.
                span = h[-1] + h[-2]
                sub[-1], diag[-1] = span, h[-2]
                rhs[-1] = (h[-2] * (3.0 * h[-1] + 2.0 * h[-2]) * delta[-1] + h[-1] ** 2 * delta[-2]) / span
            slopes = _solve_tridiagonal(sub, diag, sup, rhs)
        self._x = x
        # Local cubic on interval i: c0 + c1 u + c2 u^2 + c3 u^3 with u = x - knots[i].
        self._c0 = y2[:-1]
        self._c1 = slopes[:-1]
        self._c2 = (3.0 * delta - 2.0 * slopes[:-1] - slopes[1:]) / h[:, None]
        self._c3 = (slopes[:-1] + slopes[1:] - 2.0 * delta) / (h[:, None] ** 2)

    @property
    def knots(self) -> np.ndarray:
        """The abscissae (a read-only view)."""
        view = self._x.view()
        view.flags.writeable = False
        return view

    def __call__(self, x: Any, nu: int = 0) -> np.ndarray:
        """Evaluate the spline (``nu = 0``) or its ``nu``-th derivative (``nu = 1, 2, 3``) at ``x``.

        Returns shape ``x.shape`` for 1-D values, ``x.shape + (k,)`` for ``k`` columns.
        """
        if isinstance(nu, bool) or not isinstance(nu, (int, np.integer)) or not 0 <= nu <= 3:
            raise ValueError(f"nu must be 0, 1, 2 or 3, got {nu!r}")
        xq = _checks.float_array("x", x)
        _checks.finite("x", xq)
        flat = xq.reshape(-1)
        i = np.clip(np.searchsorted(self._x, flat, side="right") - 1, 0, self._x.size - 2)
        u = (flat - self._x[i])[:, None]
        c0, c1, c2, c3 = self._c0[i], self._c1[i], self._c2[i], self._c3[i]
        if nu == 0:
            out = c0 + u * (c1 + u * (c2 + u * c3))
        elif nu == 1:
            out = c1 + u * (2.0 * c2 + u * 3.0 * c3)
        elif nu == 2:
            out = 2.0 * c2 + 6.0 * c3 * u
        else:
            out = 6.0 * c3 + 0.0 * u
        if self._scalar:
            return out[:, 0].reshape(xq.shape)
        return out.reshape(xq.shape + (out.shape[1],))
