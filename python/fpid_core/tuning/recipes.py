"""Tuning recipes: how :func:`fpid_core.tune` searches, as data selectable by name.

A :class:`Recipe` says everything a tuning run decides besides the reference and the robot: how the gains
are parametrised, the search box, feed-forward on or off, the optimizer stages, the cost, and how the
robot's limits are respected. :data:`RECIPES` holds the named ones:

- ``"default"``: good by default on any path (what ``tune(reference)`` uses when no bounds or optimizer
  options are given). Gains mirrored between the wheels with the signs each loop needs, log-scaled bounds
  from the linearised gains, feed-forward of the reference wheel speeds, a firefly search on the normalised
  box then a PSO polish in a box shrunk around the firefly's best, and a cost over the nominal start, an
  offset start and randomised conditions with a smoothness term in units of the reference wheel speeds' own
  total variation. The fuzzy PID and PID are tuned as a correction on Kanayama's law, which the same recipe
  tunes first (``kanayama_base="tuned"``), with anti-windup and lateral coupling (docs/holds.md).
  Designed on the paper's infinity and star paths, a slow circle of radius 2 m and a two-segment waypoint
  spline (``DESIGN_PATHS``); never tuned on the test paths of ``tests/test_recipe.py``.
- ``"literal"``: the paper-literal run (0.1 called it ``"paper"``), the search ``fpid reproduce --setting literal``
  runs (its setting file names this recipe; ``defaults.toml`` ``[literal]`` holds it): all gains free in the
  prototype's box per kind (the fuzzy PID's :func:`default_bounds`; PID kp, ki in [-50, 50], kd in [-5, 5];
  Kanayama kx in [0, 20], ky in [0, 200], ktheta in [0, 30]), Yang's firefly (20 x 1000, raw distances), raw
  ``mse_x + mse_y + mse_theta``, no feed-forward; a rollout that diverges or passes 1e3 m / rad costs 1e3.
  fpid 0.2's searched the PID and Kanayama in :func:`default_bounds` with an infinite divergence cost and a
  runaway bound of 1e6; a result of it stores that recipe and reruns as it ran.
- ``"protocol"``: registered by :mod:`fpid_core.paper.protocol` (loaded the first time the name is looked up):
  what ``fpid reproduce`` tunes with (``protocol.toml``: the ``"best"`` setting of
  :mod:`fpid_core.experiments` with the protocol's stages and smoothness), applied to the user's path: the
  cell weights are unit ones, since ``paper_ratio`` needs the paper's tables, which only exist for its two
  paths. So on a user path its smoothness term (0.1 per reference total variation) outweighs MSE cells of
  order 1e-3 m^2 that the protocol's paper-ratio weights would have scaled to order 1: it favours smooth
  commands far more than on the paper's paths. The reference total variation is counted from rest here
  (:func:`reference_total_variation`), the protocol's from the first sample.

The parametrisations and the search box are :mod:`.parametrization`'s, the staged optimizer run
(:func:`~.staged.run_stages`) :mod:`.staged`'s.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from .. import _checks, _io, _names
from ..control.base import LOOP_DEFAULTS, checked_loop_options
from ..control.kinds import KINDS
from .conditions import Conditions
from ..rollout.simulate import CELL_SCALES, WINDOWS
from . import options as _options
# Re-exported: 0.1 had the parametrisation here (fpid_core.recipes.expand_gains, .SearchBox).
from .parametrization import (FUZZY_GAINS, LOOPS, PARAMETRIZATIONS, PID_GAINS, SearchBox, expand_gains,  # noqa: F401
                              flat_bounds)

__all__ = ["DESIGN_PATHS", "RECIPES", "Recipe", "expand_gains", "get_recipe"]

#: The paths the ``"default"`` recipe's choices were made on (the test paths are disjoint from these).
DESIGN_PATHS = ("infinity (paper)", "star (paper)", "circle r = 2 m at 0.3 m/s", "waypoints (0,0) (2,1) (4,0)")


def mirrored_bounds() -> dict[str, Any]:
    """The box of every registered kind in the mirrored parametrisation (its ``mirrored``; the ``"best"``
    setting's box, log-scaled magnitudes per loop), a fresh copy."""
    return {name: copy.deepcopy(dict(kind.mirrored)) for name, kind in KINDS.items()}


def _default_bounds() -> dict[str, Any]:
    # With the reference wheel speeds fed forward, the x and theta loops need far less integral action than
    # without (the "best" box's alpha floor of 1 was where the tuning stopped on the star): alpha opens
    # down to 1e-3; everything else is the "best" box.
    b = mirrored_bounds()
    for loop in ("x", "theta"):
        b["fuzzy_pid"][loop]["alpha"] = [1e-3, 1000.0, "log"]
    return b


# ---------------------------------------------------------------------------------------------- recipes

BOUNDS = ("default", "mirrored")
SMOOTHNESS_UNITS = ("reference_tv", "raw")
LIMITS = ("simulated",)


def _checked_bounds(bounds: Any, parametrization: str) -> Any:
    # "default" / "mirrored", a dict per controller kind shaped like mirrored_bounds(), or one [lo, hi] per gain.
    if isinstance(bounds, str):
        if bounds not in BOUNDS:
            raise ValueError(f"recipe bounds must be one of {', '.join(BOUNDS)}, a dict per controller kind or a "
                             f"list of [lo, hi], got {bounds!r}")
        if parametrization == "mirrored" and bounds == "default":
            raise ValueError("recipe bounds 'default' are full gains; a mirrored recipe needs bounds='mirrored'")
        return bounds
    if isinstance(bounds, Mapping):
        for kind, per_kind in bounds.items():
            if kind not in _options.CONTROLLERS:
                raise ValueError(f"recipe bounds: unknown controller kind {kind!r}; use {', '.join(_options.CONTROLLERS)}")
            for name, bound in flat_bounds(kind, parametrization, per_kind, f"recipe bounds.{kind}"):
                _options.check_bound(f"recipe bounds.{kind}.{name}", bound)
        return copy.deepcopy(dict(bounds))
    if isinstance(bounds, np.ndarray):
        bounds = bounds.tolist()
    if isinstance(bounds, bytes) or not isinstance(bounds, Sequence):
        raise TypeError(f"recipe bounds must be a name, a dict or a list of [lo, hi], got {type(bounds).__name__}")
    for k, pair in enumerate(bounds):
        _options.check_bound(f"recipe bounds[{k}]", pair)
        if len(pair) != 2:
            raise ValueError(f"recipe bounds[{k}]: a list of bounds holds [lo, hi] pairs, got {_checks.shown(pair)}")
    return tuple((float(lo), float(hi)) for lo, hi in bounds)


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
        :func:`mirrored_bounds` (log-scaled magnitudes per loop). A dict: per controller kind, bounds shaped
        like :func:`mirrored_bounds`' (``[lo, hi]`` or ``[lo, hi, "log"]``; on the full gains one per gain
        kind, for every block); a kind it does not list keeps its registered box (``mirrored``, or
        :func:`default_bounds` on the full gains). A list: one ``[lo, hi]`` per gain.
    feedforward : bool
        Feed the reference wheel speeds forward (fuzzy PID and PID; Kanayama always uses them).
    anti_windup, tracking_time, lateral_gain, kanayama_base, observer_gain, observer_lead, integral_leak, integral_band
        The fuzzy PID's and PID's anti-windup against the robot's wheel limits, lateral coupling, Kanayama
        base, disturbance observer and forgetting integrators (:class:`~fpid_core.control.LoopController`; ``"tuned"``: Kanayama's law is tuned first with this
        recipe, then the controller on top of it, see :func:`~fpid_core.tune`); Kanayama has neither
        integrators nor need of them.
    stages : sequence of dict
        Optimizer runs one after the other (see :func:`run_stages`): ``optimizer``, an optional ``shrink``,
        and that optimizer's options (``n``, ``generations``, ...; the optimizer's defaults otherwise).
    offset_start : (float, float) or None
        ``(lateral [m], heading [rad])``: tune on the nominal start and on a start shifted this far to the
        left of the first reference pose and turned this much, so the gains also recover from a start off
        the path. Only added when ``tune`` gets a single plain reference. None: the nominal start only.
    offset_weight : float
        Weight of the offset-start scenario's cost relative to the nominal one's.
    conditions : Conditions, mapping or None
        Randomised training conditions (:class:`~fpid_core.tuning.conditions.Conditions`): scenarios drawn
        from this family with the tuning seed are added to the cost (offset starts, wheel disturbances, delay,
        mismatch, slip), so the gains must hold under conditions besides the nominal one. Only added when
        ``tune`` gets a single plain reference. None: none.
    window, weights, cell_scale, effort, divergence_cost, runaway_bound, lost_cost
        Cost options of :class:`~fpid_core.PopulationCost` (``lost_cost``: the cost of a rollout that loses the
        path; None: its ordinary cost).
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
    anti_windup: str = LOOP_DEFAULTS["anti_windup"]
    tracking_time: float = LOOP_DEFAULTS["tracking_time"]
    lateral_gain: float = LOOP_DEFAULTS["lateral_gain"]
    kanayama_base: Any = LOOP_DEFAULTS["kanayama_base"]
    observer_gain: float = LOOP_DEFAULTS["observer_gain"]
    observer_lead: bool = LOOP_DEFAULTS["observer_lead"]
    integral_leak: float = LOOP_DEFAULTS["integral_leak"]
    integral_band: float = LOOP_DEFAULTS["integral_band"]
    stages: Any = ({"optimizer": "firefly"},)
    offset_start: Any = None
    offset_weight: float = 1.0
    conditions: Any = None
    window: str = "after_first_update"
    weights: Any = (1.0, 1.0, 1.0)
    cell_scale: str = "linear"
    smoothness: float = 0.0
    smoothness_units: str = "reference_tv"
    effort: float = 0.0
    divergence_cost: float = math.inf
    runaway_bound: float = 1e6
    lost_cost: float | None = None
    limits: str = "simulated"

    def __post_init__(self) -> None:
        # The one validator of how a search runs: tune()'s keywords, the named recipes, the paper's settings
        # and the protocol all become a Recipe, so each of them is checked here and nowhere else.
        for field, options in (("parametrization", PARAMETRIZATIONS), ("smoothness_units", SMOOTHNESS_UNITS),
                               ("limits", LIMITS), ("window", WINDOWS), ("cell_scale", CELL_SCALES)):
            value = getattr(self, field)
            if value not in options:
                raise ValueError(f"recipe {field} must be one of {', '.join(options)}, got {_checks.shown(value)}")
        object.__setattr__(self, "bounds", _checked_bounds(self.bounds, self.parametrization))
        _options.flag("recipe feedforward", self.feedforward)
        tuned = self.kanayama_base == "tuned"
        loop = {k: getattr(self, k) for k in LOOP_DEFAULTS}
        if tuned:
            loop["kanayama_base"] = None
        for k, v in checked_loop_options(**loop).items():
            object.__setattr__(self, k, "tuned" if tuned and k == "kanayama_base" else v)
        if self.kanayama_base is not None and not self.feedforward:
            raise ValueError("recipe kanayama_base needs feedforward=True: it replaces the fed-forward reference speeds")
        object.__setattr__(self, "stages", _options.check_stages(self.stages, "recipe stages"))
        object.__setattr__(self, "conditions", Conditions.of(self.conditions))
        if self.offset_start is not None:
            off = tuple(_checks.real("recipe offset_start", v) for v in self.offset_start)
            if len(off) != 2:
                raise ValueError(f"recipe offset_start must be (lateral, heading) or None, got {self.offset_start!r}")
            object.__setattr__(self, "offset_start", off)
        weights = tuple(_checks.real("recipe weights", w, minimum=0.0) for w in self.weights)
        if len(weights) != 3:
            raise ValueError(f"recipe weights must be 3 numbers (x, y, theta), got {_checks.shown(self.weights)}")
        object.__setattr__(self, "weights", weights)
        for field in ("offset_weight", "smoothness", "effort"):
            _checks.real(f"recipe {field}", getattr(self, field), minimum=0.0)
        for field, positive in (("divergence_cost", False), ("runaway_bound", True)):
            _checks.magnitude(f"recipe {field}", getattr(self, field), positive=positive, why=" (inf allowed)")
        if self.lost_cost is not None:
            object.__setattr__(self, "lost_cost", _checks.magnitude("recipe lost_cost", self.lost_cost,
                                                                    why=" (inf allowed)"))

    def to_record(self) -> dict[str, Any]:
        """A JSON-ready dict; :meth:`from_record` reads it back."""
        rec = dataclasses.asdict(self)
        rec["stages"] = [dict(s) for s in self.stages]
        rec["conditions"] = None if self.conditions is None else self.conditions.to_record()
        return rec

    @classmethod
    def from_record(cls, record: Mapping[str, Any]) -> Recipe:
        """The recipe a :meth:`to_record` dict (e.g. ``result.settings["recipe"]``) describes."""
        rec = dict(record)
        for key in ("divergence_cost", "runaway_bound", "lost_cost"):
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


