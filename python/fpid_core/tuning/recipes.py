"""Tuning recipes: how :func:`fpid_core.tune` searches, as data selectable by name.

A :class:`Recipe` says everything a tuning run decides besides the reference and the robot: how the gains
are parametrised, the search box, feed-forward on or off, the optimizer stages, the cost, and how the
robot's limits are respected. :data:`RECIPES` holds the named ones:

- ``"default"``: good by default on any path (what ``tune(reference)`` uses when no bounds or optimizer
  options are given). Gains mirrored between the wheels with the signs each loop needs, log-scaled bounds
  from the linearised gains, feed-forward of the reference wheel speeds, a firefly search on the normalised
  box then a PSO polish in a box shrunk around the firefly's best, and a cost over the nominal start and an
  offset start with a smoothness term in units of the reference wheel speeds' own total variation.
  Designed on the paper's infinity and star paths, a slow circle of radius 2 m and a two-segment waypoint
  spline (``DESIGN_PATHS``); never tuned on the test paths of ``tests/test_recipe.py``.
- ``"literal"``: the paper-literal run (0.1 called it ``"paper"``), what ``tune()`` always did: 24 free gains in :func:`default_bounds`,
  Yang's firefly (20 x 1000, raw distances), raw ``mse_x + mse_y + mse_theta``, no feed-forward.
- ``"protocol"``: what ``fpid reproduce`` tunes with (``protocol.toml``: the ``"best"`` setting of
  :mod:`fpid_core.experiments` with the protocol's stages and smoothness), applied to the user's path: the
  cell weights are unit ones, since ``paper_ratio`` needs the paper's tables, which only exist for its two
  paths. So on a user path its smoothness term (0.1 per reference total variation) outweighs MSE cells of
  order 1e-3 m^2 that the protocol's paper-ratio weights would have scaled to order 1: it favours smooth
  commands far more than on the paper's paths. The reference total variation is counted from rest here
  (:func:`reference_total_variation`), the protocol's from the first sample.

This module also owns the pieces the recipes share with :mod:`fpid_core.experiments`: the mirrored
parametrisation (:func:`expand_gains`), log-scaled boxes and the staged optimizer run (:func:`run_stages`).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .. import _libm, _names, optimize

__all__ = ["DESIGN_PATHS", "RECIPES", "Recipe", "expand_gains", "get_recipe", "run_stages"]

PARAMETRIZATIONS = ("full", "mirrored")
LOOPS = ("x", "y", "theta")
FUZZY_GAINS = ("Ke", "Kd", "alpha", "beta")
PID_GAINS = ("kp", "ki", "kd")
# Sign of each block's output needed for a positive error, blocks (x,L),(x,R),(y,L),(y,R),(theta,L),(theta,R)
# under the paper wheel sign: x pushes both wheels forward, y and theta turn left with vL > vR.
BLOCK_SIGN = (1.0, 1.0, 1.0, -1.0, 1.0, -1.0)
# The paper FLC's output falls with E and CE (slope about -1 at the origin), so its alpha and beta carry
# the opposite sign.
FLC_SLOPE_SIGN = -1.0

#: The paths the ``"default"`` recipe's choices were made on (the test paths are disjoint from these).
DESIGN_PATHS = ("infinity (paper)", "star (paper)", "circle r = 2 m at 0.3 m/s", "waypoints (0,0) (2,1) (4,0)")


def _loops(gains: tuple[str, ...], ranges: list[list[Any]]) -> dict[str, dict[str, list[Any]]]:
    return {loop: dict(zip(gains, copy.deepcopy(r))) for loop, r in zip(LOOPS, ranges)}


#: Magnitudes per loop of the mirrored parametrisation (signs come from the mirroring), the ``"best"``
#: setting's box: x and theta are near a velocity-form PI (beta small, Kd ~ Ke dt, alpha Ke ~ 1/dt^2 for x
#: and ~ L/dt^2 for theta); y is wide open.
MIRRORED_BOUNDS: dict[str, Any] = {
    "fuzzy_pid": _loops(FUZZY_GAINS, [
        [[0.1, 10.0, "log"], [1e-3, 1.0, "log"], [1.0, 1000.0, "log"], [1e-3, 10.0, "log"]],
        [[1e-2, 100.0, "log"], [1e-4, 10.0, "log"], [1e-3, 1000.0, "log"], [1e-3, 100.0, "log"]],
        [[0.05, 5.0, "log"], [1e-3, 1.0, "log"], [1.0, 1000.0, "log"], [1e-3, 10.0, "log"]],
    ]),
    "pid": _loops(PID_GAINS, [
        [[1e-2, 100.0, "log"], [1e-3, 1000.0, "log"], [1e-4, 10.0, "log"]],
        [[1e-2, 100.0, "log"], [1e-3, 1000.0, "log"], [1e-4, 10.0, "log"]],
        [[1e-2, 10.0, "log"], [1e-3, 100.0, "log"], [1e-4, 1.0, "log"]],
    ]),
    "kanayama": {"kx": [0.0, 20.0], "ky": [0.0, 200.0], "ktheta": [0.0, 30.0]},
}



def _default_bounds() -> dict[str, Any]:
    # With the reference wheel speeds fed forward, the x and theta loops need far less integral action than
    # without (the "best" box's alpha floor of 1 was where the tuning stopped on the star): alpha opens
    # down to 1e-3; everything else is the "best" box.
    b = copy.deepcopy(MIRRORED_BOUNDS)
    for loop in ("x", "theta"):
        b["fuzzy_pid"][loop]["alpha"] = [1e-3, 1000.0, "log"]
    return b


# ---------------------------------------------------------------------------------------------- parametrisation


def flat_bounds(kind: str, parametrization: str, bounds: Mapping[str, Any], where: str) -> list[tuple[str, Any]]:
    """(name, bound) per searched coordinate, in the order :func:`expand_gains` reads them.

    Raises
    ------
    ValueError
        ``"<where>: must give every gain ..."`` when ``bounds`` misses one.
    """
    if kind == "kanayama":
        return [(g, bounds[g]) for g in ("kx", "ky", "ktheta")]
    names = FUZZY_GAINS if kind == "fuzzy_pid" else PID_GAINS
    try:
        if parametrization == "mirrored":
            return [(f"{g}_{loop}", bounds[loop][g]) for loop in LOOPS for g in names]
        blocks = ("x_L", "x_R", "y_L", "y_R", "theta_L", "theta_R")
        return [(f"{g}_{b}", bounds[g]) for b in blocks for g in names]
    except (KeyError, TypeError):
        per = "per loop x, y, theta" if parametrization == "mirrored" else "once"
        raise ValueError(f"{where}: must give every gain of {names} ({per})") from None


def expand_gains(kind: str, parametrization: str, params: Any) -> np.ndarray:
    """Map searched coordinates (rows) to the controller's gain vectors.

    Parameters
    ----------
    kind : {"fuzzy_pid", "pid", "kanayama"}
    parametrization : {"full", "mirrored"}
    params : array_like, shape (m, d) or (d,)
        ``d`` = 24 / 18 / 3 for ``"full"``; 12 (Ke, Kd, alpha, beta per loop x, y, theta) or 9 (kp, ki, kd
        per loop) for ``"mirrored"``, magnitudes.

    Returns
    -------
    ndarray, shape (m, n_gains)
    """
    p = np.atleast_2d(np.asarray(params, dtype=float))
    if parametrization == "full" or kind == "kanayama":
        return p
    per = 4 if kind == "fuzzy_pid" else 3
    if p.shape[1] != 3 * per:
        raise ValueError(f"params must have {3 * per} columns for mirrored {kind}, got {p.shape[1]}")
    out = np.empty((p.shape[0], 6 * per))
    for j in range(3):
        for w in range(2):
            b = 2 * j + w
            s = BLOCK_SIGN[b]
            blk = p[:, per * j: per * (j + 1)].copy()
            if kind == "fuzzy_pid":
                blk[:, 2:4] *= s * FLC_SLOPE_SIGN  # alpha, beta carry the sign; Ke, Kd stay >= 0
            else:
                blk *= s
            out[:, per * b: per * (b + 1)] = blk
    return out


class SearchBox:
    """The box an optimizer searches: ``[lo, hi]`` bounds, the log-scaled ones searched in log10.

    Parameters
    ----------
    flat : sequence of (name, bound)
        As :func:`flat_bounds` returns; a bound is ``[lo, hi]`` or ``[lo, hi, "log"]``.
    """

    def __init__(self, flat: Sequence[tuple[str, Any]]) -> None:
        self.names = [n for n, _ in flat]
        lo = np.array([float(b[0]) for _, b in flat])
        hi = np.array([float(b[1]) for _, b in flat])
        self.log = np.array([len(b) == 3 and b[2] == "log" for _, b in flat])
        self.lo = np.where(self.log, _libm.log10(np.where(self.log, lo, 1.0)), lo)
        self.hi = np.where(self.log, _libm.log10(np.where(self.log, hi, 1.0)), hi)

    def params(self, z: np.ndarray) -> np.ndarray:
        """Searched coordinates -> parameters (rows)."""
        z = np.atleast_2d(z)
        return np.where(self.log, _libm.exp10(z), z)


class CostSum:
    """The sum of several population costs (each a callable on gain rows), e.g. one per scenario.

    Parameters
    ----------
    parts : sequence of callable
        ``part(gains) -> costs``, e.g. :class:`~fpid_core.PopulationCost` objects.
    """

    def __init__(self, parts: Sequence[Callable[[np.ndarray], np.ndarray]]) -> None:
        if not parts:
            raise ValueError("parts must not be empty")
        self.parts = list(parts)

    def __call__(self, gains: Any) -> np.ndarray:
        """Costs of the rows of ``gains``: the parts' costs, summed in order."""
        total = self.parts[0](gains)
        for p in self.parts[1:]:
            total = total + p(gains)
        return total

    def searched(self, kind: str, parametrization: str, box: SearchBox) -> Callable[[np.ndarray], np.ndarray]:
        """The cost as a function of the searched coordinates of ``box`` (rows)."""

        def cost(z: np.ndarray) -> np.ndarray:
            return self(expand_gains(kind, parametrization, box.params(z)))

        return cost


