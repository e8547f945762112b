"""A study's specification: the axes to cross, the robot, and the Monte Carlo block, read from TOML and checked.

A study file::

    name = "robustness"

    [axes]
    paths = ["infinity", "star", { path = "circle", radius = 1.0, speed = 0.2 }]
    controllers = ["fuzzy_pid", "kanayama"]
    optimizers = ["default", { optimizer = "pso", n = 10, generations = 20 }]
    seeds = [0, 1, 2]
    plants = ["kinematic", "mujoco", { plant = "mujoco", friction = 0.3 }]   # optional; default ["kinematic"]

    [robot]                      # keywords of fpid_core.Robot; default Robot()
    wheel_speed_limit = 1.5

    [tuning]
    threads = 1                  # per task: the workers are the parallelism

    [monte_carlo]
    n = 200                      # perturbed evaluations of every tuned controller
    seed = 7
    batch = 200                  # evaluations per task (the default)
    [monte_carlo.perturb]        # each a distribution: fixed / uniform [lo, hi] / normal [mean, std] / choice
    start_lateral = { normal = [0.0, 0.05] }      # [m], to the left of the first reference pose
    start_heading = { uniform = [-0.1, 0.1] }     # [rad]
    disturbance_amplitude = { uniform = [0.0, 0.2] }   # [m/s] of A sin(w t) on both wheels
    disturbance_frequency = { fixed = 2.0 }       # w [rad/s]
    radius_scale = { normal = [1.0, 0.02] }       # true / nominal wheel radius, drawn per wheel
    half_track_scale = { uniform = [0.95, 1.05] } # true / nominal half track (the controller keeps the nominal)
    slip = { uniform = [0.0, 0.05] }              # per wheel
    pose_noise_std = { uniform = [0.0, 0.01] }    # [m] and [rad]
    delay_steps = { choice = [0, 1, 2] }
    body_mass = { uniform = [3.0, 6.0] }          # [kg], the dynamic plant's chassis
    friction = { uniform = [0.3, 1.0] }           # wheel-ground friction coefficient, the dynamic plant's
    motor_torque = { uniform = [0.3, 2.0] }       # [N m], the dynamic plant's torque limit

Tuning runs on the kinematic robot of ``[robot]``; the plants axis says where each tuned controller is judged:
the kinematic robot, or a dynamic one (:class:`~fpid_core.plant.MujocoRobot`, the ``[physics]`` extra) that
stands for it (:meth:`~fpid_core.plant.MujocoRobot.matching`), with its own keywords. A perturbation applies to
the plants that have it: the start and the disturbance to both, the kinematic robot's faults (radius, track,
slip, noise, delay) to the kinematic one, ``body_mass``, ``friction`` and ``motor_torque`` to the dynamic one.

The file is read with the package's one configuration schema (``fpid_core._schema``): the paths axis holds
path tables, ``[robot]`` a robot table, ``[monte_carlo]`` a Monte Carlo block. Every table refuses unknown keys
with the closest known one; every error is a :class:`SpecError` (a ``ConfigError``) naming the file, the table
and the key, with values spelled as TOML spells them.
"""

from __future__ import annotations

import hashlib
import dataclasses
import os
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from .. import _io, _limits, trajectories
from .._schema import ConfigError, MonteCarlo, PathTable, RobotTable, Where, integer, known_keys, toml_spelling
from .._schema import toml_value
from ..plant import PLANT_MODELS
from ..plant.mujoco import SHARED, MujocoRobot
from ..plant.robot import Robot
from ..tuning.options import OPTION_KINDS, check_stage
from ..tuning.recipes import RECIPES
from ..tuning.settings import CONTROLLERS


