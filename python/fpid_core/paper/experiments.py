"""The paper's experiments as data, and the function that tunes and evaluates them.

The data are TOML files of this package: ``experiments.toml`` (cases, paths, controllers, time step) and
one file per tuning setting, ``settings/literal.toml`` and ``settings/best.toml``. :data:`DEFAULT` (the
``"best"`` setting) and :data:`LITERAL` (the ``"literal"`` setting; ``PAPER`` in fpid 0.2) are those files read into plain nested dicts
of str / float / int / bool / None / list, so they round-trip through JSON and TOML (TOML has no null: a
``None`` disturbance is written as the string ``"none"``, which is accepted too). A setting of them is read into
a frozen :class:`Setting` (its recipe's fields and a :class:`SettingCost`, composed from the schema's
:class:`~fpid_core._schema.CostOptions`), within a :class:`PaperConfig` of its cases and controllers (the schema's
path, scenario and controller tables), by :func:`read_config`, the check :func:`validate_config` makes.

Cases (docs/conventions.md): ``infinity`` and ``star`` from the paper's start poses, ``infinity_robust`` and
``star_robust`` from the robustness start poses with the ``0.1 sin(2t)`` wheel disturbance. Each path is
tuned once per controller; the robust case of that path is evaluated with the same gains (no re-tuning).

Controllers: ``fuzzy_pid`` (paper-literal: no feed-forward, robot-frame errors), ``fuzzy_pid_ff`` (with
feed-forward of the reference wheel speeds), ``kanayama`` and ``pid`` (linear, same six loops), all tuned
with the same optimizer stages and evaluation budget.

Settings:

- ``"literal"``: faithful (0.1 called it ``"paper"``); its search is the tuning stage's ``"literal"`` recipe, which its file
  names (:data:`RECIPE_SEARCH`, :data:`RECIPE_COST`). Yang's firefly with the paper's n = 20, 1000 generations, alpha 0.5,
  beta_min 0.2, gamma 1 on raw distances; all 24 gains free in the prototype's bounds (docs/experiments.md: the prototype's
  bounds); cost ``mse_x + mse_y + mse_theta`` of the nominal case only.
- ``"best"``: the configuration ``docs/experiments.md`` arrived at: the gains of each loop mirrored
  between the wheels (12 free fuzzy gains instead of 24) with the sign each loop needs, log-scaled bounds
  chosen from the linearised gains, distances on the normalised box, a cost over the nominal *and* the
  robust case with every MSE divided by the paper's value of that cell (``cost.cell_weights``: the star's
  robust theta cell counted twice), and a firefly run followed by a
  short PSO polish in a box shrunk around the firefly's best.

Parametrisations (``"parametrization"`` of a setting):

- ``"full"``: the controller's own gain vector (24 FuzzyPID, 18 PID, 3 Kanayama).
- ``"mirrored"``: one gain set per error loop (x, y, theta), copied to the L and R blocks with the sign
  the loop needs under the paper's wheel sign (``theta += (vL - vR) dt / 2L``; the paper FLC's output has
  slope -1 near the origin): the x loop drives both wheels forward, the y and theta loops turn (L up, R
  down). So only magnitudes are searched; ``bounds`` then hold positive ranges per loop. Kanayama has no
  mirrored form (its 3 gains are used as they are).

A bound is ``[lo, hi]`` (linear) or ``[lo, hi, "log"]`` (searched in log10, ``lo > 0``).
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable, Mapping
from importlib import resources
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np


from ..tuning import recipes as _recipes
from .. import _io, _names, trajectories
from .._schema import (ControllerTable, CostOptions, PathTable, ScenarioTable, Where, known_keys, respelled,
                       toml_value)
from . import published as _paper
# The controller kinds a setting bounds (this module's CONTROLLERS are the paper's variants of them).
from ..tuning.options import CONTROLLERS as _KINDS
from ..tuning.recipes import expand_gains
from ..tuning.conditions import draw_records
from ..tuning.records import build_controller, controller_settings, scenario_records
from ..tuning.result import TuneResult
from ..tuning.run import Tuning
from ..tuning.staged import derived_seed
from ..plant.robot import Robot
from ..rollout.simulate import WINDOWS, Scenario, simulate

__all__ = [
    "DEFAULT",
    "LITERAL",
    "PAPER_TABLES",
    "Case",
    "PaperConfig",
    "Setting",
    "SettingCost",
    "CONTROLLERS",
    "build_controller",
    "case_disturbance",
    "expand_gains",
    "path_reference",
    "read_config",
    "run_paper_experiments",
    "setting_recipe",
    "simulate_case",
    "tune_path",
    "tuning_record",
    "validate_config",
    "verify",
]

#: Table 2 (nominal) and Table 3 (robustness) of the paper: (mse_x, mse_y, mse_theta).
# The published (x, y, theta) MSE of each case, from fpid_core.paper (the one place that quotes the paper).
def _published_cells(case: str) -> list[float]:
    mse = _paper.paper_mse(case)
    cells = []
    for m in ("mse_x", "mse_y", "mse_theta"):
        value = mse[m]
        if value is None:
            raise ValueError(f"the paper prints no {m} for {case!r}")
        cells.append(value)
    return cells


PAPER_TABLES: dict[str, list[float]] = {
    case: _published_cells(case) for case in ("infinity", "star", "infinity_robust", "star_robust")
}

CONTROLLERS = ("fuzzy_pid", "fuzzy_pid_ff", "fuzzy_pid_coupled", "kanayama", "pid", "pid_coupled")
#: The tuning settings shipped as ``settings/<name>.toml`` in this package.
SETTINGS = ("literal", "best")
#: How a setting's cost weighs the cells of a case (``cost.cell_weighting``): ``"unit"`` alike, ``"paper_ratio"``
#: each in units of the paper's value of that cell.
CELL_WEIGHTINGS = ("unit", "paper_ratio")


def _read_toml(name: str) -> dict[str, Any]:
    return _io.parse_toml(resources.files(__package__).joinpath(name).read_text(encoding="utf-8"), name)


def _shipped() -> dict[str, Any]:
    # experiments.toml names the start poses ("nominal", "robust"); the poses themselves are the published
    # ones (fpid_core.paper), so no number of the paper is written twice.
    exp = _read_toml("experiments.toml")
    poses = {"nominal": trajectories.NOMINAL_START, "robust": trajectories.ROBUST_START}
    cases = {
        name: {"path": c["path"], "initial_pose": list(poses[c["start"]][c["path"]]),
               "disturbance": None if c["disturbance"] == "none" else c["disturbance"]}
        for name, c in exp["cases"].items()
    }
    settings = {}
    for name in SETTINGS:
        st = _with_recipe(_read_toml(f"settings/{name}.toml"), f"settings/{name}.toml")
        if st.get("bounds") == "mirrored":
            st["bounds"] = _recipes.mirrored_bounds()
        settings[name] = st
    return {
        "name": exp["name"],
        "dt": exp["dt"],
        "heading": exp["heading"],
        "integration": exp.get("integration"),
        "windows": list(exp["windows"]),
        "paper_tables": copy.deepcopy(PAPER_TABLES),
        "cases": cases,
        "paths": exp["paths"],
        "controllers": exp["controllers"],
        "settings": settings,
        "setting": None,  # chosen by DEFAULT / LITERAL below
        "seeds": exp["seeds"],
    }


#: What a setting file that names a recipe (``recipe = "literal"``) takes from it: the search, written into the
#: setting's table as a setting spelling it out would write it.
RECIPE_SEARCH = ("parametrization", "bounds", "stages")
RECIPE_COST = ("window", "cell_scale", "smoothness", "divergence_cost", "runaway_bound", "lost_cost")


def _with_recipe(setting: dict[str, Any], where: str) -> dict[str, Any]:
    # The search is the tuning stage's recipe, defined once there; the setting keeps what is the paper's own (its
    # description, which cases the cost sums and how it weighs their cells, the smoke run's stages). The table
    # it makes spells the search out, as a setting without a recipe does, so a results file stores what ran.
    if "recipe" not in setting:
        return setting
    rec = _recipes.get_recipe(setting["recipe"])
    cost = dict(setting.get("cost", {}))
    both = [k for k in RECIPE_SEARCH if k in setting] + [f"cost.{k}" for k in RECIPE_COST if k in cost]
    if both:
        raise ValueError(f"{where}: {', '.join(both)} come from recipe {rec.name!r}; a setting naming a recipe "
                         "does not give them")
    cost.update({k: getattr(rec, k) for k in RECIPE_COST if getattr(rec, k) is not None})
    return {"description": setting.get("description", rec.description),
            **{k: copy.deepcopy(getattr(rec, k)) for k in ("parametrization", "bounds")}, "cost": cost,
            "stages": [dict(st) for st in rec.stages],
            **{k: v for k, v in setting.items() if k not in ("description", "recipe", "cost")}}


# The files are read once; each configuration is its own deep copy, so editing one leaves the other alone.
_SHIPPED = _shipped()


def _config(setting: str) -> dict[str, Any]:
    return {**copy.deepcopy(_SHIPPED), "setting": setting}


#: The recommended configuration (``setting = "best"``).
DEFAULT: dict[str, Any] = _config("best")
#: The faithful configuration (``setting = "literal"``).
LITERAL: dict[str, Any] = _config("literal")
__getattr__ = _names.renamed_attributes(__name__, {"PAPER": "LITERAL"})


# ---------------------------------------------------------------------------------------------- validation


#: The keys of a setting (``settings/<name>.toml``) and of its ``[cost]`` table: the paper's own (which cases a
#: path's cost sums, how its cells are weighed, extra weights per cell), then the cost options a recipe takes (its
#: effort weight aside; the cell weights of a recipe are the setting's ``cell_weighting`` and ``cell_weights``).
SETTING_KEYS = ("description", "parametrization", "bounds", "cost", "stages", "quick_stages")
SETTING_COST_KEYS = ("scenarios", "cell_weighting", "cell_weights",
                     *(k for k in CostOptions.KEYS if k not in ("weights", "effort")))


@dataclass(frozen=True)
class SettingCost:
    """A setting's ``[cost]``: which cases of a path it sums (``scenarios``: ``"nominal"``, ``"robust"``), how it
    weighs their cells (``cell_weighting``, one of :data:`CELL_WEIGHTINGS`, times ``cell_weights``: per case 3
    extra weights x, y, theta, default 1) and the recipe's cost options (:class:`~fpid_core._schema.CostOptions`,
    None where not given).

    fpid 0.2 called ``cell_weighting`` ``weights`` (the name of a configuration's three cell weights); it is
    read until 0.4 with a DeprecationWarning.
    """

    KEYS: ClassVar[tuple[str, ...]] = SETTING_COST_KEYS
    #: The keys only a setting's cost has (the others are the recipe's :class:`~fpid_core._schema.CostOptions`).
    OWN: ClassVar[tuple[str, ...]] = ("scenarios", "cell_weighting", "cell_weights")
    #: Old spellings of the table's keys: old -> (new, the release that stops reading it).
    RENAMED: ClassVar[Mapping[str, tuple[str, str]]] = {"weights": ("cell_weighting", "0.4")}
    scenarios: tuple[str, ...] = ("nominal",)
    cell_weighting: str = "unit"
    cell_weights: tuple[tuple[str, tuple[float, ...]], ...] = ()
    options: CostOptions = CostOptions()

    @classmethod
    def spelled(cls, table: Mapping[str, Any], where: Where, *, warn: bool = True) -> dict[str, Any]:
        """``table`` with fpid 0.2's ``weights`` read as ``cell_weighting`` (warning once, unless ``warn`` is
        False: a setting that fpid stored itself, in a results file)."""
        if not isinstance(table, Mapping):
            where.fail(None, f"must be a table, got {toml_value(table)}")
        return respelled(table, where, cls.RENAMED, warn=warn)

    @classmethod
    def from_toml(cls, table: Any, where: Where, cases: Any = None, *, warn: bool = True) -> SettingCost:
        """The cost of ``table``, with the case names of ``cell_weights`` checked against ``cases`` (None: not
        checked). The recipe's options are checked by the recipe (:meth:`Setting.recipe`)."""
        table = known_keys(where, cls.spelled(table, where, warn=warn), cls.KEYS)
        options, own = CostOptions.from_toml(table, where, cls.KEYS, extra=cls.OWN)
        scenarios = own.get("scenarios")
        if not scenarios or not isinstance(scenarios, (list, tuple)) or any(r not in ("nominal", "robust")
                                                                             for r in scenarios):
            where.fail("scenarios", f"must be a non-empty list of \"nominal\" / \"robust\", got {toml_value(scenarios)}")
        if own.get("cell_weighting") not in CELL_WEIGHTINGS:
            where.fail("cell_weighting", f"must be one of {', '.join(CELL_WEIGHTINGS)}")
        extra = own.get("cell_weights") or {}
        for case_name, cw in extra.items():
            if (cases is not None and case_name not in cases) or not isinstance(cw, (list, tuple)) or len(cw) != 3 \
                    or not all(not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) and v >= 0
                               for v in cw):
                where.fail(f"cell_weights.{case_name}",
                           f"must map a case to 3 finite weights >= 0 (x, y, theta), got {toml_value(cw)}")
        return cls(tuple(scenarios), own["cell_weighting"],
                   tuple((name, tuple(float(v) for v in cw)) for name, cw in extra.items()), options)

    def case_weights(self, case_name: str, paper_cells: Any) -> tuple[float, ...]:
        """The (x, y, theta) weights of a case whose paper cells are ``paper_cells``: ``"paper_ratio"``, every MSE
        in units of the paper's value of that cell; times the case's extra weights (``cell_weights``), the
        linear cost's lever on which cell a trade-off favours."""
        if self.cell_weighting == "paper_ratio":
            weights = tuple(1.0 / v for v in paper_cells)
        else:
            weights = (1.0, 1.0, 1.0)
        extra = dict(self.cell_weights).get(case_name, (1.0, 1.0, 1.0))
        return tuple(w * float(e) for w, e in zip(weights, extra))