def run_stages(
    cost: Callable[[np.ndarray], np.ndarray],
    box: SearchBox,
    stages: Sequence[Mapping[str, Any]],
    seeds: Sequence[int],
    callback: Callable[[Any], Any] | None = None,
) -> dict[str, Any]:
    """Run optimizer stages one after the other on ``cost`` (vectorised, on searched coordinates).

    A stage with ``shrink`` searches the box ``best +- shrink * (hi - lo)`` (clipped to the box) around the
    best point so far; the others search the whole box.

    Parameters
    ----------
    cost : callable
        ``cost(Z) -> costs`` for rows of searched coordinates.
    box : SearchBox
    stages : sequence of dict
        ``{"optimizer": "firefly" | "pso", "shrink": optional, **options of that optimizer}``.
    seeds : sequence of int
        One per stage.
    callback : callable, optional
        Passed to every stage's optimizer.

    Returns
    -------
    dict
        ``best_z``, ``best_f``, ``history`` (per generation over all stages), ``nfev``, ``nit``, ``message``
        (the last stage's), ``nan_count`` and ``stages`` (``optimizer, fun, nfev, seed, generations, time_s`` each).

    Raises
    ------
    KeyboardInterrupt
        When Ctrl-C stopped a stage (the optimizer returns early): the whole run stops, not just the stage.
    """
    best_z, best_f = None, math.inf
    history: list[float] = []
    nfev = nit = nan_count = 0
    message = ""
    stage_log = []
    for k, st in enumerate(stages):
        st = dict(st)
        opt = st.pop("optimizer")
        shrink = st.pop("shrink", None)
        if shrink is not None and best_z is not None:
            w = float(shrink) * (box.hi - box.lo)
            bounds = np.column_stack([np.maximum(box.lo, best_z - w), np.minimum(box.hi, best_z + w)])
        else:
            bounds = np.column_stack([box.lo, box.hi])
        run = optimize.firefly if opt == "firefly" else optimize.pso
        ts = time.perf_counter()
        res = run(cost, bounds, vectorized=True, seed=seeds[k], callback=callback, **st)
        if res.message == "interrupted":
            raise KeyboardInterrupt
        nfev += int(res.nfev)
        nit += int(res.nit)
        nan_count += int(res.get("nan_count", 0))
        message = res.message
        history.extend(float(h) for h in res.history)
        if best_z is None or res.fun < best_f:
            best_z, best_f = np.asarray(res.x, dtype=float), float(res.fun)
        stage_log.append({"optimizer": opt, "fun": float(res.fun), "nfev": int(res.nfev), "seed": int(seeds[k]),
                          "generations": len(res.history), "time_s": time.perf_counter() - ts})
        if message == "stopped by callback":
            break
    return {"best_z": best_z, "best_f": best_f, "history": history, "nfev": nfev, "nit": nit, "message": message,
            "nan_count": nan_count, "stages": stage_log}


