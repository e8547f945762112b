"""The tasks of a study and what each computes: a tuning, or a batch of Monte Carlo evaluations.

Tasks are coarse on purpose (a whole tuning, or ``batch`` rollouts), so the scheduler's overhead per task is
small against its work. Each has a key derived from everything that decides its result (path, controller,
optimizer, seed, robot; for a batch also the tuning it judges, the draws and its indices), so a study that
is stopped and resumed re-runs exactly the tasks whose rows are missing. A task never raises: a failure
(e.g. a perturbation the robot refuses, or a diverging configuration) becomes rows carrying the error.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
import traceback
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _io
from .._version import __version__
from ..rollout.batch import simulate_batch
from ..rollout.simulate import WINDOWS, simulate
from ..tuning.records import build_controller
from ..tuning.tuner import tune
from .spec import (KINEMATIC, PER_WHEEL, PERTURBATIONS, OptimizerSpec, PathSpec, PlantSpec, StudySpec, draw,
                   plant_changes, robot_changes)

CELLS = ("mse_x", "mse_y", "mse_theta", "mse_path")

#: Every column of a study's rows and its type; a perturbation the study does not draw is null.
COLUMNS: dict[str, str] = {
    "study": "string", "task": "string", "kind": "string", "path": "string", "controller": "string",
    "optimizer": "string", "seed": "int64", "plant": "string", "evaluation": "int64", "mc_seed": "int64",
    **{name: ("int64" if name == "delay_steps" else "float64")
       for p in PERTURBATIONS for name in ((f"{p}_left", f"{p}_right") if p in PER_WHEEL else (p,))},
    "diverged": "bool", "lost": "bool", **{f"{c}_{w}": "float64" for w in WINDOWS for c in CELLS},
    "max_wheel_speed": "float64", "max_position_error": "float64", "wall_time_s": "float64", "fpid_version": "string", "error": "string",
}


def _key(*parts: Any) -> str:
    text = json.dumps(_io.jsonable(parts), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


@dataclass(frozen=True)
class TuneTask:
    """One tuning: a path, a controller, an optimizer and a seed, on the study's robot."""

    path: PathSpec
    controller: str
    optimizer: OptimizerSpec
    seed: int
    robot: tuple[tuple[str, Any], ...]

    @property
    def key(self) -> str:
        return "t-" + _key("tune", self.path.path, self.path.options, self.controller, self.optimizer.recipe,
                           self.optimizer.stage, self.seed, self.robot)

    def axes(self) -> dict[str, Any]:
        return {"path": self.path.label, "controller": self.controller, "optimizer": self.optimizer.label,
                "seed": self.seed}


@dataclass(frozen=True)
class MonteCarloTask:
    """Evaluations ``first .. first + count - 1`` of the tuned controller of ``tuning`` on ``plant``; ``first = -1``
    (with ``count = 1``) is its unperturbed run on a dynamic plant (the tuning's own is on the kinematic robot)."""

    tuning: TuneTask
    first: int
    count: int
    mc_seed: int
    perturb: tuple[Any, ...]
    plant: PlantSpec = KINEMATIC

    @property
    def key(self) -> str:
        # A kinematic task keeps the key it had before studies had plants: its rows are the same.
        on = () if not self.plant.dynamic else (("plant", self.plant.plant, self.plant.options),)
        return "m-" + _key("mc", self.tuning.key, self.first, self.count, self.mc_seed,
                           [(k, d.kind, d.args) for k, d in self.perturb], *on)

    @property
    def kind(self) -> str:
        return "nominal" if self.first < 0 else "monte_carlo"

    @property
    def evaluations(self) -> range:
        return range(self.first, self.first + self.count)


def plan(spec: StudySpec) -> list[tuple[TuneTask, list[MonteCarloTask]]]:
    """Every tuning of the study (the axes crossed, in file order) with its evaluations: per plant of the plants
    axis (in file order), the unperturbed run on a dynamic plant, then the Monte Carlo batches."""
    out = []
    for path in spec.paths:
        for controller in spec.controllers:
            for optimizer in spec.optimizers:
                for seed in spec.seeds:
                    t = TuneTask(path, controller, optimizer, seed, spec.robot)
                    batches = []
                    for plant in spec.plants:
                        if plant.dynamic:
                            batches.append(MonteCarloTask(t, -1, 1, spec.mc_seed, spec.perturb, plant))
                        batches += [MonteCarloTask(t, first, min(spec.mc_batch, spec.mc_n - first), spec.mc_seed,
                                                   spec.perturb, plant) for first in range(0, spec.mc_n, spec.mc_batch)]
                    out.append((t, batches))
    return out