@dataclass(frozen=True)
class Setting:
    """A tuning setting of the paper's experiments (``settings/<name>.toml``): a recipe (parametrisation, box,
    stages, the cost options) plus what only the paper's cases have (:class:`SettingCost`); ``quick_stages``
    replace ``stages`` in a smoke run. ``stages``, ``quick_stages`` and ``bounds`` are as given (None: the
    recipe's default)."""

    KEYS: ClassVar[tuple[str, ...]] = SETTING_KEYS
    name: str
    cost: SettingCost
    description: str = ""
    parametrization: str = "full"
    bounds: Any = "default"
    stages: Any = None
    quick_stages: Any = None

    @classmethod
    def from_toml(cls, name: str, table: Any, where: Where, cases: Any = None, kinds: Any = (), *,
                  warn: bool = True) -> Setting:
        """The setting ``name`` of ``table`` (a TOML table, or a setting of :data:`DEFAULT`), checked: its keys,
        both recipes (stages and quick stages) it makes, its cost, and a box for each controller kind of
        ``kinds``; ``cases``: the case names its ``cell_weights`` may name."""
        known_keys(where, table, cls.KEYS)
        cost_where = where.sub("cost")
        cost_table = known_keys(cost_where, SettingCost.spelled(table.get("cost", {}), cost_where, warn=warn),
                                SettingCost.KEYS)
        for quick in (False, True):
            try:
                _recipe(name, table, cost_table, quick)
            except (TypeError, ValueError) as e:
                # The recipe's own words (a setting is a Python mapping here, as a Recipe's arguments are).
                message = _setting_message(str(e), quick)
                if message.startswith("cost."):
                    cost_where.fail(None, message[len("cost."):])
                where.fail(None, message)
        cost = SettingCost.from_toml(cost_table, cost_where, cases, warn=False)
        for kind in kinds:
            if not isinstance(table.get("bounds"), Mapping) or kind not in table["bounds"]:
                where.sub("bounds").fail(kind, "missing")
        return cls(name, cost, **_fields(table))

    def recipe(self, quick: bool = False, stages: Any = None) -> _recipes.Recipe:
        """The :class:`~fpid_core.recipes.Recipe` of this setting (``stages``: in place of its own)."""
        o = self.cost.options
        return _recipes.Recipe(
            name=self.name,
            description=self.description,
            parametrization=self.parametrization,
            bounds=self.bounds,
            stages=stages if stages is not None else self.quick_stages if quick else self.stages,
            window="after_first_update" if o.window is None else o.window,
            cell_scale="linear" if o.cell_scale is None else o.cell_scale,
            smoothness=0.0 if o.smoothness is None else o.smoothness,
            divergence_cost=math.inf if o.divergence_cost is None else o.divergence_cost,
            runaway_bound=1e6 if o.runaway_bound is None else o.runaway_bound,
            lost_cost=o.lost_cost,
        )


