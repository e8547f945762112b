"""The search box of a tuning run: the default box of each controller, ``tune``'s ``bounds`` argument, and
the box a recipe searches.

Default search bounds (:func:`default_bounds`)
-----------------------------------------------
``fuzzy_pid`` (24 gains, 6 blocks of ``Ke, Kd, alpha, beta``): ``Ke`` in [0, 5], ``Kd`` in [0, 1], ``alpha``
and ``beta`` in [-5, 5]. The input gains scale errors into the FLC's [-1, 1] universe, so a negative one
only mirrors the rule table and wider ones saturate the inputs on small errors; the output gains may take
either sign because which wheel an error should drive, and in which direction, is what the tuning finds out.
A throwaway prototype found wider boxes (``Ke`` in [0, 20], ``Kd`` in [0, 5], ``alpha, beta`` in [-20, 20])
never left a cost of ~0.07 on the infinity path, while this box reached ~1e-4 (docs/experiments.md: the prototype's bounds).

``pid`` (18 gains, 6 blocks of ``kp, ki, kd``): ``kp`` in [-30, 30], ``ki`` in [-25, 25], ``kd`` in [-5, 5],
the image of the fuzzy box under the fuzzy PI+PD block's linearisation ``Kp = beta Ke + alpha Kd``,
``Ki = alpha Ke``, ``Kd = beta Kd`` (docs/conventions.md), so both controllers search the same linear range.

``kanayama`` (3 gains): ``kx`` in [0, 2 / dt], ``ky`` in [0, 256], ``ktheta`` in [0, 64]. Kanayama's stability
proof needs all three positive; the textbook values are 10, 64, 16 and the box runs to 4 times ``ky`` and
``ktheta``; ``kx`` stops at 2 / dt, beyond which the sampled longitudinal loop ``e1 <- (1 - kx dt) e1`` is
unstable (20 at dt = 0.1 s, 4 at dt = 0.5 s, where the textbook gains diverge).

The ``"literal"`` recipe searches the fuzzy PID in this box, but the PID and Kanayama in the prototype's
(:mod:`.recipes`: the literal setting's search, kp and ki in [-50, 50], ky in [0, 200], ktheta in [0, 30], kx
in [0, 20] at any ``dt``). A recipe with ``bounds="default"``, and ``tune``'s ``bounds`` naming only some
gains, start from this box.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..control.kinds import kind_of
from ..plant.robot import Robot
from . import recipes as _recipes
from .parametrization import SearchBox, flat_bounds
from .recipes import Recipe
from .records import GAIN_NAMES
from .options import choice
from .settings import CONTROLLERS


def default_bounds(controller: str = "fuzzy_pid", robot: Robot | None = None) -> np.ndarray:
    """The default search box of a controller's gains (see the module notes for why).

    Parameters
    ----------
    controller : str
        A registered kind (:data:`fpid_core.control.KINDS`; its ``box``): "fuzzy_pid", "pid", "kanayama", ...
    robot : Robot, optional
        Its ``dt``, which "kanayama" uses (``kx <= 2 / dt``). Default ``Robot()`` (dt = 0.1 s).

    Returns
    -------
    ndarray, shape (n_gains, 2)
        ``(lower, upper)`` per gain, in the order of the controller's gain names.
    """
    name = choice("controller", controller, CONTROLLERS)
    return np.array(kind_of(name).box((robot or Robot()).dt), dtype=float).reshape(-1, 2)


def resolve_bounds(bounds: Any, controller: str, robot: Robot) -> np.ndarray:
    """``tune``'s ``bounds`` argument as the full box, shape (n_gains, 2): None, an array, or a dict by gain
    name or kind (unnamed gains keep :func:`default_bounds`); ValueError / TypeError naming the bad entry."""
    names = GAIN_NAMES[controller]
    b = default_bounds(controller, robot)
    if bounds is None:
        return b
    if isinstance(bounds, Mapping):
        kinds = {n.split("_", 1)[0] for n in names}
        for key in bounds:
            if not isinstance(key, str) or (key not in names and key not in kinds):
                raise ValueError(
                    f"bounds: unknown gain {key!r} for controller {controller!r}; use a gain name "
                    f"({names[0]}, ..., {names[-1]}) or a gain kind applying to every block "
                    f"({', '.join(sorted(kinds))})"
                )
        # A kind ("Ke") sets every block, then full names ("Ke_x_L") override it.
        for key in sorted(bounds, key=lambda k: k in names):
            rows = [i for i, n in enumerate(names) if n == key or n.split("_", 1)[0] == key]
            try:
                pair = np.asarray(bounds[key], dtype=float)
            except (TypeError, ValueError):
                raise TypeError(
                    f"bounds[{key!r}] must be a pair of numbers (lower, upper), got {bounds[key]!r}"
                ) from None
            if pair.shape != (2,):
                raise ValueError(f"bounds[{key!r}] must be a pair (lower, upper), got shape {pair.shape}")
            b[rows] = pair
    else:
        try:
            arr = np.asarray(bounds, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"bounds must be None, an (n_gains, 2) array or a dict by gain name, got {bounds!r}"
            ) from None
        if arr.shape != b.shape:
            raise ValueError(
                f"bounds must have shape ({len(names)}, 2) for controller {controller!r} ({len(names)} gains), "
                f"got shape {arr.shape}"
            )
        b = arr.copy()
    for i, (lo, hi) in enumerate(b):
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"bounds for {names[i]} must be finite, got ({lo}, {hi})")
        if not lo < hi:
            raise ValueError(f"bounds for {names[i]} must satisfy lower < upper, got ({lo}, {hi})")
    return b


def full_box(rec: Recipe, kind: str, rob: Robot) -> np.ndarray:
    """The box of a recipe on the full gains (``bounds`` "default" or a list of pairs), shape (n_gains, 2)."""
    return default_bounds(kind, rob) if rec.bounds == "default" else resolve_bounds(np.array(rec.bounds), kind, rob)


def search_box(rec: Recipe, kind: str, rob: Robot) -> SearchBox:
    """The box a recipe searches for controller ``kind``, in its parametrisation."""
    names = GAIN_NAMES[kind]
    if rec.bounds == "mirrored" or isinstance(rec.bounds, Mapping):
        spec = _recipes.mirrored_bounds() if rec.bounds == "mirrored" else rec.bounds
        if kind in spec:
            per_kind = spec[kind]
        elif rec.parametrization == "mirrored":
            per_kind = kind_of(kind).mirrored  # a kind the recipe does not name keeps its registered box
        else:  # ... its default_bounds on the full gains
            return SearchBox(list(zip(names, default_bounds(kind, rob).tolist())))
        return SearchBox(flat_bounds(kind, rec.parametrization, per_kind, f"recipe {rec.name!r} bounds for {kind}"))
    return SearchBox(list(zip(names, full_box(rec, kind, rob).tolist())))
