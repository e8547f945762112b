"""The held-out protocol of ``fpid reproduce``: settings frozen on design seeds, numbers from held-out seeds.

What a run measures (``protocol.toml`` in the package, :func:`load_protocol`):

- every robot of the protocol (the first is the primary one: a robot with wheel-speed and acceleration
  limits under Eq. 19-21 as printed; then the same limits under explicit Euler, and the paper's ideal robot);
- per path one fpid controller, fixed before evaluation, plus the baselines, all with the same optimizer
  stages and budget;
- per controller two trainings: ``nominal`` (the cost sees the nominal case only, so the robustness case is
  out of sample, as the paper's Table 3 says: "gains not re-tuned") and ``robust`` (nominal + robust in the
  cost, reported apart and labelled robust-trained);
- per variant both cases of its path, both MSE windows and the commands' peak speed, peak acceleration and
  total variation next to the reference wheel speeds' own, and whether the run lost the path
  (:attr:`fpid_core.SimulationResult.lost`; results of fpid before 0.3 do not record it).

The results dict (``schema = "fpid-protocol/1"``) holds every seed's gains and cells, so
:func:`verify` can re-simulate them and :func:`summarize` can compute, per cell, the median ratio to the paper
over the seeds, the share of seeds that beat the paper and the worst seed. Seeds are design seeds or
held-out seeds; the results say which.
"""

from __future__ import annotations

import copy
import json
import math
import multiprocessing
import re
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from importlib import resources
from typing import Any, NoReturn

import numpy as np

from . import experiments as _exp
from .. import _io, _names
from .._schema import ConfigError, CostOptions, RobotTable, Where, known_keys, toml_spelling, toml_value
from . import published as _paper
from ..plant.robot import INTEGRATIONS, Robot
from ..tuning.conditions import Conditions
from ..tuning.staged import derived_seed
from ..control.base import LOOP_DEFAULTS
from ..tuning.recipes import Recipe, register_recipe
from ..tuning.result import TuneResult


__all__ = ["CELLS", "SCHEMA", "SCHEMAS", "Protocol", "ProtocolRobot", "Training", "load_protocol", "parse_seeds",
           "read_protocol", "record_lost", "run", "run_seed", "summarize", "upgrade", "verify"]

SCHEMA = "fpid-protocol/2"
#: The schemas :func:`upgrade` reads: /1 (fpid 0.1) named the MSE windows "paper" and "strict".
SCHEMAS = ("fpid-protocol/1", SCHEMA)
BOUNDS_SCHEMA = "fpid-bounds/1"
CELLS = ("mse_x", "mse_y", "mse_theta")
PAPER_CASES = _paper.CASES
_COMMAND_METRICS = ("max_wheel_speed", "max_wheel_accel", "total_variation")
# The cases each training tunes on; "randomised" adds the scenarios drawn from the [conditions] family.
_TRAININGS = {"nominal": ["nominal"], "robust": ["nominal", "robust"], "randomised": ["nominal"]}
_DRAWN = {"randomised"}
# The run index of derived_seed that seeds the conditions' draws (no variant has this many runs).
_DRAW_RUN = 99
# The run index of a Kanayama base's seeds where no baseline variant tunes it.
_BASE_RUN = 98
_ROBOT_KEYS = {"name", "label", "integration", "wheel_speed_limit", "wheel_accel_limit"}
_TOP_KEYS = {"seeds", "robot", "controllers", "training", "cost", "tuning", "conditions", "reference"}
# Sections a protocol may leave out: a results file written before they existed ran without them.
_OPTIONAL_KEYS = {"conditions", "reference"}


# ---------------------------------------------------------------------------------------------- protocol


_TUNING_KEYS = ("setting", "stages", "quick_stages")


def _fail(where: str, msg: str) -> NoReturn:
    # The table and key of a dotted location; load_protocol puts the file in front.
    at, key = Where.split("", where, sorted(_TOP_KEYS))
    raise ConfigError(at.text(key)[2:] + msg)


def _known(where: str, table: Any, keys: Any) -> None:
    try:
        known_keys(Where("", where), table, sorted(keys))
    except ConfigError as e:
        raise ConfigError(str(e)[2:]) from None


def load_protocol(text: str | None = None, source: str | None = None) -> dict[str, Any]:
    """The protocol: ``text`` (TOML) or the one shipped in the package; validated.

    ``source`` names it in messages (default ``protocol.toml`` for the shipped one, ``<protocol>`` for ``text``).

    Raises
    ------
    ConfigError
        (a ``ValueError``) Naming the file, the table and the key, for an unknown key, a missing one or a value
        out of range.
    """
    if source is None:
        source = "protocol.toml" if text is None else "<protocol>"
    if text is None:
        text = resources.files("fpid_core.paper").joinpath("protocol.toml").read_text(encoding="utf-8")
    proto = _io.parse_toml(text, source, ConfigError)
    if isinstance(proto.get("cost"), Mapping):
        # fpid 0.2's [cost] weights is cell_weighting, with the one warning here: every later read sees the new key.
        proto["cost"] = _exp.SettingCost.spelled(proto["cost"], Where(source, "cost"))
    read_protocol(proto, source)
    return proto