@dataclass(frozen=True)
class Case:
    """A case of the paper's experiments: one of its paths (``"infinity"``, ``"star"``) and the scenario run on it
    (its start pose, None: the path's first pose, and its disturbance, None or ``"wheel_sine"``; no weight)."""

    path: PathTable
    scenario: ScenarioTable


@dataclass(frozen=True)
class PaperConfig:
    """A configuration of the paper's experiments (shaped like :data:`DEFAULT`), read and checked: the time step,
    the reference's heading and integration, the MSE windows, the cases, per path its ``(nominal, robust)`` cases,
    the controllers (the schema's :class:`~fpid_core._schema.ControllerTable`), the settings and the one chosen."""

    dt: float
    windows: tuple[str, ...]
    cases: Mapping[str, Case]
    paths: Mapping[str, tuple[str, str]]
    controllers: Mapping[str, ControllerTable]
    settings: Mapping[str, Setting]
    setting: str
    heading: str = "chord"
    integration: str | None = None

    @classmethod
    def from_toml(cls, config: Mapping[str, Any], where: Where = Where("config"), *,
                  warn: bool = True) -> PaperConfig:
        """``config`` checked, the first bad entry refused with its table and key (``warn=False``: an old
        spelling is read without a warning)."""
        for key in ("dt", "cases", "paths", "controllers", "settings", "setting", "windows"):
            if key not in config:
                where.fail(key, "missing")
        dt = config["dt"]
        if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not dt > 0:
            where.fail("dt", f"must be > 0, got {toml_value(dt)}")
        for w in config["windows"]:
            if w not in WINDOWS:
                where.fail("windows", f"unknown window {toml_value(w)}; use {', '.join(WINDOWS)}")
        cases = {}
        for name, case in config["cases"].items():
            at = where.sub(f"cases.{name}")
            if case.get("path") not in ("infinity", "star"):
                at.fail("path", f"must be \"infinity\" or \"star\", got {toml_value(case.get('path'))}")
            p = case.get("initial_pose")
            if p is not None and (len(p) != 3 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in p)):
                at.fail("initial_pose", f"must be 3 finite numbers, got {toml_value(p)}")
            # A 0.1 spelling ("paper") passes here; simulate() warns about it when the case runs.
            if _names.current("disturbance", case.get("disturbance"), warn=False) not in (None, "none", "wheel_sine"):
                at.fail("disturbance",
                        f"must be left out, \"none\" or \"wheel_sine\", got {toml_value(case.get('disturbance'))}")
            cases[name] = Case(PathTable(case["path"]), ScenarioTable(
                None if p is None else tuple(p), case_disturbance(case.get("disturbance"))))
        for path, roles in config["paths"].items():
            for role in ("nominal", "robust"):
                if roles.get(role) not in config["cases"]:
                    where.sub(f"paths.{path}").fail(role, f"names no case: {toml_value(roles.get(role))}")
        controllers = {}
        for name, c in config["controllers"].items():
            at = where.sub(f"controllers.{name}")
            if c.get("kind") not in _KINDS:
                at.fail("kind", f"must be one of {', '.join(_KINDS)}, got {toml_value(c.get('kind'))}")
            if isinstance(c.get("kanayama_base"), str) and c["kanayama_base"] != "tuned":
                at.fail("kanayama_base", f"must be \"tuned\" or 3 gains, got {toml_value(c['kanayama_base'])}")
            try:
                build_controller({**c, "kanayama_base": [0.0] * 3} if c.get("kanayama_base") == "tuned" else c)
            except (TypeError, ValueError) as e:
                at.fail(None, str(e))
            controllers[name] = ControllerTable.from_toml(c, at, _KINDS, warn=False)
        if config["setting"] not in config["settings"]:
            where.fail("setting", f"{toml_value(config['setting'])} is not in settings "
                                  f"({', '.join(config['settings'])})")
        kinds = sorted({c.kind for c in controllers.values()})
        settings = {name: Setting.from_toml(name, s, where.sub(f"settings.{name}"), config["cases"], kinds, warn=warn)
                    for name, s in config["settings"].items()}
        return cls(float(dt), tuple(config["windows"]), cases,
                   {path: (roles["nominal"], roles["robust"]) for path, roles in config["paths"].items()},
                   controllers, settings, config["setting"], config.get("heading", "chord"), config.get("integration"))