@functools.cache
def _defaults() -> dict[str, Any]:
    # The default recipe's structure and training family (defaults.toml, beside this module).
    from importlib import resources

    return _io.parse_toml(resources.files(__package__).joinpath("defaults.toml").read_text(encoding="utf-8"),
                          "defaults.toml")


class RecipeRegistry(Mapping[str, "Recipe"]):
    """The named recipes: those of this stage, and those a later stage registers (:func:`register_recipe`).

    A recipe a later stage provides (``"protocol"``, by :mod:`fpid_core.paper.protocol`) is listed by name
    from the start and loaded the first time it is looked up, so ``import fpid_core`` imports none of it.
    """

    #: Recipe name -> the module that registers it when imported.
    PROVIDERS = {"protocol": "fpid_core.paper.protocol"}

    def __init__(self, recipes: Sequence[Recipe]) -> None:
        self._own = {r.name: r for r in recipes}

    def register(self, recipe: Recipe) -> None:
        """Add (or replace) a named recipe."""
        if not isinstance(recipe, Recipe):
            raise TypeError(f"recipe must be a Recipe, got {type(recipe).__name__}")
        self._own[recipe.name] = recipe

    def __getitem__(self, name: str) -> Recipe:
        if name not in self._own and name in self.PROVIDERS:
            import importlib

            importlib.import_module(self.PROVIDERS[name])  # registers it
        return self._own[name]

    def __iter__(self) -> Iterator[str]:
        yield from self._own
        yield from (n for n in self.PROVIDERS if n not in self._own)

    def __len__(self) -> int:
        return len(set(self._own) | set(self.PROVIDERS))