def _metrics_of(diverged: Any, lost: Any, metrics: Any) -> dict[str, Any]:
    row: dict[str, Any] = {"diverged": bool(diverged), "lost": bool(lost)}
    for w in WINDOWS:
        for c in CELLS:
            row[f"{c}_{w}"] = float(metrics[w][c])
    row["max_wheel_speed"] = float(metrics["after_first_update"]["max_wheel_speed"])
    # The whole run's peak, as the lost verdict reads it.
    row["max_position_error"] = float(metrics["all_samples"]["max_position_error"])
    return row


def _metrics(res: Any) -> dict[str, Any]:
    return _metrics_of(res.diverged, res.lost, res.metrics)


def _empty_metrics() -> dict[str, Any]:
    return {"diverged": None, "lost": None, **{f"{c}_{w}": math.nan for w in WINDOWS for c in CELLS},
            "max_wheel_speed": math.nan, "max_position_error": math.nan}


def _perturbation_columns(p: dict[str, Any]) -> dict[str, Any]:
    # A perturbation the study does not draw is null: the robot's (or the path's) own value applies.
    row: dict[str, Any] = {}
    for name in PERTURBATIONS:
        v = p.get(name)
        if name in PER_WHEEL:
            row[f"{name}_left"], row[f"{name}_right"] = (None, None) if v is None else (float(v[0]), float(v[1]))
        else:
            row[name] = v
    return row


def _row(spec: StudySpec, task_key: str, t: TuneTask, kind: str, evaluation: int, p: dict[str, Any],
         metrics: dict[str, Any], wall: float, error: str | None, plant: PlantSpec = KINEMATIC) -> dict[str, Any]:
    return {"study": spec.name, "task": task_key, "kind": kind, **t.axes(), "plant": plant.label,
            "evaluation": evaluation,
            "mc_seed": spec.mc_seed if kind == "monte_carlo" else None, **_perturbation_columns(p), **metrics,
            "wall_time_s": wall, "fpid_version": __version__, "error": error}