def validate_config(config: Mapping[str, Any]) -> None:
    """Check a configuration; raise :class:`~fpid_core._schema.ConfigError` (a ``ValueError``) naming the first bad
    entry (:func:`read_config` is the same check, returning what it read).

    Parameters
    ----------
    config : mapping
        Shaped like :data:`DEFAULT`.
    """
    read_config(config)


def read_config(config: Mapping[str, Any], *, warn: bool = True) -> PaperConfig:
    """``config`` (shaped like :data:`DEFAULT`) read into a :class:`PaperConfig`, checked as :func:`validate_config`
    checks it (``warn=False``: an old spelling is read without a warning)."""
    return PaperConfig.from_toml(config, warn=warn)


def setting_recipe(name: str, setting: Mapping[str, Any], quick: bool = False) -> _recipes.Recipe:
    """The :class:`~fpid_core.recipes.Recipe` a setting describes, which checks it.

    A setting is a recipe (parametrisation, box, stages, window, cell scale, smoothness, divergence cost,
    runaway bound) plus what only the paper's cases have (:class:`SettingCost`: ``cost.scenarios``,
    ``cost.cell_weighting``, ``cost.cell_weights``); ``quick_stages`` replace ``stages`` when ``quick``.
    """
    cost = setting.get("cost") or {}
    return _recipe(name, setting, SettingCost.spelled(cost, Where("config", f"settings.{name}.cost"), warn=False),
                   quick)