def register_recipe(recipe: Recipe) -> None:
    """Add a named recipe to :data:`RECIPES` (a stage after this one registers its own, e.g. the protocol's)."""
    RECIPES.register(recipe)


#: The named recipes (see the module notes).
RECIPES = RecipeRegistry([
    Recipe(
        name="default",
        description="good by default on any path: mirrored loops, log bounds, a tuned Kanayama base, "
                    "anti-windup, lateral coupling, firefly then a PSO polish, nominal + offset start + randomised conditions, "
                    "smoothness in units of the reference's own",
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
        # What the paper's structure lacks (docs/holds.md): integrators held against the robot's wheel limits,
        # a heading reference that turns a lateral error into a heading command, Kanayama's law tuned first
        # as the base the fuzzy blocks correct, and training conditions drawn per seed (offset starts, wheel
        # disturbances, delay, mismatch, slip): the protocol's controller structure and family, read from the
        # files `fpid reproduce` runs. On the design paths the base took the cases where the fuzzy PID holds at
        # least as well as Kanayama from 6 to 8 of 8 (tools/recipe_design.py).
        **_defaults()["structure"],
        # The protocol's family, with the correction also judged on how it holds the path after each kind of
        # condition alone (2 scenarios per kind over the whole path): on user paths a correction that wins on
        # whole-run mean squares can still drift after a start's transient. On the design paths it held 8 of 8
        # either way, the correction kept on one path instead of two. docs/holds.md says how it was chosen.
        conditions=_defaults()["conditions"],
        # 1e-3 per reference total variation: at it the design paths end at 1.0-4.2 x the reference's own
        # variation; 3e-3 left the infinity path's mse_path (its 1.2 rad start heading error) above twice the
        # Kanayama baseline's, 1e-2 traded 2.3 cm of tracking on it for smoothness (960 evaluations).
        smoothness=1e-3,
        divergence_cost=1e9,
        runaway_bound=1e3,
        # A candidate that loses the path in any scenario (a drawn condition included) pays 1e9 on top of its
        # cost: it is never chosen while one that holds exists, and candidates that all lose stay ranked.
        lost_cost=1e9,
    ),
    # The paper's tuning written literally (defaults.toml [literal]): the search `fpid reproduce --setting
    # literal` runs, which takes it from here (tests/test_recipe.py checks the two are one).
    Recipe(
        name="literal",
        description="paper-literal: all gains free in the prototype's box, Yang's firefly 20 x 1000 on raw "
                    "distances, raw mse_x + mse_y + mse_theta, no feed-forward, a diverged rollout costs 1e3",
        **_defaults()["literal"],
    ),
])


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


def __getattr__(name: str) -> Any:
    # MIRRORED_BOUNDS is read when used, so a kind registered later has its box in it.
    if name == "MIRRORED_BOUNDS":
        return mirrored_bounds()
    # 0.1 found the staged search here; it lives in the modules of its job now.
    if name == "run_stages":
        from .staged import run_stages
        return run_stages
    if name == "CostSum":
        from .cost import CostSum
        return CostSum
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