#: The path builders a study names (keywords of each are its own: ``fpid_core.trajectories``).
PATHS = trajectories.PATH_KINDS
#: The perturbations a Monte Carlo block may draw, and the nominal value of each (None: the plant's own).
PERTURBATIONS: dict[str, Any] = {
    "start_lateral": 0.0,
    "start_heading": 0.0,
    "disturbance_amplitude": 0.0,
    "disturbance_frequency": 2.0,
    "radius_scale": 1.0,
    "half_track_scale": 1.0,
    "slip": 0.0,
    "pose_noise_std": 0.0,
    "delay_steps": 0,
    "body_mass": None,
    "friction": None,
    "motor_torque": None,
}
#: Perturbations drawn once per wheel (left, right).
PER_WHEEL = ("radius_scale", "slip")
#: The perturbations of the kinematic robot's faults, which only that plant has.
KINEMATIC_ONLY = ("radius_scale", "half_track_scale", "slip", "pose_noise_std", "delay_steps")
#: The perturbations of the dynamic plant's parameters (absolute values, keywords of MujocoRobot).
DYNAMIC_ONLY = ("body_mass", "friction", "motor_torque")
DISTRIBUTIONS = ("fixed", "uniform", "normal", "choice")
_TOP = ("name", "axes", "robot", "tuning", "monte_carlo")
_AXES = ("paths", "controllers", "optimizers", "seeds", "plants")
_REQUIRED_AXES = ("paths", "controllers", "optimizers", "seeds")
_TUNING = ("threads",)
#: The tables of a study file, as their headers spell them.
_TABLES = ("monte_carlo.perturb", "monte_carlo", "axes", "robot", "tuning")


class SpecError(ConfigError):
    """A study specification that cannot run; the message names the file, the table and the key."""


def _where(at: str) -> tuple[Where, str | None]:
    """The table and the key of a dotted location ``at`` (``monte_carlo.perturb.slip.uniform``). The source is
    the study's: :func:`parse` puts it in front of every message."""
    return Where.split("", at, _TABLES)


def _fail(at: str, msg: str) -> NoReturn:
    where, key = _where(at)
    raise SpecError(where.text(key)[2:] + msg)


def _known(at: str, table: Any, keys: Sequence[str]) -> Mapping[str, Any]:
    where, key = _where(at)
    try:
        if key is not None:  # a table inside a table's key (a path's, a distribution's): its keys are key.sub
            if not isinstance(table, Mapping):
                _fail(at, f"must be a table, got {toml_value(table)}")
            for k in table:
                if k not in keys:
                    raise where.error(f"{key}.{k}", "unknown key", keys)
            return table
        return known_keys(where, table, keys)
    except SpecError:
        raise
    except ConfigError as e:
        raise SpecError(str(e)[2:]) from None


def _integer(at: str, value: Any, minimum: int) -> int:
    where, key = _where(at)
    try:
        return integer(where, key or "", value, minimum)
    except ConfigError as e:
        raise SpecError(str(e)[2:]) from None


def _list(where: str, value: Any) -> list[Any]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence) or not value:
        _fail(where, f"must be a non-empty list, got {toml_value(value)}")
    return list(value)


@dataclass(frozen=True)
class PathSpec(PathTable):
    """One path of the study: a builder of :mod:`fpid_core.trajectories` and its keywords (the schema's path
    table), checked by building it."""

    # "samples": the file's columns, carried in the spec so that workers on other machines need no file.
    columns: tuple[tuple[float, ...], ...] | None = dataclasses.field(default=None, compare=False, repr=False)

    @property
    def label(self) -> str:
        if not self.options:
            return self.path
        return self.path + "(" + ", ".join(f"{k}={v}" for k, v in self.options) + ")"

    def reference(self, dt: float) -> trajectories.Reference:
        if self.columns is not None:
            return trajectories.from_samples(*self.columns, name=dict(self.options)["file"])
        return trajectories.PATH_BUILDERS[self.path](dt=dt, **dict(self.options))


@dataclass(frozen=True)
class OptimizerSpec:
    """A recipe by name, or one optimizer stage (``{"optimizer": "pso", "n": 10, ...}``) on the full gains."""

    recipe: str | None = None
    stage: tuple[tuple[str, Any], ...] = ()

    @property
    def label(self) -> str:
        if self.recipe is not None:
            return self.recipe
        st = dict(self.stage)
        return st["optimizer"] + "(" + ", ".join(f"{k}={v}" for k, v in self.stage if k != "optimizer") + ")"

    def tune_keywords(self) -> dict[str, Any]:
        if self.recipe is not None:
            return {"recipe": self.recipe}
        st = dict(self.stage)
        # One stage on the full gains is a change of the paper-literal recipe, not of "default".
        return {"recipe": "literal", "optimizer": st.pop("optimizer"), **st}