def _recipe(name: str, setting: Mapping[str, Any], cost: Mapping[str, Any], quick: bool) -> _recipes.Recipe:
    # The recipe of a setting's table as given: what checks its stages, box and cost options.
    options = CostOptions.from_toml(cost, Where("config"), SettingCost.KEYS, extra=SettingCost.OWN)[0]
    return Setting(name, SettingCost(options=options), **_fields(setting)).recipe(quick)


def _fields(setting: Mapping[str, Any]) -> dict[str, Any]:
    # The recipe fields a setting's table gives, as they are given.
    return {k: setting[k] for k in ("description", "parametrization", "bounds", "stages", "quick_stages")
            if k in setting}


def _setting_message(message: str, quick: bool) -> str:
    # The recipe names its fields; a setting keeps the cost ones under [cost] and the smoke run's stages apart.
    for field in SETTING_COST_KEYS:
        message = message.replace(f"recipe {field}", f"cost.{field}")
    return message.replace("recipe stages", "quick_stages" if quick else "stages").replace("recipe ", "")


# ---------------------------------------------------------------------------------------------- running


def path_reference(config: Mapping[str, Any], path: str) -> Any:
    """The reference of ``path`` ("infinity" or "star") at the configuration's ``dt``, ``heading`` and
    ``integration`` (the reading its v, omega are made consistent with; None: the analytic derivatives)."""
    builder = {"infinity": trajectories.infinity, "star": trajectories.star}[path]
    return builder(dt=config["dt"], heading=config.get("heading", "chord"), integration=config.get("integration"))