@dataclass(frozen=True)
class ProtocolRobot:
    """A ``[[robot]]`` of the protocol: its name, its label (None: the name) and the kinematic robot it is (the
    schema's robot table: ``integration``, ``wheel_speed_limit``, ``wheel_accel_limit``)."""

    name: str
    label: str | None
    robot: RobotTable


@dataclass(frozen=True)
class Training:
    """The protocol's ``[training]``: the trainings run (``variants``), the primary one, those whose correction is
    judged on the family's fresh scenarios (``validated``) and the robots the non-primary ones also run on."""

    primary: str
    variants: tuple[str, ...]
    validated: tuple[str, ...]
    robust_on: tuple[str, ...] = ()


@dataclass(frozen=True)
class Protocol:
    """A protocol (``protocol.toml``) read and checked: the design seeds and the first held-out one, the robots
    (the first the primary one), per path its fpid controller and the baselines, the trainings, the conditions
    family (None: none), the reference's integration (None: the analytic derivatives), the protocol's own cost
    options and the tuning :class:`~fpid_core.paper.experiments.Setting` they make with its stages."""

    design_seeds: tuple[int, ...]
    heldout_start: int
    robots: tuple[ProtocolRobot, ...]
    controllers: Mapping[str, str]
    baselines: tuple[str, ...]
    training: Training
    cost: CostOptions
    setting: _exp.Setting
    conditions: Conditions | None = None
    integration: str | None = None


def read_protocol(proto: Mapping[str, Any], source: str = "<protocol>") -> Protocol:
    """The :class:`Protocol` of a parsed protocol file (``source`` names it in messages); what
    :func:`load_protocol` checks.

    Raises
    ------
    ConfigError
        As :func:`load_protocol` does.
    """
    try:
        return _read(proto)
    except ConfigError as e:
        raise ConfigError(f"{source}: {e}") from None


def _read(proto: Mapping[str, Any]) -> Protocol:
    for key in proto:
        if key not in _TOP_KEYS:
            what = "section" if isinstance(proto[key], (dict, list)) else "key"
            raise ConfigError(Where("").error(key, f"unknown {what}", sorted(_TOP_KEYS)).args[0][2:])
    for key in _TOP_KEYS - _OPTIONAL_KEYS:
        if key not in proto:
            _fail(key, "missing")
    ref = proto.get("reference", {})
    _known("reference", ref, {"integration"})
    if ref.get("integration") not in (None, *INTEGRATIONS):
        _fail("reference.integration", f"must be one of {', '.join(INTEGRATIONS)}, got "
                                       f"{toml_value(ref.get('integration'))}")
    try:
        family = Conditions.of(proto.get("conditions"))
    except (TypeError, ValueError) as e:
        _fail("conditions", str(e))
    robots = _checked_robots(proto["robot"], family)
    for path in _exp.DEFAULT["paths"]:
        c = proto["controllers"].get(path)
        if c not in _exp.DEFAULT["controllers"]:
            _fail(f"controllers.{path}", f"must name one of {', '.join(_exp.DEFAULT['controllers'])}, got {toml_value(c)}")
    for b in proto["controllers"].get("baselines", []):
        if b not in _exp.DEFAULT["controllers"]:
            _fail("controllers.baselines", f"unknown controller {toml_value(b)}")
    tr = proto["training"]
    validated = _checked_training(tr, family, robots)
    seeds = proto["seeds"]
    if not seeds.get("design") or not isinstance(seeds.get("heldout_start"), int):
        _fail("seeds", "needs design = [...] and heldout_start = N")
    if set(seeds["design"]) & set(range(seeds["heldout_start"], seeds["heldout_start"] + 10_000)):
        _fail("seeds.design", "overlaps the held-out seeds")
    # The keys of [tuning] and [cost] are the protocol's own: a setting's would be named as the setting's.
    _known("tuning", proto["tuning"], _TUNING_KEYS)
    _known("cost", proto["cost"], _exp.SETTING_COST_KEYS)
    # The tuner's own validation (a Recipe) checks the stages and the cost, on the setting that carries them.
    try:
        config = _exp.read_config(tuner_config(proto))
    except ValueError as e:
        # The setting's location is the protocol's: its [cost] or its [tuning] stages.
        m = re.match(r"^config: \[settings\.\w+(\.cost)?\] (.*)$", str(e), re.S)
        table, msg = ("cost" if m.group(1) else "tuning", m.group(2)) if m else ("tuning", str(e))
        raise ConfigError(Where("", table).text()[2:] + toml_spelling(msg, proto[table])) from None
    cost, _ = CostOptions.from_toml(proto["cost"], Where("", "cost"), _exp.SettingCost.KEYS, extra=_exp.SettingCost.OWN)
    return Protocol(
        tuple(seeds["design"]), seeds["heldout_start"],
        tuple(ProtocolRobot(r["name"], r.get("label"), RobotTable.from_toml(
            {k: v for k, v in r.items() if k not in ("name", "label")}, Where("", f"robot[{i}]"), ("kinematic",)))
            for i, r in enumerate(robots)),
        {path: proto["controllers"][path] for path in _exp.DEFAULT["paths"]},
        tuple(proto["controllers"].get("baselines", [])),
        Training(tr["primary"], tuple(tr.get("variants", [])), tuple(validated), tuple(tr.get("robust_on", []))),
        cost, config.settings[config.setting], family, ref.get("integration"))