# ---------------------------------------------------------------------------------------------- recipes

OPTIMIZERS = ("firefly", "pso")
BOUNDS = ("default", "mirrored")
SMOOTHNESS_UNITS = ("reference_tv", "raw")
LIMITS = ("simulated",)


def _stage_tuple(stages: Any) -> tuple[dict[str, Any], ...]:
    if isinstance(stages, (str, Mapping)) or not isinstance(stages, Sequence) or not stages:
        raise ValueError(f"recipe stages must be a non-empty sequence of dicts, got {stages!r}")
    out = []
    for k, st in enumerate(stages):
        if not isinstance(st, Mapping) or st.get("optimizer") not in OPTIMIZERS:
            raise ValueError(f"recipe stages[{k}].optimizer must be one of {', '.join(OPTIMIZERS)}, got {st!r}")
        sh = st.get("shrink")
        if sh is not None and (isinstance(sh, bool) or not isinstance(sh, (int, float)) or not 0 < sh <= 1):
            raise ValueError(f"recipe stages[{k}].shrink must be in (0, 1], got {sh!r}")
        out.append(dict(st))
    return tuple(out)


@dataclasses.dataclass(frozen=True)
class Recipe:
    """How :func:`fpid_core.tune` searches: every choice besides the reference, the robot and the seed.

    Parameters
    ----------
    name : str
        Its name in :data:`RECIPES` (or a label of your own).
    description : str
        One line, saved with the result.
    parametrization : {"full", "mirrored"}
        ``"full"``: the controller's own gain vector. ``"mirrored"``: one gain set per error loop copied to
        the L and R blocks with the sign each loop needs (:func:`expand_gains`): 12 fuzzy gains, 9 PID.
    bounds : {"default", "mirrored"}, dict or list of [lo, hi]
        ``"default"``: :func:`fpid_core.tuning.default_bounds` (full parametrisation). ``"mirrored"``:
        :data:`MIRRORED_BOUNDS` (log-scaled magnitudes per loop). A dict: per controller kind, bounds shaped
        like :data:`MIRRORED_BOUNDS`' (``[lo, hi]`` or ``[lo, hi, "log"]``). A list: one ``[lo, hi]`` per
        gain.
    feedforward : bool
        Feed the reference wheel speeds forward (fuzzy PID and PID; Kanayama always uses them).
    stages : sequence of dict
        Optimizer runs one after the other (see :func:`run_stages`): ``optimizer``, an optional ``shrink``,
        and that optimizer's options (``n``, ``generations``, ...; the optimizer's defaults otherwise).
    offset_start : (float, float) or None
        ``(lateral [m], heading [rad])``: tune on the nominal start and on a start shifted this far to the
        left of the first reference pose and turned this much, so the gains also recover from a start off
        the path. Only added when ``tune`` gets a single plain reference. None: the nominal start only.
    offset_weight : float
        Weight of the offset-start scenario's cost relative to the nominal one's.
    window, weights, cell_scale, effort, divergence_cost, runaway_bound
        Cost options of :class:`~fpid_core.PopulationCost`.
    smoothness : float
        Weight on the total variation of the commands.
    smoothness_units : {"reference_tv", "raw"}
        ``"reference_tv"``: ``smoothness`` is in units of the total variation of the scenario's own
        reference wheel speeds counted from rest (:func:`reference_total_variation`), so commands varying as
        much as the reference's cost ``smoothness`` on any path. ``"raw"``: the plain weight.
    limits : {"simulated"}
        How the robot's wheel-speed and acceleration limits are respected: every rollout of the cost runs
        through them (the optimizer sees what saturation does), and the result warns when the commands sit
        at the speed limit too often (:data:`SATURATION_SHARE`).
    """

    name: str
    description: str = ""
    parametrization: str = "full"
    bounds: Any = "default"
    feedforward: bool = False
    stages: Any = ({"optimizer": "firefly"},)
    offset_start: Any = None
    offset_weight: float = 1.0
    window: str = "after_first_update"
    weights: Any = (1.0, 1.0, 1.0)
    cell_scale: str = "linear"
    smoothness: float = 0.0
    smoothness_units: str = "reference_tv"
    effort: float = 0.0
    divergence_cost: float = math.inf
    runaway_bound: float = 1e6
    limits: str = "simulated"

    def __post_init__(self) -> None:
        for field, options in (("parametrization", PARAMETRIZATIONS), ("smoothness_units", SMOOTHNESS_UNITS),
                               ("limits", LIMITS)):
            value = getattr(self, field)
            if value not in options:
                raise ValueError(f"recipe {field} must be one of {', '.join(options)}, got {value!r}")
        b = self.bounds
        if isinstance(b, str):
            if b not in BOUNDS:
                raise ValueError(
                    f"recipe bounds must be one of {', '.join(BOUNDS)}, a dict per controller kind or a list of "
                    f"[lo, hi], got {b!r}"
                )
        elif isinstance(b, Mapping):
            object.__setattr__(self, "bounds", copy.deepcopy(dict(b)))
        else:
            object.__setattr__(self, "bounds", tuple(tuple(float(v) for v in pair) for pair in b))
        if self.parametrization == "mirrored" and b == "default":
            raise ValueError("recipe bounds 'default' are full gains; a mirrored recipe needs bounds='mirrored'")
        if not isinstance(self.feedforward, (bool, np.bool_)):
            raise TypeError(f"recipe feedforward must be True or False, got {self.feedforward!r}")
        object.__setattr__(self, "stages", _stage_tuple(self.stages))
        if self.offset_start is not None:
            off = tuple(float(v) for v in self.offset_start)
            if len(off) != 2 or not all(math.isfinite(v) for v in off):
                raise ValueError(f"recipe offset_start must be (lateral, heading) or None, got {self.offset_start!r}")
            object.__setattr__(self, "offset_start", off)
        object.__setattr__(self, "weights", tuple(float(w) for w in self.weights))
        for field in ("offset_weight", "smoothness", "effort"):
            v = getattr(self, field)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v >= 0):
                raise ValueError(f"recipe {field} must be a finite number >= 0, got {v!r}")

    def to_record(self) -> dict[str, Any]:
        """A JSON-ready dict; :meth:`from_record` reads it back."""
        rec = dataclasses.asdict(self)
        rec["stages"] = [dict(s) for s in self.stages]
        return rec

    @classmethod
    def from_record(cls, record: Mapping[str, Any]) -> Recipe:
        """The recipe a :meth:`to_record` dict (e.g. ``result.settings["recipe"]``) describes."""
        rec = dict(record)
        for key in ("divergence_cost", "runaway_bound"):
            if isinstance(rec.get(key), str):  # a saved +inf
                rec[key] = float(rec[key])
        return cls(**rec)

    def replace(self, **changes: Any) -> Recipe:
        """A copy with ``changes`` (e.g. ``stages=...`` for another budget)."""
        return dataclasses.replace(self, **changes)