def case_disturbance(d: Any) -> Any:
    """A case's ``disturbance`` entry as :func:`~fpid_core.simulate` takes it (``"none"`` is None)."""
    return None if d in (None, "none") else d


def tune_path(
    config: Mapping[str, Any],
    setting: Mapping[str, Any],
    path: str,
    spec: Mapping[str, Any],
    stages: list[Mapping[str, Any]],
    seeds: list[int],
    threads: int | None,
    *,
    robot: Any = None,
    cost: Mapping[str, Any] | None = None,
    smoothness: Mapping[str, float] | None = None,
    tunable: Any = None,
    conditions: tuple[Any, int] | None = None,
    base: TuneResult | None = None,
    gate: tuple[Any, int] | None = None,
) -> TuneResult:
    """Tune one controller (``spec``) on one path of ``config`` with ``setting``'s parametrisation, box and
    cost: a :class:`~fpid_core.tuning.run.Tuning` of the tuning stage, one stage per entry of ``stages``,
    seeded by ``seeds``, on one scenario record per case the cost sums, each weighed by its own cells.

    ``robot``: the Robot the cost runs on (default the ideal one); ``cost``: keys overriding the setting's
    cost block; ``smoothness``: the raw total-variation weight per case, overriding the cost block's one;
    ``tunable``: the controller's fuzzy system searched with the gains (:mod:`fpid_core.tuning.fis_tuning`);
    ``conditions``: ``(family, seed)``, scenarios drawn from a :class:`~fpid_core.tuning.conditions.Conditions`
    family around the path's nominal case and added to the cost with its cell weights and smoothness.
    A spec with ``kanayama_base = "tuned"`` tunes Kanayama's law first (or takes ``base``, the result of that
    tuning) and then the fuzzy correction on top of it; the correction is dropped (all gains zero: the base
    alone) unless it beats the base alone in training and on the family's validation scenarios; ``gate``:
    ``(family, seed)`` whose validation scenarios judge the correction of a training that draws none
    (``conditions`` None), as they would judge it had it drawn them.

    Returns
    -------
    TuneResult
        As :func:`fpid_core.tune` returns it (with a tuned base, its cost and evaluations in
        ``settings["kanayama_base_tuning"]`` beside the gate's verdict); :func:`tuning_record` is what the
        paper's results store of it.
    """
    law = None
    if isinstance(spec.get("kanayama_base"), str):
        # "tuned": Kanayama's law is tuned first, on the same cost and stages (or taken from `base`, such a
        # tuning already run), then the correction on top of it.
        if base is None:
            base = tune_path(config, setting, path, {"kind": "kanayama"}, stages, seeds, threads, robot=robot,
                             cost=cost, smoothness=smoothness, conditions=conditions)
        law = {"x": base.x, "fun": base.fun, "nfev": base.nfev, "elapsed": base.elapsed}
        spec = {**spec, "kanayama_base": [float(v) for v in base.x]}
    # The setting as this run overrides it, read without a warning (validate_config gave any).
    st = Setting.from_toml("setting", {**setting, "cost": {**setting["cost"], **(cost or {})}},
                           Where("config", "setting"), warn=False)
    recipe = st.recipe(stages=stages)
    rob = robot if robot is not None else Robot(dt=config["dt"])
    reference = path_reference(config, path)

    def case_record(case_name: str, start: Any, disturbance: Any) -> dict[str, Any]:
        # The case's scenario, weighed by its own cells and smoothness.
        record = scenario_records(Scenario(reference, start, case_disturbance(disturbance)), None, None)[0]
        return {**record, "cell_weights": st.cost.case_weights(case_name, config["paper_tables"].get(case_name)),
                "smoothness": float((smoothness or {}).get(case_name, recipe.smoothness))}

    case_names = [config["paths"][path][role] for role in st.cost.scenarios]
    records = [case_record(c, config["cases"][c]["initial_pose"], config["cases"][c]["disturbance"])
               for c in case_names]
    nominal_name = config["paths"][path]["nominal"]
    nominal = case_record(nominal_name, config["cases"][nominal_name]["initial_pose"], None)
    if conditions is not None:
        family, draw_seed = conditions
        records += draw_records(family, nominal, rob, draw_seed)  # weighed as the nominal case is
    judge = conditions if conditions is not None else gate
    kind = spec["kind"]
    controller = controller_settings(kind, {k: v for k, v in spec.items() if k != "kind"})
    run = Tuning(recipe, records, rob, controller, int(seeds[0]), stage_seeds=seeds,
                 what=_what(tunable), tunable=tunable,
                 judge=None if judge is None else (judge[0], nominal, judge[1]))
    return run.run(threads=threads, base=law)