@dataclass(frozen=True)
class PlantSpec(RobotTable):
    """One plant the tuned controllers are judged on (the schema's robot table): the kinematic robot of
    ``[robot]``, or a MuJoCo robot that stands for it with the keywords ``options``."""

    @property
    def dynamic(self) -> bool:
        return self.plant != "kinematic"

    @property
    def label(self) -> str:
        if not self.options:
            return self.plant
        return self.plant + "(" + ", ".join(f"{k}={v}" for k, v in self.options) + ")"

    def applies(self, name: str) -> bool:
        """Whether this plant has the perturbation ``name``."""
        return name not in (KINEMATIC_ONLY if self.dynamic else DYNAMIC_ONLY)

    def make(self, robot: Robot, changes: Mapping[str, Any] | None = None) -> Any:
        """This plant for the kinematic ``robot`` (itself, or the MuJoCo robot that stands for it), with the
        dynamic plant's parameters ``changes`` set (the robot's are the caller's)."""
        if not self.dynamic:
            return robot
        plant = MujocoRobot.matching(robot, **dict(self.options))
        return dataclasses.replace(plant, **changes) if changes else plant


#: The plant of a study without a plants axis.
KINEMATIC = PlantSpec()


@dataclass(frozen=True)
class Distribution:
    kind: str
    args: tuple[Any, ...]

    def draw(self, rng: Any) -> Any:
        if self.kind == "fixed":
            return self.args[0]
        if self.kind == "uniform":
            return float(rng.uniform(self.args[0], self.args[1]))
        if self.kind == "normal":
            return float(rng.normal(self.args[0], self.args[1]))
        return self.args[int(rng.integers(len(self.args)))]


@dataclass(frozen=True)
class StudySpec:
    """A checked study: see the module notes for the file it is read from."""

    name: str
    paths: tuple[PathSpec, ...]
    controllers: tuple[str, ...]
    optimizers: tuple[OptimizerSpec, ...]
    seeds: tuple[int, ...]
    robot: tuple[tuple[str, Any], ...] = ()
    threads: int = 1
    mc_n: int = 0
    mc_seed: int = 0
    mc_batch: int = 200
    perturb: tuple[tuple[str, Distribution], ...] = ()
    source: Mapping[str, Any] | None = None
    plants: tuple[PlantSpec, ...] = (KINEMATIC,)

    def make_robot(self) -> Robot:
        return Robot(**dict(self.robot))

    def canonical(self) -> str:
        """The spec as canonical JSON (sorted keys): what a results folder is matched against on resume."""
        return json.dumps(_io.jsonable(self.source or {}), sort_keys=True, separators=(",", ":"))

    def digest(self) -> str:
        return hashlib.sha256(self.canonical().encode()).hexdigest()


def _path(where: str, value: Any, base: Path, dt: float) -> tuple[PathSpec, int]:
    """The checked path and its number of samples at the robot's ``dt``."""
    at, key = _where(where)
    try:
        name = PathTable.from_toml(value, at, PATHS, key=key).path
    except ConfigError as e:
        raise SpecError(str(e)[2:]) from None
    if isinstance(value, str):
        value = {"path": value}
    if "dt" in value:
        _fail(f"{where}.dt", "the time step is the robot's: set it in [robot] dt")
    if name == "samples":
        spec = _samples(where, value, base, dt)
    else:
        spec = PathSpec(name, tuple(sorted((k, _plain(v)) for k, v in value.items() if k != "path")))
    try:
        samples = spec.reference(dt).t.size
    except (TypeError, ValueError) as e:
        _fail(where, f"{spec.label}: {toml_spelling(str(e), dict(value))}")
    return spec, samples


def _samples(where: str, value: Mapping[str, Any], base: Path, dt: float) -> PathSpec:
    _known(where, value, ("path", "file"))
    file = value.get("file")
    if not isinstance(file, str):
        _fail(f"{where}.file", f"must name a samples file (rows t, x, y[, theta, v, omega]), got {toml_value(file)}")
    try:
        columns = trajectories.read_sample_columns(base / file)
    except ValueError as e:
        _fail(f"{where}.file", str(e))
    steps = np.diff(columns[0])
    if steps.size and not np.allclose(steps, dt, rtol=1e-9, atol=0.0):
        _fail(f"{where}.file", f"{file} is sampled every {float(np.median(steps)):g} s, not at the robot's dt = "
                               f"{dt:g} s ([robot] dt)")
    data = tuple(tuple(float(v) for v in c) for c in columns)
    digest = hashlib.sha256(json.dumps(data).encode()).hexdigest()[:16]
    # The key and the label name the content, not just the file: an edited file is another path.
    return PathSpec("samples", (("file", file), ("sha256", digest)), columns=data)