def reference_total_variation(v_left: Any, v_right: Any) -> float:
    """Total variation of reference wheel speeds counted from rest: ``sum |u_k - u_{k-1}|``, ``u_{-1} = 0``.

    Counting from rest keeps it positive on a straight line at constant speed, where the commands' only
    unavoidable change is the start.
    """
    u = np.column_stack([np.asarray(v_left, dtype=float), np.asarray(v_right, dtype=float)])
    return float(np.sum(np.abs(u[0])) + np.sum(np.abs(np.diff(u, axis=0))))


def _protocol_recipe() -> Recipe:
    # Read from protocol.toml, so the recipe is whatever `fpid reproduce` runs, never a copy of it.
    from importlib import resources

    try:
        import tomllib
    except ModuleNotFoundError:  # pragma: no cover - Python < 3.11
        import tomli as tomllib

    proto = tomllib.loads(resources.files("fpid_core.paper").joinpath("protocol.toml").read_text(encoding="utf-8"))
    cost, tuning = proto["cost"], proto["tuning"]
    return Recipe(
        name="protocol",
        description=f"fpid reproduce: setting {tuning['setting']!r} (mirrored, log bounds), feed-forward, "
                    "firefly then a PSO polish, smoothness in units of the reference's total variation",
        parametrization="mirrored",
        bounds="mirrored",
        feedforward=all(proto["controllers"][p].endswith("_ff") for p in ("infinity", "star")),
        stages=tuple(tuning["stages"]),
        window=cost["window"],
        smoothness=float(cost["smoothness"]),
        divergence_cost=float(cost["divergence_cost"]),
        runaway_bound=float(cost["runaway_bound"]),
    )