def _checked_robots(robots: Any, family: Conditions | None) -> list[Mapping[str, Any]]:
    """The [[robot]] tables, each checked as a robot and against the drawn family's ranges."""
    if not isinstance(robots, list) or not robots:
        _fail("robot", "needs at least one [[robot]]")
    for i, r in enumerate(robots):
        _known(f"robot[{i}]", r, _ROBOT_KEYS)
        if not isinstance(r.get("name"), str):
            _fail(f"robot[{i}].name", "must be a string")
        try:
            robot_of(r)
        except (TypeError, ValueError) as e:
            _fail(f"robot[{i}] ({r['name']})", str(e))
        _check_limits(f"robot[{i}]", r)
        if family is not None:
            try:
                family.check_robot(robot_of(r))
            except ValueError as e:
                _fail(f"robot[{i}] ({r['name']})", str(e))
    return robots


def _checked_training(tr: Mapping[str, Any], family: Conditions | None, robots: list[Mapping[str, Any]]) -> list[str]:
    """[training] checked against the family and the robots; returns the trainings judged on fresh scenarios."""
    for v in tr.get("variants", []):
        if v not in _TRAININGS:
            _fail("training.variants", f"must be among {', '.join(_TRAININGS)}, got {toml_value(v)}")
    if tr.get("primary") not in tr.get("variants", []):
        _fail("training.primary", f"must be one of training.variants, got {toml_value(tr.get('primary'))}")
    if family is None and set(tr.get("variants", [])) & _DRAWN:
        _fail("conditions", "missing: training 'randomised' draws its scenarios from the [conditions] family")
    validated = _validated(tr)
    if not isinstance(validated, list):
        _fail("training.validated", f"must be a list of trainings, got {toml_value(validated)}")
    for v in validated:
        if v not in tr.get("variants", []):
            _fail("training.validated", f"must name trainings of training.variants, got {toml_value(v)}")
        if family is None or not family.validation:
            _fail("training.validated", f"{toml_value(v)} is judged on the family's fresh scenarios: [conditions] needs "
                                        "validation > 0")
    names = [r.get("name") for r in robots]
    for name in tr.get("robust_on", []):
        if name not in names:
            _fail("training.robust_on", f"names no robot: {toml_value(name)} (robots: {', '.join(map(str, names))})")
    return validated


def _validated(training: Mapping[str, Any]) -> Any:
    # The trainings whose correction is judged on the family's fresh scenarios (protocol files without the key:
    # the drawn one alone).
    return training.get("validated", sorted(_DRAWN))


def _check_limits(where: str, spec: Mapping[str, Any]) -> None:
    # A limit below what holding still against the robustness disturbance needs (0.1 sin(2t): 0.1 m/s,
    # 0.2 m/s^2), or below the paths' own reference wheel speeds, makes the experiment meaningless.
    amp, freq = _paper.DISTURBANCE["amplitude"], _paper.DISTURBANCE["frequency"]
    config = _exp.DEFAULT
    robot = Robot(dt=config["dt"])
    # The robust cases share their path's reference: one per path is enough.
    one_per_path = {c["path"]: name for name, c in config["cases"].items()}.values()
    refs = [reference_commands(config, case, robot) for case in one_per_path]
    need_v = max(r["max_wheel_speed"] for r in refs)
    need_a = max(r["max_wheel_accel"] for r in refs)
    for key, hold, follow, unit in (("wheel_speed_limit", amp, need_v, "m/s"),
                                    ("wheel_accel_limit", amp * freq, need_a, "m/s^2")):
        v = spec.get(key)
        if v is None:
            continue
        if v <= hold:
            _fail(f"{where}.{key}", f"{v} {unit} is not above what holding still against the 0.1 sin(2t) "
                                    f"disturbance needs ({hold:g} {unit})")
        if v <= follow:
            _fail(f"{where}.{key}", f"{v} {unit} is not above the paths' peak reference wheel value "
                                    f"({follow:.3g} {unit}): the robot could not follow them even without error")


def _integration(spec: Mapping[str, Any]) -> str:
    # Results of fpid 0.1 carry their protocol with integration "paper": read silently, they were right then.
    return _names.current("integration", spec.get("integration", "heading_first"), warn=False)


def robot_of(spec: Mapping[str, Any], dt: float = 0.1) -> Robot:
    """The :class:`Robot` of a ``[[robot]]`` entry."""
    return Robot(dt=dt, integration=_integration(spec),
                 wheel_speed_limit=spec.get("wheel_speed_limit"), wheel_accel_limit=spec.get("wheel_accel_limit"))


def robot_signature(spec: Mapping[str, Any]) -> dict[str, Any]:
    """What a bound depends on in a ``[[robot]]`` entry (its name and label do not matter)."""
    return {"integration": _integration(spec), "wheel_speed_limit": spec.get("wheel_speed_limit"),
            "wheel_accel_limit": spec.get("wheel_accel_limit")}