def _plain(v: Any) -> Any:
    # TOML arrays are lists; a spec is hashable and frozen, so they become tuples.
    return tuple(_plain(x) for x in v) if isinstance(v, list) else v


def _optimizer(where: str, value: Any) -> OptimizerSpec:
    if isinstance(value, str):
        if value not in RECIPES:
            _fail(where, f"unknown recipe {toml_value(value)}; use {', '.join(RECIPES)} or a table with `optimizer`")
        return OptimizerSpec(recipe=value)
    if not isinstance(value, Mapping):
        _fail(where, f"must be a recipe name or a table with `optimizer`, got {toml_value(value)}")
    if "shrink" in value:
        _fail(f"{where}.shrink", "a study's single optimizer searches the whole box")
    at, key = _where(where)
    try:
        check_stage(value, key or where)
    except (TypeError, ValueError) as e:
        raise SpecError(at.text()[2:] + toml_spelling(str(e), dict(value))) from None
    order = ["optimizer", *OPTION_KINDS[value["optimizer"]]]
    return OptimizerSpec(stage=tuple(sorted(value.items(), key=lambda kv: order.index(kv[0]))))


def _plant(where: str, value: Any, robot: Mapping[str, Any]) -> PlantSpec:
    """The checked plant of an ``axes.plants`` entry: a plant name or a table ``{plant = ..., keywords}``, its
    robot built once from ``[robot]`` so that every refusal comes before any work."""
    if isinstance(value, str):
        value = {"plant": value}
    if not isinstance(value, Mapping) or "plant" not in value:
        _fail(where, f"must be a plant name ({', '.join(PLANT_MODELS)}) or a table with `plant`, got "
                     f"{toml_value(value)}")
    plant = value["plant"]
    if not isinstance(plant, str) or plant not in PLANT_MODELS:
        at, key = _where(f"{where}.plant")
        raise SpecError(at.error(key, f"unknown plant {toml_value(plant)}", list(PLANT_MODELS),
                                 near=str(plant)).args[0][2:])
    options = {k: _plain(v) for k, v in value.items() if k != "plant"}
    if plant == "kinematic" and options:
        _fail(f"{where}.{next(iter(options))}", "the kinematic plant is the robot of [robot]: set its keywords there")
    if plant == "mujoco":
        for k in options:
            if k in SHARED:
                _fail(f"{where}.{k}", "the dynamic plant takes it from the robot it stands for: set it in [robot]")
        _known(where, value,
               ("plant", *(f for f in MujocoRobot.__dataclass_fields__ if not f.startswith("_") and f not in SHARED)))
        try:
            import mujoco  # noqa: F401 - refused here, not in every task
        except ImportError:
            _fail(f"{where}.plant", "the mujoco plant needs MuJoCo: pip install 'fpid[physics]' (on every worker)")
    spec = PlantSpec(plant, tuple(sorted(options.items())))
    try:
        spec.make(Robot(**robot))
    except (TypeError, ValueError) as e:
        _fail(where, f"{spec.label}: {toml_spelling(str(e), options)}")
    return spec


def _distribution(where: str, name: str, value: Any) -> Distribution:
    table = _known(where, value, DISTRIBUTIONS)
    if len(table) != 1:
        _fail(where, f"must name exactly one distribution ({', '.join(DISTRIBUTIONS)}), got {toml_value(value)}")
    (kind, args), = table.items()
    integer = name == "delay_steps"
    if kind == "fixed":
        args = [args]
    elif kind == "choice":
        args = _list(f"{where}.choice", args)
    elif not isinstance(args, (list, tuple)) or len(args) != 2:
        _fail(f"{where}.{kind}", f"must be [{'lo, hi' if kind == 'uniform' else 'mean, std'}], got {toml_value(args)}")
    if integer and kind not in ("fixed", "choice"):
        _fail(f"{where}.{kind}", "delay_steps is a whole number of samples: use fixed or choice")
    checked: list[float] = []  # whole numbers for delay_steps
    for k, a in enumerate(args):
        if integer:
            checked.append(_integer(f"{where}.{kind}[{k}]", a, 0))
        else:
            if isinstance(a, bool) or not isinstance(a, (int, float)) or not np.isfinite(a):
                _fail(f"{where}.{kind}[{k}]", f"must be a finite number, got {toml_value(a)}")
            checked.append(float(a))
    if kind == "uniform" and not checked[0] <= checked[1]:
        _fail(f"{where}.uniform", f"needs lo <= hi, got {toml_value(checked)}")
    if kind == "normal" and checked[1] < 0:
        _fail(f"{where}.normal", f"needs std >= 0, got {toml_value(checked[1])}")
    return Distribution(kind, tuple(checked))