#: The named recipes (see the module notes).
RECIPES: dict[str, Recipe] = {
    "default": Recipe(
        name="default",
        description="good by default on any path: mirrored loops, log bounds, feed-forward, firefly then a "
                    "PSO polish, nominal + offset start, smoothness in units of the reference's own",
        parametrization="mirrored",
        bounds=_default_bounds(),
        feedforward=True,
        stages=(
            # 1800 evaluations: 960 (16 x 40 + 16 x 20) left the infinity path's start transient at 4.8 cm and
            # the star at 0.6 cm where this budget reaches 0.9 and 0.3-0.7 cm.
            {"optimizer": "firefly", "n": 20, "generations": 60, "alpha": 0.5, "beta_min": 0.2, "gamma": 1.0,
             "normalized_distance": True},
            {"optimizer": "pso", "n": 20, "generations": 30, "shrink": 0.05},
        ),
        # A start 10 cm left of the path, turned 0.2 rad: without it the star's gains diverge from such a
        # start; at weight 1 its transient outweighs the tracking afterwards, 0.25 balances them.
        offset_start=(0.1, 0.2),
        offset_weight=0.25,
        # 1e-3 per reference total variation: at it the design paths end at 1.0-4.2 x the reference's own
        # variation; 3e-3 left the infinity path's mse_path (its 1.2 rad start heading error) above twice the
        # Kanayama baseline's, 1e-2 traded 2.3 cm of tracking on it for smoothness (960 evaluations).
        smoothness=1e-3,
        divergence_cost=1e9,
        runaway_bound=1e3,
    ),
    "literal": Recipe(
        name="literal",
        description="paper-literal: 24 free gains in default_bounds, Yang's firefly 20 x 1000 on raw "
                    "distances, raw mse_x + mse_y + mse_theta, no feed-forward",
    ),
    "protocol": _protocol_recipe(),
}


def get_recipe(recipe: Any) -> Recipe:
    """The :class:`Recipe` of a name in :data:`RECIPES`, or ``recipe`` itself when it is one.

    Raises
    ------
    ValueError
        For an unknown name, naming the known ones.
    """
    if isinstance(recipe, Recipe):
        return recipe
    if isinstance(recipe, Mapping):
        return Recipe.from_record(recipe)
    recipe = _names.current("recipe", recipe, stacklevel=4)
    if not isinstance(recipe, str) or recipe not in RECIPES:
        raise ValueError(f"recipe must be one of {', '.join(RECIPES)}; got {recipe!r}")
    return RECIPES[recipe]