def _what(tunable: Any) -> tuple[str, ...]:
    # What a Tunable frees, as tune()'s `tune` argument says it: sets ("mf") and consequents ("rules").
    if tunable is None:
        return ("gains",)
    rules = [n.startswith("rule.") for n in tunable.names]
    return ("gains",) + (("mf",) if not all(rules) else ()) + (("rules",) if any(rules) else ())


def tuning_record(result: TuneResult) -> dict[str, Any]:
    """What the paper's results store of a :func:`tune_path` result: ``gains``, ``params`` (the best point in
    the setting's searched coordinates), ``cost``, ``history``, ``nfev``, ``stages``, ``time_s``; with a
    searched fuzzy system ``fis``; for a correction on Kanayama's law ``correction`` (the gate's verdict) and,
    when the law was tuned for it, ``kanayama_base`` (its gains) and ``base`` (its cost and evaluations)."""
    s = result.settings
    out: dict[str, Any] = {}
    if "fis_tuning" in s:
        out["fis"] = result.fis
    gate = dict(s.get("kanayama_base_tuning", {}))
    tuned = {k: gate.pop(k) for k in ("fun", "nfev") if k in gate}
    if gate:
        out["correction"] = gate
    out.update({
        "gains": [float(v) for v in result.x],
        "params": dict(zip(s["search"]["names"], s["search"]["best"])),
        "cost": float(result.fun),
        "history": [float(v) for v in result.history],
        "nfev": int(result.nfev),
        "stages": [dict(st) for st in result.stages],
        "time_s": float(result.elapsed),
    })
    if tuned:
        out.update(kanayama_base=[float(v) for v in s["controller"]["kanayama_base"]],
                   base={"cost": tuned["fun"], "nfev": tuned["nfev"]})
    return out


def with_base(spec: Mapping[str, Any], tuned: Mapping[str, Any]) -> dict[str, Any]:
    """``spec`` as it was tuned: with the Kanayama base gains of ``tuned`` (a :func:`tuning_record` or a
    record that stores them) in place of ``kanayama_base = "tuned"``."""
    return {**spec, "kanayama_base": tuned["kanayama_base"]} if "kanayama_base" in tuned else dict(spec)


def simulate_case(
    config: Mapping[str, Any], spec: Mapping[str, Any], gains: Any, case_name: str, robot: Any = None
) -> Any:
    """The :class:`~fpid_core.SimulationResult` of one case of ``config`` with a controller and its gains."""
    case = config["cases"][case_name]
    return simulate(path_reference(config, case["path"]), build_controller(spec, gains), robot,
                    initial_pose=case["initial_pose"], disturbance=case_disturbance(case["disturbance"]))


def _evaluate(config: Mapping[str, Any], spec: Mapping[str, Any], gains: Any, case_name: str) -> dict[str, Any]:
    res = simulate_case(config, spec, gains, case_name)
    out: dict[str, Any] = {}
    for w in config["windows"]:
        m = res.metrics[w]
        out[w] = {k: float(m[k]) for k in ("mse_x", "mse_y", "mse_theta", "mse_path")}
    out["diverged"] = bool(res.diverged)
    return out