def shipped_bounds(proto: Mapping[str, Any], end: str = "upper") -> dict[str, Any]:
    """``bounds[robot][case][cell]`` from the package's ``bounds.json`` for the robots it covers.

    ``end="upper"``: the best sequence the search found (achievable); ``end="lower"``: the certified lower
    end (no sequence goes below it; :mod:`fpid_core.rollout.lower_bound`). A robot whose settings
    ``bounds.json`` does not hold (e.g. a protocol edited since ``tools/protocol_bounds.py`` last ran) gets no
    bound rather than another robot's.
    """
    if end not in ("upper", "lower"):
        raise ValueError(f"end must be 'upper' or 'lower', got {end!r}")
    f = resources.files("fpid_core.paper").joinpath("bounds.json")
    if not f.is_file():
        return {}
    data = json.loads(f.read_text(encoding="utf-8"))
    if data.get("schema") != BOUNDS_SCHEMA:
        return {}
    key = "cells" if end == "upper" else "lower"
    out: dict[str, Any] = {}
    for spec in proto["robot"]:
        for entry in data["robots"]:
            if entry["robot"] == robot_signature(spec):
                out[spec["name"]] = {case: dict(v[key]) for case, v in entry["cases"].items() if key in v}
    return out


def tuner_config(proto: Mapping[str, Any]) -> dict[str, Any]:
    """The experiments configuration the protocol tunes with: the named setting with its stages and cost."""
    cfg = copy.deepcopy(_exp.DEFAULT)
    name = proto["tuning"]["setting"]
    if name not in cfg["settings"]:
        _fail("tuning.setting", f"must be one of {', '.join(cfg['settings'])}, got {toml_value(name)}")
    setting = cfg["settings"][name]
    setting["stages"] = copy.deepcopy(proto["tuning"]["stages"])
    setting["quick_stages"] = copy.deepcopy(proto["tuning"]["quick_stages"])
    setting["cost"].pop("cell_weights", None)  # the protocol weighs every cell alike
    # The smoothness is in units of each case's reference total variation: run_seed passes it per case. A
    # protocol stored in a results file of fpid 0.2 says weights for cell_weighting: read as it was written.
    setting["cost"].update(_exp.SettingCost.spelled(proto["cost"], Where("protocol", "cost"), warn=False))
    cfg["setting"] = name
    # The reading the paths' v, omega are consistent with; None (a protocol of fpid 0.2): the analytic ones.
    cfg["integration"] = proto.get("reference", {}).get("integration")
    return cfg


_SEEDS = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+))?\s*$")


def parse_seeds(text: str) -> list[int]:
    """``"100-119"`` -> ``[100, ..., 119]``; ``"3"`` -> ``[3]``; ``"0,2,5-6"`` -> ``[0, 2, 5, 6]``.

    Raises
    ------
    ValueError
        For an empty, malformed or descending range, naming it.
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"seeds must be like '100-119' or '0,3,7', got {text!r}")
    out: list[int] = []
    for part in text.split(","):
        m = _SEEDS.match(part)
        if not m:
            raise ValueError(f"seeds: {part.strip()!r} is not a seed or a range like 100-119 (in {text!r})")
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) is not None else lo
        if hi < lo:
            raise ValueError(f"seeds: the range {part.strip()!r} is empty (it must ascend, e.g. {hi}-{lo})")
        out.extend(range(lo, hi + 1))
    if len(set(out)) != len(out):
        raise ValueError(f"seeds: {text!r} names a seed twice")
    return out


def seed_role(proto: Mapping[str, Any], seed: int) -> str:
    """``"design"``, ``"heldout"`` or ``"other"`` (neither: a seed the protocol did not plan)."""
    if seed in proto["seeds"]["design"]:
        return "design"
    return "heldout" if seed >= proto["seeds"]["heldout_start"] else "other"


# ---------------------------------------------------------------------------------------------- one seed


def _variants(proto: Mapping[str, Any], path: str, robot: str) -> list[tuple[str, str]]:
    """(controller, training) pairs of one path and robot: the fpid controller in the primary training (and
    in the others on the robots ``training.robust_on`` names), the baselines in the primary training."""
    tr = proto["training"]
    main = proto["controllers"][path]
    out = [(main, t) for t in tr["variants"] if t == tr["primary"] or robot in tr.get("robust_on", [])]
    out += [(b, tr["primary"]) for b in proto["controllers"].get("baselines", [])]
    return out


def variant_key(controller: str, training: str) -> str:
    return f"{controller}/{training}"


def reference_commands(config: Mapping[str, Any], case_name: str, robot: Robot) -> dict[str, float]:
    """Peak speed, peak acceleration and total variation of the reference's own wheel speeds (window paper)."""
    ref = _exp.path_reference(config, config["cases"][case_name]["path"])
    vl, vr = robot.body_to_wheels(ref.v, ref.omega)
    u = np.column_stack([vl, vr])
    du = np.diff(u, axis=0)  # the paper window k = 1..N: the differences u_k - u_{k-1}, k >= 1
    return {
        "max_wheel_speed": float(np.max(np.abs(u[1:]))),
        "max_wheel_accel": float(np.max(np.abs(du)) / robot.dt),
        "total_variation": float(np.sum(np.abs(du))),
    }


