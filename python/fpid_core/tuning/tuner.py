"""Closed-loop tuning of a tracking controller: one call from a reference (or several scenarios) to tuned gains.

:func:`tune` builds a :class:`~fpid_core.PopulationCost` (every candidate is a full rollout per scenario, in
C++, on ``threads`` threads, the GIL released), runs the firefly algorithm or the PSO of
:mod:`fpid_core.optimize` on it through the native-objective path (no Python per evaluation), and returns a
:class:`TuneResult`: the best gains, their cost, the best cost per generation, the evaluation count, the
time, why it stopped, and every setting needed to run it again.

How it searches is a recipe (:mod:`fpid_core.recipes`): ``tune(reference)`` follows ``"default"`` (mirrored
gains, log bounds, feed-forward, firefly then PSO, nominal plus offset start), explicit search arguments
the paper-literal ``"paper"``. After tuning, a quality check (``compare_baseline``) warns when the result
diverges, saturates, chatters or is clearly worse than a small Kanayama baseline.

Long runs: a progress bar on stderr (on by default when stderr is a terminal), Ctrl-C returns the best
result so far (``message == "interrupted"``), ``checkpoint="run.json"`` writes the optimizer's complete state
every ``checkpoint_every`` generations (atomically: a crash never leaves a half-written file), and
``resume="run.json"`` continues such a run to a result identical bit for bit (``x``, ``fun``, ``history``) to
the uninterrupted one. A checkpoint records the settings, seed and package version it belongs to; resuming
with anything else raises ValueError.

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
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import json
import math
import os
import sys
import time
import warnings as _warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import _checks, optimize
from ..optimize.optimizers import MESSAGES
from . import recipes as _recipes
from .._io import NONFINITE as _NONFINITE
from .._io import atomic_write, jsonable
from ..control import FUZZY_PID_GAIN_NAMES, PID, PID_GAIN_NAMES, Controller, FuzzyPID, Kanayama
from ..control.base import checked_error_frame
from ..fuzzy import FIS, dumps_fis, loads_fis
from ..plant.robot import Robot
from .recipes import RECIPES, Recipe
from ..rollout.simulate import PopulationCost, Scenario, _robot_for, _scenarios, simulate

__all__ = ["CONTROLLERS", "OPTIMIZERS", "RECIPES", "Recipe", "TuneResult", "default_bounds", "load_result", "tune"]

CONTROLLERS = ("fuzzy_pid", "pid", "kanayama")
OPTIMIZERS = ("firefly", "pso")
KANAYAMA_GAIN_NAMES = ("kx", "ky", "ktheta")
_GAIN_NAMES = {"fuzzy_pid": FUZZY_PID_GAIN_NAMES, "pid": PID_GAIN_NAMES, "kanayama": KANAYAMA_GAIN_NAMES}

_RESULT_FORMAT = "fpid.tune_result"
_CHECKPOINT_FORMAT = "fpid.tune_checkpoint"
_FORMAT_VERSION = 1

# Option name -> kind, for the options tune() passes through to each optimizer; defaults are the optimizer's.
_OPTION_KINDS = {
    "firefly": {
        "n": "int2",
        "generations": "int1",
        "alpha": "real>=0",
        "beta_min": "real>=0",
        "beta0": "real",
        "gamma": "real>=0",
        "alpha_decay": "real>0",
        "normalized_distance": "bool",
        "max_evals": "int1|None",
    },
    "pso": {
        "n": "int2",
        "generations": "int1",
        "chi": "real>0",
        "c1": "real>=0",
        "c2": "real>=0",
        "velocity_clamp": "real>0|None",
        "max_evals": "int1|None",
    },
}
_OPTIMIZER_FUNCTIONS = {"firefly": optimize.firefly, "pso": optimize.pso}


def _version() -> str:
    from .._version import __version__

    return __version__


# -- JSON with exact floats ----------------------------------------------------------------------------------
# Python writes floats as their shortest repr, which reads back to the same double; non-finite values (a
# diverged candidate costs +inf) are not JSON, so they are written as the strings below and decoded where a
# number is expected.
def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _real_of(v: Any, what: str) -> float:
    if isinstance(v, str) and v in _NONFINITE:
        return _NONFINITE[v]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{what} must be a number, got {v!r}")
    return float(v)


def _reals_of(v: Any, what: str) -> np.ndarray:
    if not isinstance(v, list):
        raise ValueError(f"{what} must be a list of numbers")

    def conv(item: Any) -> Any:
        return [conv(i) for i in item] if isinstance(item, list) else _real_of(item, what)

    return np.array(conv(v), dtype=float)


def _write_container(path: Any, fmt: str, content: dict) -> Path:
    body = jsonable(content)
    text = json.dumps(
        {
            "format": fmt,
            "format_version": _FORMAT_VERSION,
            "sha256": hashlib.sha256(_canonical(body).encode()).hexdigest(),
            "content": body,
        },
        allow_nan=False,
    )
    return atomic_write(path, text.encode("utf-8"))


def _read_container(path: Any, fmt: str, what: str) -> dict:
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise FileNotFoundError(f"{what} {os.fspath(path)!r} does not exist") from None
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{what} {os.fspath(path)!r} is corrupt: not valid JSON ({e})") from None
    if not isinstance(doc, dict) or doc.get("format") not in (_RESULT_FORMAT, _CHECKPOINT_FORMAT):
        raise ValueError(f"{what} {os.fspath(path)!r} is not an fpid tuning file")
    if doc["format"] != fmt:
        kind = "a saved result" if doc["format"] == _RESULT_FORMAT else "a checkpoint"
        raise ValueError(f"{what} {os.fspath(path)!r} is {kind}, not a {fmt.split('_')[-1]}")
    if doc.get("format_version") != _FORMAT_VERSION:
        raise ValueError(
            f"{what} {os.fspath(path)!r} has format version {doc.get('format_version')!r}; "
            f"this fpid reads {_FORMAT_VERSION}"
        )
    content = doc.get("content")
    if not isinstance(content, dict) or hashlib.sha256(_canonical(content).encode()).hexdigest() != doc.get("sha256"):
        raise ValueError(f"{what} {os.fspath(path)!r} is corrupt: its content does not match its checksum")
    return content


# -- argument checks -----------------------------------------------------------------------------------------


def _option(name: str, value: Any, kind: str) -> Any:
    if kind.endswith("|None"):
        if value is None:
            return None
        kind = kind[: -len("|None")]
    if kind == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise TypeError(f"{name} must be True or False, got {value!r}")
        return bool(value)
    if kind.startswith("int"):
        return _checks.integer(name, value, int(kind[3:]))
    if kind == "real":
        return _checks.real(name, value)
    if kind == "real>=0":
        return _checks.real(name, value, minimum=0.0)
    return _checks.real(name, value, positive=True)


def _optimizer_options(optimizer: str, given: dict) -> dict:
    kinds = _OPTION_KINDS[optimizer]
    unknown = sorted(set(given) - set(kinds))
    if unknown:
        raise TypeError(
            f"tune() got unknown option(s) {', '.join(map(repr, unknown))} for optimizer {optimizer!r}; "
            f"its options are {', '.join(kinds)}"
        )
    sig = inspect.signature(_OPTIMIZER_FUNCTIONS[optimizer]).parameters
    return {k: _option(k, given.get(k, sig[k].default), kind) for k, kind in kinds.items()}


def _name(kind: str, value: Any, options: Sequence[str]) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{kind} must be one of {', '.join(map(repr, options))}, got {type(value).__name__} {value!r}")
    if value not in options:
        raise ValueError(f"{kind} must be one of {', '.join(map(repr, options))}, got {value!r}")
    return value


def _fis_record(fis: FIS) -> dict:
    return {"text": dumps_fis(fis), "clamp_inputs": fis.clamp_inputs, "no_fire_value": fis.no_fire_value}


def _fis_from_record(rec: dict) -> FIS:
    return loads_fis(rec["text"], clamp_inputs=rec["clamp_inputs"], no_fire_value=rec["no_fire_value"])


def _controller_settings(controller: Any, options: dict) -> dict:
    given = {k: v for k, v in options.items() if v is not None}
    if isinstance(controller, Controller):
        if given:
            raise ValueError(
                f"{', '.join(sorted(given))} cannot be combined with a controller object; set them on the object"
            )
        if isinstance(controller, FuzzyPID):
            fis = controller.fis
            systems = [fis] if isinstance(fis, FIS) else list(fis)
            return {
                "name": "fuzzy_pid",
                "error_frame": controller.error_frame,
                "feedforward": controller.feedforward,
                "fis": [_fis_record(s) for s in systems],
                "samples": controller._samples,
                "sampling": controller._sampling,
            }
        if isinstance(controller, PID):
            return {"name": "pid", "error_frame": controller.error_frame, "feedforward": controller.feedforward}
        if isinstance(controller, Kanayama):
            return {"name": "kanayama"}
        raise TypeError(
            f"controller must be one of {CONTROLLERS} or a FuzzyPID, PID or Kanayama, got {type(controller).__name__}"
        )
    name = _name("controller", controller, CONTROLLERS)
    if name == "kanayama":
        if given:
            raise ValueError(f"controller 'kanayama' takes no options; got {', '.join(sorted(given))}")
        return {"name": name}
    feedforward = given.get("feedforward", False)
    if not isinstance(feedforward, (bool, np.bool_)):
        raise TypeError(f"feedforward must be True or False, got {feedforward!r}")
    out = {"name": name, "error_frame": checked_error_frame(given.get("error_frame", "robot")), "feedforward": bool(feedforward)}
    if name == "pid":
        extra = sorted(set(given) - {"error_frame", "feedforward"})
        if extra:
            raise ValueError(f"controller 'pid' takes error_frame and feedforward only; got {', '.join(extra)}")
        return out
    fis = given.get("fis")
    if fis is None:
        from ..fuzzy import paper_flc

        fis = paper_flc()
    systems = (
        [fis] if isinstance(fis, FIS) else list(fis) if isinstance(fis, Sequence) and not isinstance(fis, str) else None
    )
    if systems is None or not all(isinstance(s, FIS) for s in systems):
        raise TypeError(f"fis must be a FIS or a sequence of 6 FIS objects, got {type(fis).__name__}")
    out["fis"] = [_fis_record(s) for s in systems]
    out["samples"] = given.get("samples", 101)
    out["sampling"] = given.get("sampling", "linspace")
    return out


def _build_controller(settings: dict, gains: Any) -> Controller:
    name = settings["name"]
    if name == "fuzzy_pid":
        systems = [_fis_from_record(r) for r in settings["fis"]]
        return FuzzyPID(
            gains,
            systems[0] if len(systems) == 1 else systems,
            settings["error_frame"],
            settings["feedforward"],
            samples=settings["samples"],
            sampling=settings["sampling"],
        )
    if name == "pid":
        return PID(gains, settings["error_frame"], settings["feedforward"])
    return Kanayama(*np.asarray(gains, dtype=float))


def default_bounds(controller: str = "fuzzy_pid", robot: Robot | None = None) -> np.ndarray:
    """The default search box of a controller's gains (see the module notes for why).

    Parameters
    ----------
    controller : {"fuzzy_pid", "pid", "kanayama"}
    robot : Robot, optional
        Only used by "kanayama" (``kx <= 2 / dt``). Default ``Robot()`` (dt = 0.1 s).

    Returns
    -------
    ndarray, shape (n_gains, 2)
        ``(lower, upper)`` per gain, in the order of the controller's gain names.
    """
    name = _name("controller", controller, CONTROLLERS)
    if name == "fuzzy_pid":
        block = [(0.0, 5.0), (0.0, 1.0), (-5.0, 5.0), (-5.0, 5.0)]  # Ke, Kd, alpha, beta
        return np.array(block * 6)
    if name == "pid":
        return np.array([(-30.0, 30.0), (-25.0, 25.0), (-5.0, 5.0)] * 6)  # kp, ki, kd
    dt = (robot or Robot()).dt
    return np.array([(0.0, 2.0 / dt), (0.0, 256.0), (0.0, 64.0)])


def _resolve_bounds(bounds: Any, controller: str, robot: Robot) -> np.ndarray:
    names = _GAIN_NAMES[controller]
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


def _scenario_records(reference: Any, initial_pose: Any, disturbance: Any) -> list[dict]:
    out = []
    for s in _scenarios(reference, initial_pose, disturbance):
        ref, pose, dist, weight = s._core_tuple()
        name = getattr(s.reference, "name", None)
        out.append(
            {
                "name": name if isinstance(name, str) else None,
                "reference": {c: ref[:, k] for k, c in enumerate(("t", "x", "y", "theta", "v", "omega"))},
                "initial_pose": pose,
                "disturbance": dist,
                "weight": weight,
            }
        )
    return out


def _scenarios_from_records(records: list) -> list[Scenario]:
    from ..trajectories import Reference

    out = []
    for r in records:
        cols = [np.asarray(r["reference"][c], dtype=float) for c in ("t", "x", "y", "theta", "v", "omega")]
        ref = Reference(*cols, initial_pose=r["initial_pose"], name=r["name"] or "reference")
        dist = None if r["disturbance"] is None else np.asarray(r["disturbance"], dtype=float)
        out.append(Scenario(ref, np.asarray(r["initial_pose"], dtype=float), dist, float(r["weight"])))
    return out


def _robot_record(robot: Robot) -> dict:
    return {f.name: getattr(robot, f.name) for f in dataclasses.fields(robot)}


def _robot_from_record(rec: dict) -> Robot:
    return Robot(**rec)


def _cost_from_settings(settings: dict, threads: int | None) -> PopulationCost | _recipes.CostSum:
    c = settings["cost"]
    template = _build_controller(settings["controller"], np.zeros(len(settings["gain_names"])))
    scenarios = _scenarios_from_records(settings["scenarios"])
    robot = _robot_from_record(settings["robot"])
    options = dict(
        window=c["window"],
        weights=tuple(c["weights"]),
        effort=c["effort"],
        divergence_cost=_real_of(c["divergence_cost"], "divergence_cost"),
        runaway_bound=c["runaway_bound"],
        threads=threads,
    )
    if isinstance(c["smoothness"], list):  # a staged run: one part per scenario, each its own smoothness
        return _recipes.CostSum([
            PopulationCost(sc, robot, controller=template, smoothness=sm, cell_scale=c["cell_scale"], **options)
            for sc, sm in zip(scenarios, c["smoothness"])
        ])
    return PopulationCost(scenarios, robot, controller=template, smoothness=c["smoothness"], **options)


def _reference_tv(record: dict, robot: Robot) -> float:
    ref = record["reference"]
    return _recipes.reference_total_variation(*robot.body_to_wheels(ref["v"], ref["omega"]))


def _offset_record(record: dict, offset: tuple[float, float], weight: float) -> dict:
    # The start shifted to the left of the path's first pose (its normal) and turned: a start off the path.
    x, y, th = (float(v) for v in record["initial_pose"])
    lateral, heading = offset
    out = dict(record)
    out["initial_pose"] = np.array([x - lateral * math.sin(th), y + lateral * math.cos(th), th + heading])
    out["name"] = f"{record['name'] or 'reference'} (offset start)"
    out["weight"] = float(record["weight"]) * weight
    return out


def _normalized(settings: dict) -> dict:
    """The settings as they read back from JSON (what a checkpoint compares against)."""
    return json.loads(_canonical(jsonable(settings)))


def _differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            out += _differences(a.get(k, "<missing>"), b.get(k, "<missing>"), f"{prefix}{k}.")
        return out
    if a == b:
        return []
    where = prefix[:-1]
    if isinstance(a, (list, dict)) or isinstance(b, (list, dict)):
        return [f"{where} differs"]
    return [f"{where}: checkpoint {a!r}, now {b!r}"]


# -- progress bar ----------------------------------------------------------------------------------------------


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class _ProgressBar:
    """One status line on a stream, redrawn in place with a carriage return at most every ``interval`` s."""

    def __init__(self, generations: int, stream: Any, start_generation: int = 0, interval: float = 0.1) -> None:
        self.generations, self.stream, self.interval = generations, stream, interval
        self.start_generation = start_generation
        self.t0 = time.perf_counter()
        self.last_draw = -math.inf
        self.width = 0

    def update(self, nit: int, nfev: int, best: float, force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self.last_draw < self.interval and nit < self.generations:
            return
        self.last_draw = now
        frac = min(1.0, nit / self.generations)
        filled = int(round(24 * frac))
        elapsed = now - self.t0
        done = nit - self.start_generation
        eta = elapsed / done * (self.generations - nit) if done > 0 else math.inf
        line = (
            f"tune [{'#' * filled}{'.' * (24 - filled)}] {nit}/{self.generations} gen  {nfev} evals  "
            f"best {best:.4g}  {_duration(elapsed)} elapsed  eta {_duration(eta)}"
        )
        pad = " " * max(0, self.width - len(line))
        self.width = len(line)
        try:
            self.stream.write("\r" + line + pad)
            self.stream.flush()
        except (OSError, ValueError):  # a closed or broken stderr must not stop the run
            pass

    def close(self, message: str) -> None:
        try:
            self.stream.write(f"  ({message})\n")
            self.stream.flush()
        except (OSError, ValueError):
            pass


# -- the result ------------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True, eq=False)
class TuneResult:
    """What :func:`tune` returns, and what :meth:`save` / :func:`load_result` store.

    Attributes
    ----------
    x : ndarray, shape (n_gains,)
        The best gains found (the best point evaluated), in the order of :attr:`gain_names`.
    fun : float
        Their cost.
    history : ndarray, shape (nit,)
        Best cost after each generation (non-increasing).
    nfev : int
        Closed-loop evaluations (one per candidate; each runs every scenario).
    nit : int
        Generations evaluated.
    elapsed : float
        Wall time [s], summed over the segments of a resumed run.
    message : str
        Why the run ended: the optimizer's message (e.g. "maximum number of generations reached",
        "stopped by callback", "interrupted").
    success : bool
        True if the whole budget was used.
    seed : int
        The optimizer's seed.
    settings : dict
        Everything the run depended on: controller (name and structure, FIS as .fis text), optimizer (name and
        every option), bounds, gain names, cost options, scenarios (reference arrays, start poses,
        disturbances, weights), robot, seed, threads. :meth:`rerun` repeats the run from it.
    version : str
        The fpid version that made the run.
    nan_count : int
        Evaluations whose cost was NaN (ranked as +inf).
    warnings : tuple of str or None
        What the quality check after tuning found (``compare_baseline=True``): divergence, saturation,
        chatter, or a result clearly worse than a Kanayama baseline; each was also issued as a
        ``UserWarning``. Empty when the check found nothing, None when it was off (``compare_baseline=False``)
        or the run was interrupted.
    """

    x: np.ndarray
    fun: float
    history: np.ndarray
    nfev: int
    nit: int
    elapsed: float
    message: str
    success: bool
    seed: int
    settings: dict
    version: str
    nan_count: int = 0
    warnings: tuple[str, ...] | None = None

    @property
    def gain_names(self) -> tuple[str, ...]:
        return tuple(self.settings["gain_names"])

    @property
    def gains(self) -> dict[str, float]:
        """The best gains by name."""
        return dict(zip(self.gain_names, map(float, self.x)))

    @property
    def bounds(self) -> np.ndarray:
        """The search box used, shape (n_gains, 2) (for a mirrored recipe: the gain ranges it covers)."""
        return np.array(self.settings["bounds"], dtype=float)

    @property
    def recipe(self) -> Recipe:
        """The recipe the run followed, with every override applied (stages complete with their options)."""
        return Recipe.from_record(self.settings["recipe"])

    def controller(self) -> Controller:
        """A new controller of the tuned structure (FIS, error frame, feed-forward) with the best gains."""
        return _build_controller(self.settings["controller"], self.x)

    def robot(self) -> Robot:
        """The robot the gains were tuned on."""
        return _robot_from_record(self.settings["robot"])

    def scenarios(self) -> list[Scenario]:
        """The tuning scenarios, rebuilt from the stored arrays."""
        return _scenarios_from_records(self.settings["scenarios"])

    def cost(self, threads: int | None = None) -> PopulationCost:
        """The tuning cost, rebuilt: ``result.cost()(result.x[None])[0] == result.fun``."""
        return _cost_from_settings(self.settings, threads)

    def rerun(self, **overrides: Any) -> TuneResult:
        """Run :func:`tune` again with the stored settings (same seed: the same result).

        ``overrides`` are passed to :func:`tune` (e.g. ``progress=False``, ``threads=1``, ``seed=3``,
        ``generations=2000``).
        """
        s = self.settings
        c = dict(s["controller"])
        name = c.pop("name")
        if name == "fuzzy_pid":
            systems = [_fis_from_record(r) for r in c["fis"]]
            c["fis"] = systems[0] if len(systems) == 1 else systems
        if name == "kanayama":
            c = {}
        args: dict[str, Any] = dict(
            reference=self.scenarios(),
            controller=name,
            seed=s["seed"],
            robot=self.robot(),
            threads=s["threads"],
            compare_baseline=self.warnings is not None,
            **c,
        )
        if "recipe" in s:  # the effective recipe holds the stages, bounds and cost options
            args["recipe"] = self.recipe
        else:  # a result saved before recipes existed
            opt = dict(s["optimizer"])
            args.update(
                optimizer=opt.pop("name"),
                bounds=self.bounds,
                **{
                    k: (tuple(v) if k == "weights" else _real_of(v, k) if k == "divergence_cost" else v)
                    for k, v in s["cost"].items()
                },
                **opt,
            )
        args.update(overrides)
        return tune(**args)

    def save(self, path: str | os.PathLike) -> Path:
        """Write the result to a JSON file, atomically (temporary file in the same folder, fsync, rename).

        Returns
        -------
        pathlib.Path
            ``path``; :func:`load_result` reads it back.
        """
        content = {
            "x": self.x,
            "fun": self.fun,
            "history": self.history,
            "nfev": self.nfev,
            "nit": self.nit,
            "elapsed": self.elapsed,
            "message": self.message,
            "success": self.success,
            "seed": self.seed,
            "version": self.version,
            "nan_count": self.nan_count,
            "warnings": None if self.warnings is None else list(self.warnings),
            "gains": self.gains,
            "settings": self.settings,
        }
        return _write_container(path, _RESULT_FORMAT, content)

    def __repr__(self) -> str:
        s = self.settings
        return (
            f"<TuneResult {s['controller']['name']} by {s['optimizer']['name']}: fun={self.fun:.6g} "
            f"nit={self.nit} nfev={self.nfev} elapsed={self.elapsed:.3g}s message={self.message!r}>"
        )


def load_result(path: str | os.PathLike) -> TuneResult:
    """Read a :class:`TuneResult` written by :meth:`TuneResult.save`.

    Raises
    ------
    ValueError
        If the file is not a saved result, or is corrupt (not JSON, or its content does not match its
        checksum).
    """
    c = _read_container(path, _RESULT_FORMAT, "result file")
    try:
        return TuneResult(
            x=_reals_of(c["x"], "x"),
            fun=_real_of(c["fun"], "fun"),
            history=_reals_of(c["history"], "history"),
            nfev=int(c["nfev"]),
            nit=int(c["nit"]),
            elapsed=float(c["elapsed"]),
            message=str(c["message"]),
            success=bool(c["success"]),
            seed=int(c["seed"]),
            settings=c["settings"],
            version=str(c["version"]),
            nan_count=int(c["nan_count"]),
            warnings=None if c.get("warnings") is None else tuple(str(w) for w in c["warnings"]),
        )
    except (KeyError, TypeError) as e:
        raise ValueError(f"result file {os.fspath(path)!r} is corrupt: missing or bad field {e}") from None


# -- checkpoints -------------------------------------------------------------------------------------------------


def _state_from_json(state: Any, where: str) -> dict:
    if not isinstance(state, dict):
        raise ValueError(f"{where}: the optimizer state is missing")
    out = dict(state)
    try:
        for key in ("x", "f", "v", "p", "pf", "best_x", "history"):
            if key in out:
                out[key] = _reals_of(out[key], key)
        for key in ("alpha", "best_f"):
            if key in out:
                out[key] = _real_of(out[key], key)
        if isinstance(out.get("settings"), dict):
            st = dict(out["settings"])
            st["lower"] = _reals_of(st["lower"], "lower").tolist()
            st["upper"] = _reals_of(st["upper"], "upper").tolist()
            out["settings"] = st
    except (KeyError, ValueError) as e:
        raise ValueError(f"{where} is corrupt: {e}") from None
    return out


def _load_checkpoint(path: Any, settings: dict) -> tuple[dict, float]:
    where = f"checkpoint {os.fspath(path)!r}"
    c = _read_container(path, _CHECKPOINT_FORMAT, "checkpoint")
    version = c.get("version")
    if version != _version():
        raise ValueError(
            f"{where} was written by fpid {version}; this is fpid {_version()} (resume with the version that wrote it)"
        )
    saved = c.get("settings")
    if not isinstance(saved, dict):
        raise ValueError(f"{where} is corrupt: no settings")
    ours = {k: v for k, v in _normalized(settings).items() if k != "threads"}
    theirs = {k: v for k, v in saved.items() if k != "threads"}
    diff = _differences(theirs, ours)
    if diff:
        shown = "; ".join(diff[:5]) + (f"; and {len(diff) - 5} more" if len(diff) > 5 else "")
        raise ValueError(f"{where} belongs to a run with other settings: {shown}")
    elapsed = c.get("elapsed", 0.0)
    return _state_from_json(c.get("state"), where), float(elapsed) if isinstance(elapsed, (int, float)) else 0.0


def _write_checkpoint(path: Any, settings_json: dict, state: dict, elapsed: float, seed: int) -> None:
    content = {"version": _version(), "seed": seed, "elapsed": elapsed, "settings": settings_json, "state": state}
    _write_container(path, _CHECKPOINT_FORMAT, content)


# -- tune ----------------------------------------------------------------------------------------------------------


def tune(
    reference: Any,
    controller: Any = "fuzzy_pid",
    optimizer: str | None = None,
    bounds: Any = None,
    seed: int = 0,
    *,
    recipe: str | Recipe | None = None,
    compare_baseline: bool = True,
    robot: Robot | None = None,
    initial_pose: Any = None,
    disturbance: Any = None,
    error_frame: str | None = None,
    feedforward: bool | None = None,
    fis: Any = None,
    samples: int | None = None,
    sampling: str | None = None,
    window: str | None = None,
    weights: Sequence[float] | None = None,
    smoothness: float | None = None,
    effort: float | None = None,
    divergence_cost: float | None = None,
    runaway_bound: float | None = None,
    threads: int | None = None,
    progress: bool | None = None,
    callback: Callable | None = None,
    checkpoint: str | os.PathLike | None = None,
    checkpoint_every: int = 10,
    resume: str | os.PathLike | None = None,
    **optimizer_options: Any,
) -> TuneResult:
    """Tune a tracking controller's gains on one reference or several scenarios, in C++.

    Parameters
    ----------
    reference : Reference, Scenario or sequence of them
        One reference (with ``initial_pose`` / ``disturbance`` below), or several :class:`~fpid_core.Scenario`
        whose weighted costs are summed, e.g. the nominal and the robustness case of the paper at once::

            [Scenario(infinity()), Scenario(infinity(), ROBUST_START["infinity"], "paper")]
    controller : {"fuzzy_pid", "pid", "kanayama"} or a controller object
        The structure to tune: the paper's 24-gain fuzzy PI+PD (:class:`~fpid_core.FuzzyPID`), the 18-gain
        linear PID with the same loops, or Kanayama's 3 gains. A controller object gives the structure
        (its gains are ignored).
    optimizer : {"firefly", "pso"} or None
        :func:`fpid_core.optimize.firefly` (the paper's) or :func:`fpid_core.optimize.pso`: one run of it
        replaces the recipe's stages. None: the recipe's stages.
    bounds : None, array_like of shape (n_gains, 2), or dict
        The search box, on the controller's own gains (it replaces the recipe's box and parametrisation).
        None: the recipe's (for "paper", :func:`default_bounds`). A dict maps gain names (``"Ke_x_L"``, see
        :data:`~fpid_core.controllers.FUZZY_PID_GAIN_NAMES`) or gain kinds applying to every block (``"Ke"``,
        ``"alpha"``, ``"kp"``) to ``(lower, upper)``; unnamed gains keep their defaults.
    recipe : {"default", "paper", "protocol"}, Recipe or None, optional
        How to search (:mod:`fpid_core.recipes`): parametrisation, bounds, feed-forward, optimizer stages,
        cost. None (default): ``"default"``, unless ``optimizer``, ``bounds``, an optimizer option,
        ``checkpoint`` or ``resume`` is given; then ``"paper"``, the single paper-literal run ``tune`` always
        made, so such calls behave exactly as before. Explicit arguments override the recipe: ``optimizer``
        replaces its stages by one run, optimizer options (``n``, ``generations``, ...) apply to every stage
        whose optimizer takes them,
        ``bounds`` sets the box on the full gains, ``feedforward`` and the cost options replace its own (an
        explicit ``smoothness`` is the raw weight). ``result.recipe`` is the recipe with every override.
    compare_baseline : bool, optional
        After tuning, check the result (default True) and warn (``UserWarning``, and ``result.warnings``)
        when it diverges, when its commands sit at the wheel-speed limit in more than
        :data:`SATURATION_SHARE` of the samples, when their total variation exceeds :data:`CHATTER_K` times
        the reference wheel speeds' own, or when its ``mse_path`` exceeds :data:`WORSE_FACTOR` times that of
        a Kanayama controller tuned on the same scenarios and robot with :data:`BASELINE_RECIPE` (plus
        :data:`WORSE_FLOOR`), both measured by ``mse_path`` summed over the scenarios. False skips the
        check (and its cost: one small Kanayama tuning).
    seed : int, numpy.random.Generator or None, optional
        The optimizer's seed (default 0; the same seed gives the same result bit for bit, for any
        ``threads``). None draws a fresh one; the seed used is ``result.seed``.
    robot : Robot, optional
        Default ``Robot(dt=<step of the first reference>)``.
    initial_pose, disturbance : optional
        For a single plain ``reference``, as for :func:`fpid_core.simulate`.
    error_frame, feedforward, fis, samples, sampling : optional
        Controller structure (see :class:`~fpid_core.FuzzyPID`; "pid" takes ``error_frame`` and
        ``feedforward``). Defaults: robot frame, no feed-forward, the paper FLC, 101 linspace samples.
    window, weights, smoothness, effort, divergence_cost, runaway_bound : optional
        Cost options of :class:`~fpid_core.PopulationCost`; None: the recipe's (for "paper": ``mse_x + mse_y
        + mse_theta`` on the paper window, +inf for a diverged rollout).
    threads : int or None, optional
        Rollout threads (None: all cores). Does not change the result.
    progress : bool or None, optional
        Progress bar on stderr; None (default): on when stderr is a terminal.
    callback : callable, optional
        ``callback(intermediate)`` after every generation (``x``, ``fun``, ``nit``, ``nfev``, ``state``);
        returning True stops the run (``message == "stopped by callback"``). In a staged recipe the
        intermediate is the current stage's (``x`` in its searched coordinates, ``nit`` and ``nfev`` counted
        within the stage).
    checkpoint : path, optional
        Single-stage runs on the full gains only (e.g. ``recipe="paper"``). JSON file to write the
        optimizer's complete state to every ``checkpoint_every`` generations and when
        the run ends (also on Ctrl-C), atomically.
    checkpoint_every : int, optional
        Generations between checkpoints (default 10).
    resume : path, optional
        A checkpoint of a run with the same settings, seed and fpid version: the run continues from it and
        ends exactly as the uninterrupted run (x, fun, history bit for bit). May be the same file as
        ``checkpoint``.
    **optimizer_options
        Passed to every stage of the recipe (with "paper", the one firefly run; missing options take the
        optimizer's defaults): for "firefly" ``n`` (20), ``generations`` (1000),
        ``alpha`` (0.5), ``beta_min`` (0.2), ``beta0`` (1), ``gamma`` (1), ``alpha_decay`` (1e-4 / 0.9),
        ``normalized_distance`` (False, Yang's raw distances; True measures them on the bound-normalised box
        so that ``gamma`` means the same for every gain), ``max_evals`` (None); for "pso" ``n``,
        ``generations``, ``chi``, ``c1``, ``c2``, ``velocity_clamp``, ``max_evals``.

    Returns
    -------
    TuneResult

    Raises
    ------
    ValueError, TypeError
        For unknown controller / optimizer / recipe / option names, bounds of the wrong shape, non-finite or with
        lower >= upper, bad option values or types (the message names the parameter), a checkpoint that
        is corrupt or belongs to another run, or a checkpoint asked of a staged recipe.

    Notes
    -----
    Ctrl-C during the run returns the best result so far with ``message == "interrupted"`` (and writes a
    last checkpoint when ``checkpoint`` is set); it is checked once per generation.

    Examples
    --------
    >>> import fpid_core
    >>> from fpid_core.trajectories import infinity
    >>> res = fpid_core.tune(infinity(duration=10), n=6, generations=3, progress=False, compare_baseline=False)
    >>> res.nfev, res.x.shape
    (18, (24,))
    """
    t_start = time.perf_counter()
    rec = _effective_recipe(
        recipe, optimizer, bounds, optimizer_options, checkpoint, resume,
        {"window": window, "weights": weights, "smoothness": smoothness, "effort": effort,
         "divergence_cost": divergence_cost, "runaway_bound": runaway_bound},
    )
    if not isinstance(compare_baseline, (bool, np.bool_)):
        raise TypeError(f"compare_baseline must be True or False, got {compare_baseline!r}")
    if feedforward is None and isinstance(controller, str) and controller != "kanayama":
        feedforward = rec.feedforward
    ctrl = _controller_settings(
        controller,
        {"error_frame": error_frame, "feedforward": feedforward, "fis": fis, "samples": samples, "sampling": sampling},
    )
    seed = _checks.seed(seed)
    plain = not isinstance(reference, (Scenario, list, tuple))
    records = _scenario_records(reference, initial_pose, disturbance)
    first = np.column_stack([records[0]["reference"][c] for c in ("t", "x", "y", "theta", "v", "omega")])
    rob = _robot_for(robot, first)
    if bounds is not None:
        rec = rec.replace(parametrization="full", bounds=_resolve_bounds(bounds, ctrl["name"], rob).tolist())
    if progress is not None and not isinstance(progress, (bool, np.bool_)):
        raise TypeError(f"progress must be True, False or None, got {progress!r}")
    if callback is not None and not callable(callback):
        raise TypeError(f"callback must be callable or None, got {type(callback).__name__}")
    checkpoint_every = _checks.integer("checkpoint_every", checkpoint_every, 1)
    for name, value in (("checkpoint", checkpoint), ("resume", resume)):
        if value is not None and not isinstance(value, (str, os.PathLike)):
            raise TypeError(f"{name} must be a path or None, got {type(value).__name__}")
    if progress is None:
        isatty = getattr(sys.stderr, "isatty", None)
        show = bool(isatty()) if callable(isatty) else False
    else:
        show = bool(progress)

    template = _build_controller(ctrl, np.zeros(len(_GAIN_NAMES[ctrl["name"]])))
    common = {
        "controller": ctrl,
        "gain_names": list(_GAIN_NAMES[ctrl["name"]]),
        "recipe": rec.to_record(),
        "robot": _robot_record(rob),
        "seed": seed,
    }
    if _single_run(rec, plain):
        result = _tune_single(rec, records, rob, template, common, threads, show, callback, checkpoint,
                              checkpoint_every, resume, t_start)
    else:
        for name, value in (("checkpoint", checkpoint), ("resume", resume)):
            if value is not None:
                raise ValueError(
                    f"{name} needs a single-stage recipe on the full gains (e.g. recipe='paper'); recipe "
                    f"{rec.name!r} has {len(rec.stages)} stage(s) on {rec.parametrization} gains"
                )
        if plain and rec.offset_start is not None:
            records.append(_offset_record(records[0], rec.offset_start, rec.offset_weight))
        result = _tune_staged(rec, records, rob, template, common, threads, show, callback, t_start)
    if compare_baseline and result.message != "interrupted":
        found = _quality_warnings(result, rec, threads)
        for w in found:
            _warnings.warn(w, UserWarning, stacklevel=2)
        result = dataclasses.replace(result, warnings=tuple(found))
    return result


# -- recipes, single-stage and staged runs, quality checks --------------------------------------------------------

#: The baseline's budget: a few hundred cheap Kanayama rollouts, enough for its 3 gains.
BASELINE_RECIPE = Recipe(
    name="baseline",
    description="Kanayama baseline of the quality check: firefly 10 x 15 on normalised distances",
    stages=({"optimizer": "firefly", "n": 10, "generations": 15, "normalized_distance": True},),
    divergence_cost=1e9,
    runaway_bound=1e3,
)
#: Warn when the tuned controller's ``mse_path`` (``mse_x + mse_y + mse_theta`` on the recipe's window,
#: summed over the tuning scenarios with their weights) exceeds ``WORSE_FACTOR`` times the baseline's plus
#: ``WORSE_FLOOR`` (1 mm RMS per cell: below it both track so well that the ratio means nothing).
WORSE_FACTOR, WORSE_FLOOR = 2.0, 1e-6
#: Warn when a scenario's commands sit at the wheel-speed limit in more than this share of its samples.
SATURATION_SHARE = 0.05
#: Warn when the commands' total variation (from rest, strict window) exceeds ``CHATTER_K`` times the
#: reference wheel speeds' own: a start off the path legitimately adds a few times the reference's on a slow
#: path (3.4 x on the paper's infinity from its 1.2 rad heading error), a badly tuned controller 100-200 x.
CHATTER_K = 5.0


def _effective_recipe(recipe: Any, optimizer: Any, bounds: Any, options: dict, checkpoint: Any, resume: Any,
                      cost: dict) -> Recipe:
    # Explicit search arguments without a recipe mean what they always meant: the paper's single run.
    if recipe is None:
        explicit = (optimizer is not None or bounds is not None or bool(options) or checkpoint is not None
                    or resume is not None)
        rec = RECIPES["paper" if explicit else "default"]
    else:
        rec = _recipes.get_recipe(recipe)
    if optimizer is not None:
        stages: list[dict] = [{"optimizer": _name("optimizer", optimizer, OPTIMIZERS), **options}]
    else:
        # An option goes to every stage whose optimizer takes it (``normalized_distance`` to the firefly
        # only); one that no stage takes is reported by the first stage's check.
        takes = [{k: v for k, v in options.items() if k in _OPTION_KINDS[st["optimizer"]]} for st in rec.stages]
        unused = {k: v for k, v in options.items() if not any(k in t for t in takes)}
        stages = [{**st, **t, **(unused if i == 0 else {})} for i, (st, t) in enumerate(zip(rec.stages, takes))]
    full = []
    for st in stages:
        st = dict(st)
        name = st.pop("optimizer")
        shrink = st.pop("shrink", None)
        full.append({"optimizer": name, **({} if shrink is None else {"shrink": shrink}),
                     **_optimizer_options(name, st)})
    given = {k: v for k, v in cost.items() if v is not None}
    if given.get("smoothness"):
        given["smoothness_units"] = "raw"  # an explicit weight keeps its old meaning (zero means the same in any)
    if "weights" in given:
        given["weights"] = tuple(given["weights"])
    return rec.replace(stages=tuple(full), **given)


def _single_run(rec: Recipe, plain: bool) -> bool:
    # What tune() always ran: one optimizer on the controller's own gains, one PopulationCost (native
    # objective, checkpoints).
    return (
        rec.parametrization == "full"
        and len(rec.stages) == 1
        and "shrink" not in rec.stages[0]
        and (rec.offset_start is None or not plain)
        and rec.cell_scale == "linear"
        and (rec.smoothness == 0 or rec.smoothness_units == "raw")
    )


def _core_scenario(r: dict) -> Scenario:
    ref = np.column_stack([r["reference"][c] for c in ("t", "x", "y", "theta", "v", "omega")])
    return Scenario(ref, r["initial_pose"], r["disturbance"], r["weight"])


def _recipe_cost(rec: Recipe, scenarios: Any, rob: Robot, template: Controller, threads: Any, smoothness: float,
                 cell_scale: str = "linear") -> PopulationCost:
    return PopulationCost(
        scenarios, rob, controller=template, window=rec.window, weights=rec.weights, smoothness=smoothness,
        effort=rec.effort, divergence_cost=rec.divergence_cost, runaway_bound=rec.runaway_bound, threads=threads,
        cell_scale=cell_scale,
    )


def _cost_record(cost: PopulationCost, smoothness: Any) -> dict:
    return {
        "window": cost.window,
        "weights": list(cost.weights),
        "smoothness": smoothness,
        "effort": cost.effort,
        "divergence_cost": cost.divergence_cost,
        "runaway_bound": cost.runaway_bound,
    }


def _tune_single(rec: Recipe, records: list, rob: Robot, template: Controller, common: dict, threads: Any,
                 show: bool, callback: Any, checkpoint: Any, checkpoint_every: int, resume: Any,
                 t_start: float) -> TuneResult:
    stage = dict(rec.stages[0])
    optimizer = stage.pop("optimizer")
    options = stage
    name = common["controller"]["name"]
    box = default_bounds(name, rob) if rec.bounds == "default" else _resolve_bounds(np.array(rec.bounds), name, rob)
    cost = _recipe_cost(rec, [_core_scenario(r) for r in records], rob, template, threads, rec.smoothness)
    seed = common["seed"]
    settings = {
        "controller": common["controller"],
        "gain_names": common["gain_names"],
        "bounds": box,
        "optimizer": {"name": optimizer, **options},
        "cost": _cost_record(cost, cost.smoothness),
        "scenarios": records,
        "robot": common["robot"],
        "seed": seed,
        "threads": None if threads is None else cost.threads,
        "recipe": common["recipe"],
    }
    settings_json = _normalized(settings)

    state, elapsed_before = None, 0.0
    if resume is not None:
        state, elapsed_before = _load_checkpoint(resume, settings)
    start_generation = 0 if state is None else int(state.get("generation", 0))

    bar = _ProgressBar(options["generations"], sys.stderr, start_generation) if show else None
    best: dict[str, Any] = {}
    history: list[float] = [] if state is None else list(state["history"])

    def hook(intermediate: optimize.OptimizeResult) -> bool:
        best.update(
            x=np.array(intermediate.x),
            fun=float(intermediate.fun),
            nit=int(intermediate.nit),
            nfev=int(intermediate.nfev),
        )
        history.append(best["fun"])
        if bar is not None:
            bar.update(intermediate.nit, intermediate.nfev, intermediate.fun)
        if checkpoint is not None and intermediate.nit % checkpoint_every == 0:
            st = intermediate.state
            if st is not None:
                _write_checkpoint(checkpoint, settings_json, st, elapsed_before + time.perf_counter() - t_start, seed)
        return bool(callback(intermediate)) if callback is not None else False

    run = _OPTIMIZER_FUNCTIONS[optimizer]
    try:
        try:
            raw = run(cost, box, seed=seed, callback=hook, resume=state, **options)
        except ValueError as e:
            if state is not None and str(e).startswith("resume state"):
                raise ValueError(f"checkpoint {os.fspath(resume)!r}: {e}") from None
            raise
        elapsed = elapsed_before + time.perf_counter() - t_start
        result = TuneResult(
            x=np.array(raw.x),
            fun=float(raw.fun),
            history=np.array(raw.history),
            nfev=int(raw.nfev),
            nit=int(raw.nit),
            elapsed=elapsed,
            message=raw.message,
            success=bool(raw.success),
            seed=seed,
            settings=settings_json,
            version=_version(),
            nan_count=int(raw.nan_count),
        )
        final_state = raw.state
    except KeyboardInterrupt:
        # Only reached if Ctrl-C landed outside the optimizer's own handling (which returns "interrupted").
        if not best:
            raise
        result = _interrupted(best, history, elapsed_before + time.perf_counter() - t_start, settings_json)
        final_state = None
    if bar is not None:
        bar.update(result.nit, result.nfev, result.fun, force=True)
        bar.close(result.message)
    if checkpoint is not None and final_state is not None:
        try:
            _write_checkpoint(checkpoint, settings_json, final_state, result.elapsed, seed)
        except KeyboardInterrupt:  # a second Ctrl-C: the last periodic checkpoint stays valid
            pass
    return result


def _interrupted(best: dict, history: list, elapsed: float, settings_json: dict) -> TuneResult:
    return TuneResult(
        x=best["x"],
        fun=best["fun"],
        history=np.array(history),
        nfev=best["nfev"],
        nit=best["nit"],
        elapsed=elapsed,
        message="interrupted",
        success=False,
        seed=settings_json["seed"],
        settings=settings_json,
        version=_version(),
    )


def _search_box(rec: Recipe, kind: str, rob: Robot) -> _recipes.SearchBox:
    names = _GAIN_NAMES[kind]
    if rec.bounds == "mirrored" or isinstance(rec.bounds, Mapping):
        spec = _recipes.MIRRORED_BOUNDS if rec.bounds == "mirrored" else rec.bounds
        if kind not in spec:
            raise ValueError(f"recipe {rec.name!r} has no bounds for controller {kind!r}")
        return _recipes.SearchBox(_recipes.flat_bounds(kind, rec.parametrization, spec[kind],
                                                       f"recipe {rec.name!r} bounds for {kind}"))
    box = default_bounds(kind, rob) if rec.bounds == "default" else _resolve_bounds(np.array(rec.bounds), kind, rob)
    return _recipes.SearchBox(list(zip(names, box.tolist())))


def _tune_staged(rec: Recipe, records: list, rob: Robot, template: Controller, common: dict, threads: Any,
                 show: bool, callback: Any, t_start: float) -> TuneResult:
    kind = common["controller"]["name"]
    box = _search_box(rec, kind, rob)
    smooth = [rec.smoothness / _reference_tv(r, rob) if rec.smoothness_units == "reference_tv" else rec.smoothness
              for r in records]
    parts = [_recipe_cost(rec, _core_scenario(r), rob, template, threads, sm, rec.cell_scale)
             for r, sm in zip(records, smooth)]
    total = _recipes.CostSum(parts)
    seed = common["seed"]
    # Stage k > 0 gets its own stream, derived from the one seed.
    seeds = [seed] + [(seed * 1_000_003 + k) % 2**64 for k in range(1, len(rec.stages))]
    # The gain-space box the search covers (its corners; the mirroring flips signs, so sort each pair).
    corners = _recipes.expand_gains(kind, rec.parametrization, box.params(np.vstack([box.lo, box.hi])))
    settings = {
        "controller": common["controller"],
        "gain_names": common["gain_names"],
        "bounds": np.sort(corners.T, axis=1),
        "optimizer": {"name": "+".join(st["optimizer"] for st in rec.stages)},
        "search": {"names": box.names},
        "cost": {**_cost_record(parts[0], smooth), "cell_scale": rec.cell_scale},
        "scenarios": records,
        "robot": common["robot"],
        "seed": seed,
        "threads": None if threads is None else parts[0].threads,
        "recipe": common["recipe"],
    }
    settings_json = _normalized(settings)
    generations = sum(int(st["generations"]) for st in rec.stages)
    bar = _ProgressBar(generations, sys.stderr) if show else None
    best: dict[str, Any] = {}
    history: list[float] = []
    count = {"nit": 0, "nfev_before": 0, "nfev_stage": 0}

    def hook(intermediate: optimize.OptimizeResult) -> bool:
        if intermediate.nit == 1:  # a new stage started: carry the previous stage's evaluations
            count["nfev_before"] += count["nfev_stage"]
        count["nfev_stage"] = int(intermediate.nfev)
        count["nit"] += 1
        nfev = count["nfev_before"] + count["nfev_stage"]
        if not best or intermediate.fun < best["fun"]:
            best.update(z=np.array(intermediate.x), fun=float(intermediate.fun))
        best.update(nit=count["nit"], nfev=nfev)
        history.append(best["fun"])
        if bar is not None:
            bar.update(count["nit"], nfev, best["fun"])
        return bool(callback(intermediate)) if callback is not None else False

    def gains(z: np.ndarray) -> np.ndarray:
        return _recipes.expand_gains(kind, rec.parametrization, box.params(z))[0]

    try:
        run = _recipes.run_stages(total.searched(kind, rec.parametrization, box), box, rec.stages, seeds, hook)
        result = TuneResult(
            x=gains(run["best_z"]),
            fun=run["best_f"],
            history=np.minimum.accumulate(np.asarray(run["history"])),
            nfev=run["nfev"],
            nit=run["nit"],
            elapsed=time.perf_counter() - t_start,
            message=run["message"],
            success=run["message"] in (MESSAGES["generations"], MESSAGES["max_evals"]),
            seed=seed,
            settings=settings_json,
            version=_version(),
            nan_count=run["nan_count"],
        )
    except KeyboardInterrupt:
        if not best:
            raise
        best["x"] = gains(best["z"])
        result = _interrupted(best, history, time.perf_counter() - t_start, settings_json)
    if bar is not None:
        bar.update(result.nit, result.nfev, result.fun, force=True)
        bar.close(result.message)
    return result


def _mse_path(scenarios: list, sims: list, window: str) -> float:
    # The paper's metric, mse_x + mse_y + mse_theta, summed over the scenarios with their weights: the cost
    # the baseline is tuned on, whatever the recipe's own cost is.
    return float(sum(sc.weight * sim.metrics[window]["mse_path"] for sc, sim in zip(scenarios, sims)))


def _quality_warnings(result: TuneResult, rec: Recipe, threads: Any) -> list[str]:
    """The result's problems, one sentence each: divergence, saturation, chatter, worse than the baseline."""
    rob, scenarios, ctrl = result.robot(), result.scenarios(), result.controller()
    window = rec.window
    name = result.settings["controller"]["name"]
    sims = [simulate(s.reference, ctrl, rob, s.initial_pose, s.disturbance) for s in scenarios]
    out = []
    for s, sim in zip(scenarios, sims):
        label = s.reference.name
        if sim.diverged:
            out.append(f"{name} diverged on {label!r} at sample {sim.diverged_at}")
            continue
        m = sim.metrics[window]
        if rob.wheel_speed_limit is not None and m["saturated_fraction"] > SATURATION_SHARE:
            out.append(
                f"{name} saturates on {label!r}: the commands sit at the wheel-speed limit in "
                f"{m['saturated_fraction']:.0%} of the samples (> {SATURATION_SHARE:.0%})"
            )
        tv_ref = _recipes.reference_total_variation(*rob.body_to_wheels(s.reference.v, s.reference.omega))
        tv = sim.metrics["strict"]["total_variation"]  # counted from rest, as tv_ref
        if tv > CHATTER_K * tv_ref:
            out.append(
                f"{name} chatters on {label!r}: the commands' total variation is "
                f"{tv / tv_ref:.3g} x the reference wheel speeds' own (> {CHATTER_K:g} x)"
            )
    if name != "kanayama":
        base = tune(scenarios, "kanayama", recipe=BASELINE_RECIPE.replace(window=window), seed=result.seed,
                    robot=rob, threads=threads, progress=False, compare_baseline=False)
        bctrl = base.controller()
        bsims = [simulate(s.reference, bctrl, rob, s.initial_pose, s.disturbance) for s in scenarios]
        mine, theirs = _mse_path(scenarios, sims, window), _mse_path(scenarios, bsims, window)
        if not mine <= WORSE_FACTOR * theirs + WORSE_FLOOR:
            out.append(
                f"{name} is clearly worse than a Kanayama baseline tuned with {base.nfev} evaluations: "
                f"mse_path {mine:.3g} vs {theirs:.3g} (> {WORSE_FACTOR:g} x + {WORSE_FLOOR:g}); try "
                f"recipe='default' or a larger budget"
            )
    return out