def run_paper_experiments(
    config: Mapping[str, Any] | None = None,
    seed: int = 0,
    threads: int | None = None,
    quick: bool = False,
    progress: Callable[[str], Any] | None = None,
) -> dict[str, Any]:
    """Tune every controller on every path of ``config`` and evaluate all cases.

    Parameters
    ----------
    config : mapping, optional
        Shaped like :data:`DEFAULT` (the default); :data:`LITERAL` is the faithful setting. Its ``setting``
        key picks the entry of ``settings`` to run.
    seed : int, optional
        The seed every tuning run's seeds derive from (distinct per path, controller and stage). Same seed,
        same results (bit for bit, any thread count).
    threads : int or None, optional
        Worker threads of the cost evaluations; None uses all cores.
    quick : bool, optional
        Use the setting's ``quick_stages`` (a few generations): seconds instead of a minute.
    progress : callable, optional
        Called with a one-line message after each tuning run.

    Returns
    -------
    dict
        ``cases[case][controller][window] -> {mse_x, mse_y, mse_theta, mse_path}`` (plus
        ``cases[case][controller]["diverged"]``); ``tuning[path][controller] -> {gains, params, cost,
        history, nfev, stages, time_s}``; ``paper`` (the paper's cells); ``beats[case][controller] ->
        [bool, bool, bool]`` (paper window, strictly below the paper's cell); ``setting`` (its name and a
        copy of it); ``seed``, ``quick``; ``timings`` (``total_s`` and per path / controller).
    """
    cfg = DEFAULT if config is None else config
    validate_config(cfg)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    setting = cfg["settings"][cfg["setting"]]
    stages = setting["quick_stages" if quick else "stages"]
    t0 = time.perf_counter()
    tuning: dict[str, dict[str, Any]] = {}
    cases: dict[str, dict[str, Any]] = {}
    timings: dict[str, Any] = {}
    for pi, path in enumerate(cfg["paths"]):
        tuning[path] = {}
        for ci, (cname, spec) in enumerate(cfg["controllers"].items()):
            seeds = [derived_seed(seed, path=pi, run=ci, stage=k) for k in range(len(stages))]
            tuned = tuning_record(tune_path(cfg, setting, path, spec, stages, seeds, threads))
            tuning[path][cname] = tuned
            timings[f"{path}/{cname}"] = tuned["time_s"]
            for role in ("nominal", "robust"):
                case_name = cfg["paths"][path][role]
                cases.setdefault(case_name, {})[cname] = _evaluate(cfg, with_base(spec, tuned), tuned["gains"],
                                                                   case_name)
            if progress is not None:
                nom = cases[cfg["paths"][path]["nominal"]][cname]["after_first_update"]
                progress(f"{path} {cname}: cost {tuned['cost']:.4g}, {tuned['nfev']} evals, "
                         f"{tuned['time_s']:.1f} s, nominal mse_path {nom['mse_path']:.3g}")
    paper = cfg.get("paper_tables", PAPER_TABLES)
    W = "after_first_update"  # the window the paper's tables are read in
    beats = {
        case: {c: [bool(v < p) for v, p in zip(
            (r[W]["mse_x"], r[W]["mse_y"], r[W]["mse_theta"]), paper[case])]
            for c, r in per.items()}
        for case, per in cases.items() if case in paper and W in cfg["windows"]
    }
    timings["total_s"] = time.perf_counter() - t0
    return {
        "cases": cases,
        "tuning": tuning,
        "paper": copy.deepcopy(dict(paper)),
        "beats": beats,
        "setting": {"name": cfg["setting"], **copy.deepcopy(dict(setting))},
        "seed": int(seed),
        "quick": bool(quick),
        "timings": timings,
    }


def verify(results: Mapping[str, Any]) -> None:
    """Re-simulate the gains stored by ``fpid reproduce --setting literal`` and check every cell bit for bit.

    ``results`` is what :func:`fpid_core.report.read_results` returns for such a file: its ``metadata`` holds
    the gains per path and controller (``gains``), the Kanayama base each correction was tuned on
    (``kanayama_base``) and the controllers as they ran (``controllers``; today's :data:`LITERAL` ones for a
    file of fpid 0.2, which did not store them).

    Raises
    ------
    ValueError
        A file without stored gains, or the first case, controller, window and cell (or divergence verdict)
        whose stored value the gains do not give now.
    """
    meta = results.get("metadata")
    if not isinstance(meta, Mapping) or not isinstance(meta.get("gains"), Mapping):
        raise ValueError("results have no metadata.gains: not written by fpid reproduce --setting literal")
    config = {**LITERAL, "controllers": {**LITERAL["controllers"], **copy.deepcopy(meta.get("controllers", {}))}}
    bases = meta.get("kanayama_base", {})
    diverged = meta.get("diverged", {})
    for path, per_controller in meta["gains"].items():
        if path not in config["paths"]:
            raise ValueError(f"results name a path {path!r} the literal setting does not have")
        for cname, gains in per_controller.items():
            if cname not in config["controllers"]:
                raise ValueError(f"results name a controller {cname!r} the literal setting does not have")
            spec = config["controllers"][cname]
            if spec.get("kanayama_base") == "tuned":
                if cname not in bases.get(path, {}):
                    raise ValueError(f"results store no Kanayama base for {path} {cname} (a file of fpid 0.2): "
                                     "its correction cannot be re-simulated")
                spec = with_base(spec, {"kanayama_base": bases[path][cname]})
            for role in ("nominal", "robust"):
                case = config["paths"][path][role]
                stored = results["cases"][case][cname]
                got = _evaluate(config, spec, gains, case)
                for w, cells in stored.items():
                    for cell, value in cells.items():
                        if got[w][cell] != value:
                            raise ValueError(f"results do not re-simulate: {path} {cname}, case {case}, {w} "
                                             f"{cell}: stored {value!r}, the gains give {got[w][cell]!r}")
                if case in diverged and got["diverged"] != (cname in diverged[case]):
                    raise ValueError(f"results do not re-simulate: {path} {cname}, case {case}: stored diverged = "
                                     f"{cname in diverged[case]}, the gains give {got['diverged']}")