def _case_record(res: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for w in _exp.WINDOWS:
        m = res.metrics[w]
        out[w] = {k: float(m[k]) for k in (*CELLS, "mse_path", *_COMMAND_METRICS)}
    out["diverged"] = bool(res.diverged)
    out["lost"] = bool(res.lost)
    return out


def variant_spec(config: Mapping[str, Any], rec: Mapping[str, Any]) -> dict[str, Any]:
    """The controller a run record was tuned and evaluated as: its ``controllers`` entry, with the Kanayama
    base gains the run tuned (``rec["kanayama_base"]``) in place of ``"tuned"``."""
    return _exp.with_base(config["controllers"][rec["controller"]], rec)


def run_seed(
    proto: Mapping[str, Any],
    seed: int,
    *,
    quick: bool = False,
    threads: int | None = None,
    progress: Callable[[str], Any] | None = None,
) -> dict[str, Any]:
    """Tune and evaluate every robot x path x variant of the protocol with one seed.

    Returns
    -------
    dict
        ``runs[robot][path][variant] -> {"controller", "training", "gains", "tuning": {cost, nfev, stages,
        time_s, history}, "cases": {case: {window: {mse_x, ..., max_wheel_speed, ...}, "diverged", "lost"}}}``.
    """
    config = tuner_config(proto)
    setting = config["settings"][config["setting"]]
    stages = setting["quick_stages" if quick else "stages"]
    family = Conditions.of(proto.get("conditions"))
    validated = _validated(proto["training"])
    runs: dict[str, Any] = {}
    total = sum(len(_variants(proto, p, r["name"])) for p in config["paths"] for r in proto["robot"])
    done = 0
    for ri, rspec in enumerate(proto["robot"]):
        robot = robot_of(rspec, config["dt"])
        runs[rspec["name"]] = {}
        for pi, path in enumerate(config["paths"]):
            roles = config["paths"][path]
            tv_ref = {roles[r]: reference_commands(config, roles[r], robot)["total_variation"] for r in roles}
            runs[rspec["name"]][path] = {}
            variants = _variants(proto, path, rspec["name"])
            smooth = {case: float(proto["cost"]["smoothness"]) / tv for case, tv in tv_ref.items()}
            kanayama: dict[str, Any] = {}  # training -> its Kanayama tuning, run once for a base and the baseline

            def tune(cname: str, training: str, run: int) -> TuneResult:
                spec = config["controllers"][cname]
                base = None
                if spec.get("kanayama_base") == "tuned":
                    # The base is the Kanayama law this training tunes: the baseline itself where it is one.
                    pair = ("kanayama", training)
                    base = kanayama.get(training) or tune("kanayama", training, variants.index(pair)
                                                          if pair in variants else _BASE_RUN)
                if cname == "kanayama" and training in kanayama:
                    return kanayama[training]
                seeds = [derived_seed(seed, robot=ri, path=pi, run=run, stage=k) for k in range(len(stages))]
                # Every controller of a robot and path draws the same conditions: one seed per (seed, robot, path).
                # A training that draws none but is validated has its correction judged on the fresh scenarios
                # the drawn training's would be judged on.
                family_seed = (family, derived_seed(seed, robot=ri, path=pi, run=_DRAW_RUN))
                drawn = family_seed if training in _DRAWN else None
                gate = family_seed if training in validated and drawn is None else None
                out = _exp.tune_path(config, setting, path, spec, stages, seeds, threads, robot=robot,
                                     cost={"scenarios": _TRAININGS[training]}, smoothness=smooth, conditions=drawn,
                                     base=base, gate=gate)
                if cname == "kanayama":
                    kanayama[training] = out
                return out

            for vi, (cname, training) in enumerate(variants):
                tuned = _exp.tuning_record(tune(cname, training, vi))
                base = {"kanayama_base": tuned["kanayama_base"]} if "kanayama_base" in tuned else {}
                run_spec = variant_spec(config, {"controller": cname, **base})
                cases = {roles[r]: _case_record(_exp.simulate_case(config, run_spec, tuned["gains"], roles[r], robot))
                         for r in ("nominal", "robust")}
                runs[rspec["name"]][path][variant_key(cname, training)] = {
                    "controller": cname, "training": training, "gains": tuned["gains"], **base, "cases": cases,
                    "tuning": {k: tuned[k] for k in ("cost", "nfev", "stages", "time_s", "history", "correction")
                               if k in tuned},
                }
                done += 1
                if progress is not None:
                    progress(f"[{done}/{total}] seed {seed} {rspec['name']} {path} {cname} ({training}-trained): "
                             f"cost {tuned['cost']:.4g}, {tuned['nfev']} evals, {tuned['time_s']:.1f} s")
    return runs


# ---------------------------------------------------------------------------------------------- many seeds


def _worker(args: tuple) -> tuple[int, dict[str, Any]]:
    proto, seed, quick = args
    return seed, run_seed(proto, seed, quick=quick, threads=1)


def run(
    proto: Mapping[str, Any] | None = None,
    seeds: Sequence[int] = (100,),
    *,
    quick: bool = False,
    workers: int = 1,
    threads: int | None = None,
    progress: Callable[[str], Any] | None = None,
    bounds: Mapping[str, Any] | None = None,
    lower_bounds: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Run the protocol on ``seeds`` and summarize; Ctrl-C returns what finished, marked partial.

    Parameters
    ----------
    proto : mapping, optional
        From :func:`load_protocol`; default the shipped protocol.
    seeds : sequence of int
        Each seed's role (design / held-out) is recorded next to its results.
    quick : bool, optional
        The protocol's ``quick_stages``: a smoke run of seconds, not a result.
    workers : int, optional
        Seeds run in this many processes at once (each single-threaded; results are bit-identical to a
        serial run). Default 1: one seed at a time on ``threads`` threads.
    progress : callable, optional
        Called with one line per finished tuning (``workers == 1``) or per finished seed.
    bounds : mapping, optional
        ``bounds[robot][case][cell]``: open-loop bounds to report ratios against; default the package's
        (:func:`shipped_bounds`), ``{}`` for none. These are the upper ends: achieved by a command sequence.
    lower_bounds : mapping, optional
        The certified lower ends, same layout; default the package's when ``bounds`` is None, else none.
        "Out of reach" is decided on these.

    Returns
    -------
    dict
        ``schema``, ``protocol``, ``seeds`` (``{seed: role}``), ``runs`` (``{seed: run_seed(...)}``),
        ``reference_commands``, ``paper``, ``bounds``, ``lower_bounds``, ``summary`` (:func:`summarize`), ``partial``,
        ``quick``, ``timings``.
    """
    proto = load_protocol() if proto is None else proto
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds must name at least one seed")
    if any(s < 0 for s in seeds):
        raise ValueError(f"seeds must be >= 0, got {min(seeds)}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    t0 = time.perf_counter()
    runs: dict[int, Any] = {}
    partial = False
    try:
        if workers == 1:
            for s in seeds:
                runs[s] = run_seed(proto, s, quick=quick, threads=threads, progress=progress)
        else:
            ctx = multiprocessing.get_context("spawn")  # no fork of a process that has run C++ worker threads
            with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
                futures = [pool.submit(_worker, (dict(proto), s, quick)) for s in seeds]
                try:
                    for fut in as_completed(futures):
                        s, r = fut.result()
                        runs[s] = r
                        if progress is not None:
                            progress(f"seed {s} done ({len(runs)}/{len(seeds)}, {time.perf_counter() - t0:.0f} s)")
                except BaseException:
                    for f in futures:
                        f.cancel()
                    raise
    except KeyboardInterrupt:
        partial = True
    config = tuner_config(proto)
    used = {rec["controller"] for per_robot in runs.values() for per_path in per_robot.values()
            for per_variant in per_path.values() for rec in per_variant.values()}
    results = {
        "schema": SCHEMA,
        "protocol": copy.deepcopy(dict(proto)),
        # The structure each controller was tuned and judged with (experiments.toml's entry at run time), so that
        # the file re-simulates after the protocol's controllers change.
        "controllers": {name: copy.deepcopy(config["controllers"][name]) for name in sorted(used)},
        "seeds": {str(s): seed_role(proto, s) for s in seeds if s in runs},
        "runs": {str(s): runs[s] for s in seeds if s in runs},
        "reference_commands": {
            r["name"]: {case: reference_commands(config, case, robot_of(r, config["dt"])) for case in config["cases"]}
            for r in proto["robot"]
        },
        "paper": {case: dict(zip(CELLS, _exp.PAPER_TABLES[case])) for case in _exp.PAPER_TABLES},
        "ref3": {m: _paper.REF3["star_robust"][m] for m in CELLS},
        "bounds": shipped_bounds(proto) if bounds is None else copy.deepcopy(dict(bounds)),
        "lower_bounds": (shipped_bounds(proto, "lower") if bounds is None else {}) if lower_bounds is None
        else copy.deepcopy(dict(lower_bounds)),
        "partial": partial,
        "missing_seeds": [s for s in seeds if s not in runs],
        "quick": bool(quick),
        "timings": {"total_s": time.perf_counter() - t0, "workers": workers},
    }
    results["summary"] = summarize(results)
    return results


# ---------------------------------------------------------------------------------------------- summary


def _median(values: list[float]) -> float:
    return float(np.median(values)) if values else math.nan


def summarize(results: Mapping[str, Any]) -> dict[str, Any]:
    """Per robot, case, variant and cell (window paper): statistics over the seeds in ``results``.

    Returns
    -------
    dict
        ``cells[robot][case][variant][cell] -> {median, median_ratio, share_beat, worst_ratio, seeds,
        bound_ratio, lost}`` (ratios are ours / paper; ``bound_ratio`` is median / the bound's lower end, or / its
        upper end in files written before fpid had lower ends;
        ``lost``: how many seeds lost the path in that case, None when the results do not record it; a lost
        seed never counts as beating the paper, and the median is over every seed, lost ones included),
        ``commands[robot][case][variant] -> {metric: median}``, and ``headline[robot]`` for the primary
        variants: ``{cells: 12, median_beats, all_seeds_beat, out_of_reach, within_2x_bound, lost, versus}``
        (``out_of_reach``: cells whose certified lower end is not below the paper's value (files without lower
        ends: the upper end); ``within_2x_bound``: how many of those the median comes within twice that end of; ``lost``: ``{case: seeds lost}`` for the
        cases where any seed lost the path, None when not recorded; ``versus``: per baseline variant
        ``{not_worse, worse: [[case, cell, median / baseline's median], ...]}``, the primary controller's medians
        next to the baseline's of the same training; ``corrections_kept``: ``{path: seeds}`` that kept the fuzzy
        correction on its Kanayama base, for the paths whose primary controller has one).
    """
    proto = results["protocol"]
    paper = results["paper"]
    cells: dict[str, Any] = {}
    commands: dict[str, Any] = {}
    headline: dict[str, Any] = {}
    seeds = list(results["runs"])
    primary = proto["training"]["primary"]
    for rspec in proto["robot"]:
        rname = rspec["name"]
        cells[rname], commands[rname] = {}, {}
        counted: dict[str, Any] = {"cells": 0, "median_beats": 0, "all_seeds_beat": 0, "out_of_reach": 0,
                                   "within_2x_bound": 0, "lost": {}}
        for path, roles in _exp.DEFAULT["paths"].items():
            for case in (roles["nominal"], roles["robust"]):
                cells[rname][case], commands[rname][case] = {}, {}
                for cname, training in _variants(proto, path, rname):
                    key = variant_key(cname, training)
                    stored = [results["runs"][s][rname][path][key]["cases"][case] for s in seeds]
                    recs = [c["after_first_update"] for c in stored]
                    # Files of fpid before lost paths were detected have no "lost": unknown, never 0.
                    lost = [c.get("lost") for c in stored]
                    n_lost = None if any(v is None for v in lost) else sum(lost)
                    per: dict[str, Any] = {}
                    for cell in CELLS:
                        vals = [r[cell] for r in recs]
                        ref = paper[case][cell]
                        ratios = [v / ref for v in vals]
                        bound = judged_bound(results, rname, case, cell)
                        per[cell] = {
                            "median": _median(vals),
                            "median_ratio": _median(ratios),
                            "share_beat": float(np.mean([v < ref and not gone for v, gone in zip(vals, lost)]))
                            if vals else math.nan,
                            "worst_ratio": float(max(ratios)) if ratios else math.nan,
                            "seeds": len(vals),
                            "bound_ratio": (_median(vals) / bound) if bound else None,
                            "lost": n_lost,
                        }
                        if cname == proto["controllers"][path] and training == primary and vals:
                            counted["cells"] += 1
                            counted["median_beats"] += per[cell]["median_ratio"] < 1
                            counted["all_seeds_beat"] += per[cell]["share_beat"] == 1.0
                            # Where even the lower end stays above the paper's value, no controller can beat
                            # the paper on this robot: there the bound is the target, and within 2x of it counts.
                            if bound is not None and bound >= ref:
                                counted["out_of_reach"] += 1
                                counted["within_2x_bound"] += per[cell]["bound_ratio"] <= 2.0
                    cells[rname][case][key] = per
                    if cname == proto["controllers"][path] and training == primary and counted["lost"] is not None:
                        if n_lost is None:
                            counted["lost"] = None
                        elif n_lost:
                            counted["lost"][case] = n_lost
                    commands[rname][case][key] = {m: _median([r[m] for r in recs]) for m in _COMMAND_METRICS}
        counted["versus"] = _versus_baselines(proto, rname, cells[rname])
        counted["corrections_kept"] = _corrections_kept(results, rname)
        headline[rname] = counted
    return {"cells": cells, "commands": commands, "headline": headline, "seeds": len(seeds)}


def _corrections_kept(results: Mapping[str, Any], robot: str) -> dict[str, int]:
    """Per path whose primary controller has a tuned Kanayama base: the seeds that kept the fuzzy correction
    (gains not all zero); in the others the law alone cost less, and the controller is Kanayama's law."""
    proto = results["protocol"]
    key = {path: variant_key(proto["controllers"][path], proto["training"]["primary"]) for path in _exp.DEFAULT["paths"]}
    out: dict[str, int] = {}
    for path, k in key.items():
        recs = [results["runs"][s][robot][path][k] for s in results["runs"]]
        if recs and all("kanayama_base" in r for r in recs):
            out[path] = sum(any(g != 0.0 for g in r["gains"]) for r in recs)
    return out


def judged_bound(results: Mapping[str, Any], robot: str, case: str, cell: str) -> float | None:
    """The bound a cell is judged against: its certified lower end, else (older files) its upper end."""
    if "lower_bounds" in results:
        return results["lower_bounds"].get(robot, {}).get(case, {}).get(cell)
    return results.get("bounds", {}).get(robot, {}).get(case, {}).get(cell)


def _versus_baselines(proto: Mapping[str, Any], robot: str, cells: Mapping[str, Any]) -> dict[str, Any]:
    # The primary fpid controller next to each baseline of the same training, robot, cost and budget, cell by
    # cell at the median: how many cells it is at least as good in, and every cell where it is worse.
    primary = proto["training"]["primary"]
    out: dict[str, Any] = {}
    for base in proto["controllers"].get("baselines", []):
        bkey = variant_key(base, primary)
        not_worse, worse = 0, []
        for path, roles in _exp.DEFAULT["paths"].items():
            mine = variant_key(proto["controllers"][path], primary)
            for case in (roles["nominal"], roles["robust"]):
                for cell in CELLS:
                    a, b = cells[case][mine][cell]["median"], cells[case][bkey][cell]["median"]
                    if a <= b:
                        not_worse += 1
                    else:
                        worse.append([case, cell, a / b if b > 0 else math.inf])
        out[bkey] = {"not_worse": not_worse, "worse": worse}
    return out


# ---------------------------------------------------------------------------------------------- verify


def upgrade(results: Mapping[str, Any]) -> dict[str, Any]:
    """``results`` of any schema in :data:`SCHEMAS` as the current one (a 0.1 file's windows renamed).

    Raises
    ------
    ValueError
        For another schema, naming it.
    """
    schema = results.get("schema")
    if schema not in SCHEMAS:
        raise ValueError(f"results schema must be one of {', '.join(map(repr, SCHEMAS))}, got {schema!r}")
    if schema == SCHEMA:
        return dict(results)
    return {**_names.upgrade_windows(dict(results)), "schema": SCHEMA}


def _resimulated(results: Mapping[str, Any]) -> Any:
    """``(where, stored, got)`` for every case of every stored gain vector: its stored record and what the gains
    give now, each cell checked bit for bit (a ValueError names the first that differs)."""
    proto = results["protocol"]
    config = tuner_config(proto)
    config["controllers"].update(copy.deepcopy(results.get("controllers", {})))  # as run (absent before fpid 0.3)
    robots = {r["name"]: robot_of(r, config["dt"]) for r in proto["robot"]}
    for seed, per_robot in results["runs"].items():
        for rname, per_path in per_robot.items():
            for path, per_variant in per_path.items():
                for key, rec in per_variant.items():
                    spec = variant_spec(config, rec)
                    for case, stored in rec["cases"].items():
                        got = _case_record(_exp.simulate_case(config, spec, rec["gains"], case, robots[rname]))
                        where = f"seed {seed}, robot {rname}, {path} {key}, case {case}"
                        for w in _exp.WINDOWS:
                            for cell, value in stored[w].items():
                                if got[w][cell] != value:
                                    raise ValueError(
                                        f"results do not re-simulate: {where}, {w} {cell}: stored {value!r}, the "
                                        f"gains give {got[w][cell]!r}")
                        yield where, stored, got


def verify(results: Mapping[str, Any]) -> None:
    """Re-simulate every stored gain vector and check its cells (and its lost verdict, when stored) bit for bit.

    Raises
    ------
    ValueError
        Naming the seed, robot, path, variant, case and cell whose stored value the gains do not give (an
        edited file, or one written by another version of fpid).
    """
    for where, stored, got in _resimulated(upgrade(results)):
        if "lost" in stored and got["lost"] != stored["lost"]:
            raise ValueError(f"results do not re-simulate: {where}: stored lost = {stored['lost']!r}, the gains "
                             f"give {got['lost']!r}")


def record_lost(results: Mapping[str, Any]) -> dict[str, Any]:
    """``results`` (of an fpid that did not record lost paths) with each case's ``lost`` verdict re-simulated from
    its gains and the summary recomputed; every stored cell is checked on the way, as :func:`verify` does."""
    out = copy.deepcopy(upgrade(results))
    for _, stored, got in _resimulated(out):
        stored["lost"] = got["lost"]
    out["summary"] = summarize(out)
    out.setdefault("metadata", {})["lost"] = "recorded afterwards from the stored gains by protocol.record_lost"
    return out


# ---------------------------------------------------------------------------------------------- the recipe


def protocol_recipe(proto: Mapping[str, Any] | None = None) -> Recipe:
    """The recipe ``fpid reproduce`` tunes with, for any path (``recipe="protocol"`` of :func:`fpid_core.tune`):
    the protocol's setting (mirrored loops, log bounds), its primary controller's structure and training family,
    its stages and cost; ``proto`` defaults to the shipped protocol."""
    proto = load_protocol() if proto is None else proto
    cost, tuning = proto["cost"], proto["tuning"]
    controllers = _exp.DEFAULT["controllers"]
    primary = controllers[proto["controllers"]["infinity"]]
    return Recipe(
        name="protocol",
        description=f"fpid reproduce: setting {tuning['setting']!r} (mirrored, log bounds), feed-forward, "
                    "firefly then a PSO polish, smoothness in units of the reference's total variation",
        parametrization="mirrored",
        bounds="mirrored",
        feedforward=all(controllers[proto["controllers"][p]].get("feedforward", False) for p in ("infinity", "star")),
        **{k: primary[k] for k in LOOP_DEFAULTS if k in primary},
        conditions=proto.get("conditions"),
        stages=tuple(tuning["stages"]),
        window=cost["window"],
        smoothness=float(cost["smoothness"]),
        divergence_cost=float(cost["divergence_cost"]),
        runaway_bound=float(cost["runaway_bound"]),
        lost_cost=cost.get("lost_cost"),
    )


register_recipe(protocol_recipe())