def robot_changes(p: Mapping[str, Any]) -> dict[str, Any]:
    """The :class:`~fpid_core.Robot` fields a drawn perturbation ``p`` sets (per-wheel ones as pairs)."""
    changes: dict[str, Any] = {k: tuple(p[k]) for k in PER_WHEEL if k in p}
    for name, kind in (("half_track_scale", float), ("pose_noise_std", float), ("delay_steps", int)):
        if name in p:
            changes[name] = kind(p[name])
    return changes


def plant_changes(p: Mapping[str, Any]) -> dict[str, float]:
    """The :class:`~fpid_core.plant.MujocoRobot` fields a drawn perturbation ``p`` sets."""
    return {name: float(p[name]) for name in DYNAMIC_ONLY if name in p}


def _check_reachable(where: str, name: str, dist: Distribution, robot: Mapping[str, Any], samples: int,
                     plants: Sequence[PlantSpec]) -> None:
    """Refuse a distribution with a value the robot or a dynamic plant refuses (a fixed value, a choice, an end of
    a uniform range), naming the key and the value. A normal's draws are unbounded: those refused are rows with
    the error."""
    for v in () if dist.kind == "normal" else dist.args:
        drawn = {name: (v, v) if name in PER_WHEEL else v}
        try:
            if robot_changes(drawn):
                perturbed = Robot(**{**robot, **robot_changes(drawn)})
                perturbed.check_delay(samples)
            for plant in plants:
                if plant.dynamic and plant_changes(drawn):
                    plant.make(Robot(**robot), plant_changes(drawn))
        except (TypeError, ValueError) as e:
            _fail(f"{where}.{dist.kind}", f"{toml_value(v)} cannot be run ({e}; the shortest path has {samples} "
                  "samples)" if name == "delay_steps" else f"{toml_value(v)} cannot be run: {e}")


def parse(data: Mapping[str, Any], source: str = "<study>") -> StudySpec:
    """A checked :class:`StudySpec` from a parsed study table; :class:`SpecError` names the source (the file),
    the table and the first bad key."""
    try:
        return _parse(data, source)
    except SpecError as e:
        raise SpecError(f"{source}: {e}") from None