def _error(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def tuned_controller(tuned: dict[str, Any]) -> Any:
    """The tuned controller of a tuning record (built once per task: rollouts run on private copies of it)."""
    return build_controller(tuned["controller"], np.asarray(tuned["x"], dtype=float))


def applied(p: dict[str, Any], plant: PlantSpec) -> dict[str, Any]:
    """The drawn perturbations ``p`` that ``plant`` has (the others are not applied, and their columns are null)."""
    return {name: v for name, v in p.items() if plant.applies(name)}


def perturbed_case(spec: StudySpec, ref: Any, p: dict[str, Any], noise_seed: int,
                   plant: PlantSpec = KINEMATIC) -> tuple[Any, tuple, Any]:
    """The robot (or dynamic plant), start pose and disturbance of one run on ``ref`` (the task's path at the
    robot's dt) under the drawn perturbations ``p`` (``{}``: the tuning's own case), each one the plant has
    (:func:`applied`). Raises what the robot or the plant refuses."""
    robot = spec.make_robot()
    changes = robot_changes(p) if not plant.dynamic else {}
    if changes:
        robot = dataclasses.replace(robot, noise_seed=noise_seed, **changes)
    robot = plant.make(robot, plant_changes(p))
    x0, y0, th0 = (ref.initial_pose if ref.initial_pose is not None else (ref.x[0], ref.y[0], ref.theta[0]))
    lat = float(p.get("start_lateral", 0.0))
    start = (x0 - math.sin(th0) * lat, y0 + math.cos(th0) * lat, th0 + float(p.get("start_heading", 0.0)))
    a = float(p.get("disturbance_amplitude", 0.0))
    w = float(p.get("disturbance_frequency", PERTURBATIONS["disturbance_frequency"]))
    disturbance = None if a == 0.0 else np.repeat((a * np.sin(w * np.asarray(ref.t)))[:, None], 2, axis=1)
    return robot, start, disturbance


def perturbed_run(spec: StudySpec, t: TuneTask, controller: Any, ref: Any, p: dict[str, Any], noise_seed: int) -> Any:
    """One rollout of the tuned controller on ``ref`` under the drawn perturbations ``p``."""
    robot, start, disturbance = perturbed_case(spec, ref, p, noise_seed)
    return simulate(ref, controller, robot, initial_pose=start, disturbance=disturbance)


def run_tuning(spec: StudySpec, t: TuneTask) -> dict[str, Any]:
    """Tune, then evaluate the tuned controller once unperturbed: ``{"tuned": ..., "rows": [one row]}``."""
    t0 = time.perf_counter()
    nominal: dict[str, Any] = {}
    try:
        ref = t.path.reference(spec.make_robot().dt)
        res = tune(ref, t.controller, seed=t.seed, robot=spec.make_robot(), threads=spec.threads, progress=False,
                   compare_baseline=False, **t.optimizer.tune_keywords())
        tuned = {"x": [float(v) for v in res.x], "controller": res.settings["controller"], "fun": float(res.fun),
                 "nfev": int(res.nfev), "message": res.message, "gain_names": list(res.gain_names)}
        metrics = _metrics(perturbed_run(spec, t, tuned_controller(tuned), ref, nominal, 0))
        error = None
    except Exception as exc:  # a failed tuning is a row of the study, not the end of it
        tuned, metrics, error = None, _empty_metrics(), _error(exc) + "\n" + traceback.format_exc(limit=3)
    row = _row(spec, t.key, t, "nominal", -1, nominal, metrics, time.perf_counter() - t0, error)
    return {"tuned": tuned, "rows": [row]}


def run_monte_carlo(spec: StudySpec, m: MonteCarloTask, tuned: dict[str, Any] | None) -> dict[str, Any]:
    """The batch's perturbed evaluations, rolled out in one call into the core (on a dynamic plant, one after the
    other: :func:`~fpid_core.simulate_batch`): one row each (a failed tuning's batch, or a run whose perturbation
    the robot refuses: rows with the error). ``wall_time_s`` of a row is the batch's rollout time shared equally
    among its runs."""
    t0 = time.perf_counter()
    indices = m.evaluations
    draws = {i: applied(draw(spec, i), m.plant) if i >= 0 else {} for i in indices}
    errors: dict[int, str] = {}
    cases: dict[int, tuple] = {}
    failed = None
    if tuned is None:
        failed = "the tuning of this controller failed (see its nominal row)"
    else:
        try:
            controller, ref = tuned_controller(tuned), m.tuning.path.reference(spec.make_robot().dt)
        except Exception as exc:  # a task never raises: every row says what went wrong
            failed = _error(exc)
    for i in indices:
        if failed is not None:
            errors[i] = failed
            continue
        try:
            cases[i] = perturbed_case(spec, ref, draws[i], spec.mc_seed * 1_000_003 + i, m.plant)
        except Exception as exc:  # a perturbation the robot refuses, say
            errors[i] = _error(exc)
    metrics: dict[int, dict[str, Any]] = {}
    if cases:
        runs = list(cases)
        try:
            batch = simulate_batch(ref, controller, [cases[i][0] for i in runs], [cases[i][1] for i in runs],
                                   [cases[i][2] for i in runs], threads=spec.threads)
            for j, i in enumerate(runs):
                metrics[i] = _metrics_of(batch.diverged[j], batch.lost[j],
                                         {w: {k: v[j] for k, v in batch.metrics[w].items()} for w in WINDOWS})
        except Exception as exc:  # the core refused the batch as a whole
            errors.update((i, _error(exc)) for i in runs)
    share = (time.perf_counter() - t0) / max(1, m.count)
    rows = [_row(spec, m.key, m.tuning, m.kind, i, draws[i], metrics.get(i) or _empty_metrics(), share,
                 errors.get(i), m.plant) for i in indices]
    return {"rows": rows}