def _parse(data: Mapping[str, Any], source: str) -> StudySpec:
    _known("", data, _TOP)
    name = data.get("name", Path(source).stem if source != "<study>" else "study")
    if not isinstance(name, str) or not name:
        _fail("name", f"must be a non-empty string, got {toml_value(name)}")
    # The name is the default results folder, made in the working folder: it must not lead out of it.
    if name in (".", "..") or any(c in name for c in "/\\") or not name.isprintable():
        _fail("name", f"must be a folder name (no '/', '\\', control characters, '.' or '..'), got {toml_value(name)}")
    axes = _known("axes", data.get("axes"), _AXES) if "axes" in data else _fail("axes", "missing")
    for key in _REQUIRED_AXES:
        if key not in axes:
            _fail(f"axes.{key}", "missing")
    robot = data.get("robot", {})
    if not isinstance(robot, Mapping):
        _fail("robot", f"must be a table of Robot keywords, got {toml_value(robot)}")
    try:
        dt = Robot(**robot).dt
    except (TypeError, ValueError) as e:
        _fail("robot", toml_spelling(str(e), dict(robot)))
    base = Path(source).parent if source != "<study>" else Path.cwd()
    built = [_path(f"axes.paths[{i}]", v, base, dt) for i, v in enumerate(_list("axes.paths", axes["paths"]))]
    paths = tuple(p for p, _ in built)
    controllers = tuple(_list("axes.controllers", axes["controllers"]))
    for i, c in enumerate(controllers):
        if not isinstance(c, str) or c not in CONTROLLERS:
            raise SpecError(Where("", "axes").error(f"controllers[{i}]", f"unknown controller {toml_value(c)}",
                                                    list(CONTROLLERS), near=str(c)).args[0][2:])
    optimizers = tuple(_optimizer(f"axes.optimizers[{i}]", v)
                       for i, v in enumerate(_list("axes.optimizers", axes["optimizers"])))
    seeds = tuple(_integer(f"axes.seeds[{i}]", s, 0) for i, s in enumerate(_list("axes.seeds", axes["seeds"])))
    plants = tuple(_plant(f"axes.plants[{i}]", v, robot)
                   for i, v in enumerate(_list("axes.plants", axes["plants"]))) if "plants" in axes else (KINEMATIC,)
    for what, values in (("paths", paths), ("controllers", controllers), ("optimizers", optimizers), ("seeds", seeds),
                         ("plants", plants)):
        if len(set(values)) != len(values):
            _fail(f"axes.{what}", "names the same value twice")
    tuning = _known("tuning", data.get("tuning", {}), _TUNING)
    threads = _integer("tuning.threads", tuning.get("threads", 1), 1)
    try:
        mc = MonteCarlo.from_toml(data.get("monte_carlo", {}), Where("", "monte_carlo"), tuple(PERTURBATIONS))
    except ConfigError as e:
        raise SpecError(str(e)[2:]) from None
    mc_n, mc_seed, mc_batch, perturb = mc.n, mc.seed, mc.batch, mc.perturb
    dists = tuple((k, _distribution(f"monte_carlo.perturb.{k}", k, v)) for k, v in sorted(perturb.items()))
    shortest = min(samples for _, samples in built)
    for k, dist in dists:
        # A perturbation no plant of the study has would be drawn, recorded and never applied.
        if not any(plant.applies(k) for plant in plants):
            _fail(f"monte_carlo.perturb.{k}", f"no plant of axes.plants ({', '.join(p.label for p in plants)}) has it: "
                                              + ("it perturbs the dynamic plant (add \"mujoco\" to axes.plants)"
                                                 if k in DYNAMIC_ONLY else "it perturbs the kinematic robot"))
        _check_reachable(f"monte_carlo.perturb.{k}", k, dist, robot, shortest, plants)
    # Counted before the plan is made: a task is an object before it runs (n = 10^12 built 5e9 of them).
    tunings = len(paths) * len(controllers) * len(optimizers) * len(seeds)
    batches = -(-mc_n // mc_batch)
    dynamic = sum(plant.dynamic for plant in plants)
    tasks = tunings * (1 + batches * len(plants) + dynamic)
    try:
        _limits.check("study_tasks", tasks, f"the number of tasks of the study ({tunings} tuning(s), each with "
                                            f"{batches} batch(es) of monte_carlo.batch = {mc_batch} of "
                                            f"monte_carlo.n = {mc_n} runs on {len(plants)} plant(s))")
        _limits.check("population", min(mc_batch, mc_n), "monte_carlo.batch (the runs of one batch)")
    except ValueError as e:
        raise SpecError(str(e)) from None
    # The canonical spec names each path as parsed: a samples file by its content, so editing it changes the study.
    canonical = {**data, "axes": {**axes, "paths": [{"path": p.path, **dict(p.options)} for p in paths]}}
    return StudySpec(name=name, paths=paths, controllers=controllers, optimizers=optimizers, seeds=seeds,
                     robot=tuple(sorted((k, _plain(v)) for k, v in robot.items())), threads=threads, mc_n=mc_n,
                     mc_seed=mc_seed, mc_batch=mc_batch, perturb=dists, source=canonical, plants=plants)


def loads(text: str, source: str = "<study>") -> StudySpec:
    """The study of TOML text; :class:`SpecError` names the key (a syntax error: the line)."""
    return parse(_io.parse_toml(text, source, SpecError), source)


def load(path: str | os.PathLike) -> StudySpec:
    """The study of a TOML file; :class:`SpecError` names the file and the key."""
    p = Path(path)
    return parse(_io.read_toml(p, "study file", SpecError), str(p))


def draw(spec: StudySpec, index: int) -> dict[str, Any]:
    """Perturbation ``index`` of the study, ``{name: value}`` for the names it draws (per-wheel ones as pairs).

    The same for every path, controller and optimizer (common random numbers: their distributions differ by
    the controllers alone) and independent of how the evaluations are batched into tasks.
    """
    rng = np.random.default_rng([spec.mc_seed, index])
    return {name: (dist.draw(rng), dist.draw(rng)) if name in PER_WHEEL else dist.draw(rng)
            for name, dist in spec.perturb}
