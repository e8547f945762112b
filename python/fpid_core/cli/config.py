"""TOML configuration for the command line: paths, robot, controller, cost and optimizer in one file.

Every key of a section is the keyword of the Python function or class it configures, so the configuration can
reach every option of the API and the API stays the one place where values are checked. This module only adds
what a file needs: unknown keys are rejected (with the closest known key suggested), a key that does not
apply to the chosen path or controller says which key to remove, nothing falls back to a default silently,
and every error names the file, the section and the key, with values spelled as TOML spells them.

Sections
--------
``[reference]``
    ``path`` (default ``"infinity"``) names the builder in :mod:`fpid_core.trajectories` (``infinity``,
    ``star``, ``circle``, ``line``, ``lissajous``, ``waypoints`` for
    :func:`~fpid_core.trajectories.from_waypoints`, ``samples`` for a CSV file of ``t, x, y[, theta, v, omega]``
    read into :func:`~fpid_core.trajectories.from_samples`); the other keys are that builder's keywords
    (``file`` for ``samples``), and a required one that is missing is an error. ``start`` is an optional
    initial pose ``[x, y, theta]`` or the name of a preset (``"nominal"``, ``"robust"`` for the paper's
    robustness test; infinity and star only). For ``path = "line"``, ``start`` is the line's first point
    ``[x, y]`` as in :func:`~fpid_core.trajectories.line`; give the pose as ``initial_pose`` there.
``[robot]``
    ``plant = "kinematic" | "mujoco"`` (default ``"kinematic"``; ``model``, fpid 0.2's spelling, is read until 0.4
    with a DeprecationWarning) and the keywords of that plant: :class:`fpid_core.Robot`'s (``dt`` defaults to the
    reference's step) or :class:`fpid_core.plant.MujocoRobot`'s.
``[disturbance]``
    ``type = "none" | "wheel_sine"`` (the paper's ``0.1 sin(2t)`` on both wheels).
``[controller]``
    ``kind = "fuzzy_pid" | "pid" | "kanayama"`` (``type``, fpid 0.2's spelling, is read until 0.4 with a
    DeprecationWarning); the gains as ``gains = [...]`` (24, 18 or 3 numbers in the
    order of the controller's gain names) or ``gains_from`` = a file: what ``fpid tune`` writes (a
    :meth:`~fpid_core.TuneResult.save` file) or the ``results.json`` of ``fpid reproduce``, which holds gains
    per path and controller, chosen with ``gains_path`` and ``gains_controller``. The structure keywords
    ``error_frame``, ``feedforward``, ``anti_windup``, ``tracking_time``, ``lateral_gain``, ``kanayama_base``
    (3 gains, or ``"tuned"`` for ``fpid tune``), ``observer_gain``, ``observer_lead``, ``integral_leak``,
    ``integral_band`` (fuzzy_pid and pid), ``fis`` = a MATLAB ``.fis`` file,
    ``samples``, ``sampling`` (fuzzy_pid). Kanayama's controller works on robot-frame errors with feed-forward, so it
    takes ``error_frame = "robot"`` and ``feedforward = true`` (or neither) and nothing else.
``[cost]``, ``[optimizer]``, ``[[scenario]]``
    Tuning: keywords of :class:`fpid_core.PopulationCost` and of the optimizer (``name = "firefly" | "pso"``,
    its options, ``bounds``), and extra scenarios (``start``, ``disturbance``, ``weight``) scored together
    with the nominal case; ``fpid simulate`` runs each of them too.
"""

from __future__ import annotations

import inspect
import math
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np


from .. import _io, _names, trajectories
from .._schema import ConfigError, ControllerTable, CostOptions, PathTable, RobotTable, ScenarioTable, Where
from .._schema import deprecated, toml_spelling, toml_value
from ..control import KINDS
from ..control.kinds import KIND_NAMES
from ..plant import PLANT_MODELS
from ..plant.robot import Robot

SECTIONS = ("reference", "robot", "disturbance", "controller", "cost", "optimizer", "tune", "scenario")
TOP_LEVEL = ("seed", "threads")
SCENARIO_KEYS = ScenarioTable.KEYS
# The cost keywords of tune() that [cost] holds (a cell scale is a recipe's); [optimizer] holds `name`, `bounds`
# and the optimizer's options.
COST_KEYS = tuple(k for k in CostOptions.KEYS if k != "cell_scale")

_PATHS = trajectories.PATH_BUILDERS
PATHS = trajectories.PATH_KINDS
_CONTROLLERS = KIND_NAMES  # the registered kinds, always current
DISTURBANCES = ("none", "wheel_sine")
#: The plants of ``[robot] plant``.
ROBOT_MODELS = PLANT_MODELS
# [controller] keys that choose the gains rather than configure the controller.
_GAIN_KEYS = ("gains", "gains_from", "gains_path", "gains_controller")
# The structure keywords each controller kind takes (its class's keywords other than the gains).


def _structure() -> dict[str, tuple[str, ...]]:
    """The structure keys of each registered kind."""
    return {name: kind.structure for name, kind in KINDS.items()}


class Config:
    """A parsed configuration: the sections as plain dicts, plus where they came from.

    Parameters
    ----------
    data : mapping
        The parsed TOML document.
    source : str, optional
        Where it was read from, for messages.
    """

    def __init__(self, data: Mapping[str, Any], source: str = "<config>") -> None:
        self.source = source
        self.data = dict(data)
        known = set(SECTIONS) | set(TOP_LEVEL)
        for key in self.data:
            if key not in known:
                raise self.error(None, key, f"unknown {'section' if isinstance(self.data[key], dict) else 'key'}",
                                 sorted(known))
        for name in SECTIONS:
            value = self.data.get(name, [] if name == "scenario" else {})
            expect = list if name == "scenario" else dict
            if not isinstance(value, expect):
                raise self.error(None, name, f"must be a {'[[scenario]] array of tables' if expect is list else 'table'}")
        if "controller" in self.data:
            # fpid 0.2's `type` is read as `kind`, with the one warning, here: every later read sees `kind`.
            self.data["controller"] = ControllerTable.spelled(self.data["controller"], Where(source, "controller"))
        if "robot" in self.data:
            # And fpid 0.2's [robot] model as plant.
            self.data["robot"] = RobotTable.spelled(self.data["robot"], Where(source, "robot"))

    # -- messages --------------------------------------------------------------------------------------
    def error(self, section: str | None, key: str | None, message: str, known: Any = None) -> ConfigError:
        """A :class:`ConfigError` located at ``[section] key`` of this file, with the closest known key."""
        return Where(self.source, section).error(key, message, None if known is None else list(known))

    def section(self, name: str) -> dict[str, Any]:
        return dict(self.data.get(name, {}))

    @property
    def seed(self) -> int:
        seed = self.data.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise self.error(None, "seed", f"must be a non-negative integer, got {toml_value(seed)}")
        return seed

    @property
    def threads(self) -> int | None:
        threads = self.data.get("threads")
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
            raise self.error(None, "threads", f"must be a positive integer, got {toml_value(threads)}")
        return threads

    def call(self, section: str, fn: Callable[..., Any], kwargs: Mapping[str, Any], *args: Any,
             what: str | None = None) -> Any:
        """``fn(*args, **kwargs)`` with unknown keys refused and the API's own errors given a location.

        ``what`` (e.g. ``path = "circle"``) says whose keys these are, in the messages.
        """
        params = inspect.signature(fn).parameters
        accepts_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
        names = [n for n, p in params.items() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)]
        names = names[len(args):]
        for key in kwargs:
            if not accepts_any and key not in names:
                raise self.error(section, key, "unknown key" + (f" for {what}" if what else ""), names)
        if what:
            missing = [n for n in names if params[n].default is params[n].empty and n not in kwargs]
            if missing:
                raise self.error(section, None, f"{missing[0]} is required for {what} (its keys: {', '.join(names)})")
        try:
            return fn(*args, **kwargs)
        except (TypeError, ValueError, ArithmeticError) as exc:
            # ArithmeticError: e.g. int(duration / dt) of a path far too long for the double range.
            raise self.error(section, None, toml_spelling(str(exc), dict(kwargs))) from None

    def renamed(self, section: str, key: str, kind: str, value: Any) -> Any:
        """``value`` with a 0.1 spelling replaced by its current name, the file's location in the warning."""
        new = _names.current(kind, value, warn=False)
        if new is not value:
            deprecated(f"{self.source}: [{section}] {key} = {toml_value(value)} is now {toml_value(new)}; the old "
                       "spelling will be refused in fpid {removed_in}", _names.REMOVED_IN, stacklevel=3)
        return new

    # -- builders --------------------------------------------------------------------------------------
    def path_name(self) -> str:
        return PathTable.from_toml(self.section("reference"), Where(self.source, "reference"), PATHS,
                                   default="infinity").path

    def reference(self) -> trajectories.Reference:
        """The reference path of ``[reference]`` with its start pose applied."""
        sec = self.section("reference")
        path = self.path_name()
        sec.pop("path", None)
        what = f"path = {toml_value(path)}"
        # A line's own keyword `start` is its first point; every other path's `start` is the robot's pose.
        start = None if path == "line" else sec.pop("start", None)
        if start is not None and "initial_pose" in sec:
            raise self.error("reference", "start", "start and initial_pose both set the start pose: keep one")
        if path == "samples":
            if "file" not in sec:
                raise self.error("reference", None, f"file is required for {what} (a CSV file of t, x, y[, theta, "
                                 "v, omega])")
            file = sec.pop("file")
            if not isinstance(file, str):
                raise self.error("reference", "file", f"must be a CSV file path, got {toml_value(file)}")
            columns = _read_csv(self, Path(self._relative(file)))
            ref = self.call("reference", trajectories.from_samples, sec, *columns, what=what)
        else:
            ref = self.call("reference", _PATHS[path], sec, what=what)
        if start is not None:
            ref = ref.with_initial_pose(self.pose("reference", "start", start, path))
        return ref

    def pose(self, section: str, key: str, value: Any, path: str | None = None) -> np.ndarray:
        """A start pose: ``[x, y, theta]`` or a preset name of the paper's paths."""
        if isinstance(value, str):
            presets = {"nominal": trajectories.NOMINAL_START, "robust": trajectories.ROBUST_START}
            value = self.renamed(section, key, "start", value)
            if value not in presets:
                raise self.error(section, key, f"unknown preset {toml_value(value)}", list(presets))
            if not isinstance(path, str) or path not in presets[value]:
                raise self.error(section, key, f"preset {toml_value(value)} exists for path = "
                                 f"{' or '.join(map(toml_value, presets[value]))} only; give [x, y, theta]")
            return np.asarray(presets[value][path], dtype=float)
        try:
            p = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise self.error(section, key, f"must be [x, y, theta] numbers, got {toml_value(value)}") from None
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise self.error(section, key, f"must be three finite numbers [x, y, theta], got {toml_value(value)}")
        return p

    def robot(self, reference: trajectories.Reference | None = None) -> Any:
        """The robot of ``[robot]``: ``plant = "kinematic"`` (default, :class:`fpid_core.Robot`) or
        ``"mujoco"`` (:class:`fpid_core.plant.MujocoRobot`, the ``[physics]`` extra), with the plant's keywords."""
        sec = self.section("robot")
        plant = RobotTable.from_toml(sec, Where(self.source, "robot"), list(ROBOT_MODELS)).plant
        sec.pop(RobotTable.KEY, None)
        if "dt" not in sec and reference is not None and reference.dt is not None:
            sec["dt"] = reference.dt
        if plant == "mujoco":
            from ..plant.mujoco import MujocoRobot

            return self.call("robot", MujocoRobot, sec, what='plant = "mujoco"')
        return self.call("robot", Robot, sec)

    def disturbance(self, section: str = "disturbance", value: Any = None) -> str | None:
        if value is None:
            value = self.section("disturbance").get("type", "none")
            extra = set(self.section("disturbance")) - {"type"}
            if extra:
                raise self.error("disturbance", sorted(extra)[0], "unknown key", ["type"])
        at = "type" if section == "disturbance" else "disturbance"
        value = self.renamed(section, at, "disturbance", value)
        if not isinstance(value, str) or value not in DISTURBANCES:
            raise self.error(section, at,
                             f"must be one of {', '.join(map(toml_value, DISTURBANCES))}, got {toml_value(value)}")
        return None if value == "none" else "wheel_sine"

    def scenarios(self, reference: trajectories.Reference | None = None) -> list[tuple[str, Any]]:
        """``(name, Scenario)`` of the nominal case and of every ``[[scenario]]``, in file order."""
        from ..rollout.simulate import Scenario

        ref = self.reference() if reference is None else reference
        path = self.path_name()
        out = [(path, Scenario(ref, disturbance=self.disturbance()))]
        for k, sc in enumerate(self.data.get("scenario", [])):
            where = f"scenario[{k}]"
            table = ScenarioTable.from_toml(sc, Where(self.source, where))
            pose = ref.initial_pose if table.start is None else self.pose(where, "start", sc["start"], path)
            kwargs = {"initial_pose": pose, "weight": 1.0 if table.weight is None else table.weight,
                      "disturbance": self.disturbance(where, "none" if table.disturbance is None else table.disturbance)}
            out.append((f"{path}_scenario{k + 1}", self.call(where, Scenario, kwargs, ref)))
        return out

    def controller_kind(self) -> str:
        return ControllerTable.from_toml(self.section("controller"), Where(self.source, "controller"), _CONTROLLERS,
                                         warn=False).kind

    def controller_options(self) -> dict[str, Any]:
        """The controller's structure keywords (a ``fis`` file is read here), checked against its kind."""
        sec = self.section("controller")
        kind = self.controller_kind()
        for key in ("kind", *_GAIN_KEYS):
            sec.pop(key, None)
        structure = _structure()
        always = KINDS[kind].fixed  # what the kind always has: a file that states it is consistent
        every = sorted({k for keys in structure.values() for k in keys})
        for key in list(sec):
            if key in structure[kind]:
                continue
            if key not in every:
                raise self.error("controller", key, "unknown key", [*structure[kind], "kind", *_GAIN_KEYS])
            if key in always:
                fixed = toml_value(always[key])
                if sec[key] == always[key] and type(sec[key]) is type(always[key]):
                    del sec[key]  # what the kind does anyway
                    continue
                others = " or ".join(f'"{k}"' for k, keys in structure.items() if key in keys)
                raise self.error("controller", key, f"kind = {toml_value(kind)} always has {key} = {fixed}: remove "
                                 f"{key} (or set it to {fixed}), or choose kind = {others}")
            takers = " or ".join(f'"{k}"' for k, keys in structure.items() if key in keys)
            raise self.error("controller", key, f"applies to kind = {takers} only, not {toml_value(kind)}: remove it")
        if "feedforward" in sec and not isinstance(sec["feedforward"], bool):
            # The classes take any truthy value; a file's "no" must not mean yes.
            raise self.error("controller", "feedforward", f"must be true or false, got {toml_value(sec['feedforward'])}")
        if "fis" in sec:
            from ..fuzzy import read_fis

            if not isinstance(sec["fis"], str):
                raise self.error("controller", "fis", f"must be a .fis file path, got {toml_value(sec['fis'])}")
            try:
                sec["fis"] = read_fis(self._relative(sec["fis"]), clamp_inputs=True)
            except (OSError, ValueError) as exc:
                raise self.error("controller", "fis", str(exc)) from None
        return sec

    def gains(self) -> list[float]:
        """The gains of ``[controller]``: ``gains`` or what ``gains_from`` names, length-checked for its kind."""
        return self._gains_and_structure()[0]

    def _gains_and_structure(self) -> tuple[list[float], dict[str, Any]]:
        # The gains, and with gains_from the structure keys they were tuned with (the FIS aside: a file names it).
        sec = self.section("controller")
        kind = self.controller_kind()
        for key in ("gains_path", "gains_controller"):
            if key in sec and "gains_from" not in sec:
                raise self.error("controller", key, "only applies with gains_from = a results.json of "
                                 "`fpid reproduce`: remove it")
        if "gains" in sec and "gains_from" in sec:
            raise self.error("controller", "gains_from", "gains and gains_from are both set: keep one")
        if "gains" in sec:
            return self.gain_list("gains", sec["gains"]), {}
        if "gains_from" in sec:
            return self._gains_from(sec["gains_from"])
        names = _gain_names(kind)
        raise self.error("controller", None, f"kind = {toml_value(kind)} needs gains = [...] ({len(names)} numbers: "
                         f"{_name_range(names)}) or gains_from = a file `fpid tune` wrote (e.g. "
                         "\"fpid-tune/result.json\")")

    def gain_list(self, key: str, value: Any, source: str = "") -> list[float]:
        """``value`` as a list of floats of the length ``[controller] kind`` takes."""
        out = _floats(self, key, value)
        kind = self.controller_kind()
        names = _gain_names(kind)
        if len(out) != len(names):
            raise self.error("controller", key, f"{source}kind = {toml_value(kind)} takes {len(names)} gains "
                             f"({_name_range(names)}), got {len(out)}")
        return out

    def controller(self, gains: Any = None) -> Any:
        """The controller of ``[controller]`` with ``gains`` (else ``gains`` or ``gains_from`` from the file)."""
        kind = self.controller_kind()
        given = self.controller_options()  # the structure keys are checked (and a fis file read) before the gains
        adopted: dict[str, Any] = {}
        if gains is None:
            gains, adopted = self._gains_and_structure()
        else:
            gains = self.gain_list("gains", list(np.ravel(gains)))
        # Structure keys the file leaves out take the values the gains were tuned with.
        options = {**adopted, **given}
        registered = KINDS[kind]
        if not registered.loop_gains:  # a kind without loops takes its few gains as arguments
            return self.call("controller", registered.cls, {}, *gains)
        return self.call("controller", registered.cls, options, gains)

    def tune_options(self) -> tuple[str | None, dict[str, Any]]:
        """The optimizer's name and the keywords of :func:`~fpid_core.tune` from ``[cost]`` and ``[optimizer]``.

        With neither section (or ``[optimizer]`` holding only ``recipe``) the name is None and the recipe
        (``"default"`` unless named) chooses optimizer, bounds and cost, as ``tune(reference)`` does. A
        section that names the search (an optimizer, its options, bounds, a cost) without a ``recipe`` is the
        paper-literal recipe's run with those changes: ``recipe = "literal"`` is passed to ``tune``, which would
        otherwise take them as changes of ``"default"``.
        """
        from ..tuning.recipes import RECIPES
        from ..tuning.options import OPTIMIZERS, OPTION_KINDS as _OPTION_KINDS

        cost = CostOptions.from_toml(self.section("cost"), Where(self.source, "cost"), COST_KEYS)[0].given()
        options = self.section("optimizer")
        recipe = self.renamed("optimizer", "recipe", "recipe", options.pop("recipe", None))
        if recipe is not None and (not isinstance(recipe, str) or recipe not in RECIPES):
            raise self.error("optimizer", "recipe", f"unknown recipe {toml_value(recipe)}", list(RECIPES))
        if "name" not in options and not options and not cost:
            # Nothing about the search given: the recipe decides all of it ("default" unless named).
            return None, {"recipe": recipe or "default"}
        name = options.pop("name", "firefly")
        if not isinstance(name, str) or name not in OPTIMIZERS:
            raise self.error("optimizer", "name", f"unknown optimizer {toml_value(name)}", list(OPTIMIZERS))
        options["recipe"] = "literal" if recipe is None else recipe
        known = ["recipe", "bounds", "checkpoint_every", *_OPTION_KINDS[name]]
        for key in options:
            others = [toml_value(n) for n, kinds in _OPTION_KINDS.items() if key in kinds]
            if key in known:
                continue
            if others:
                raise self.error("optimizer", key, f"applies to name = {' or '.join(others)} only, not "
                                 f"{toml_value(name)}: remove it (its options: {', '.join(known)})")
            raise self.error("optimizer", key, f"unknown key for name = {toml_value(name)}", known)
        return name, {**cost, **options}

    def fis_tuning(self) -> dict[str, Any]:
        """``[tune] what``: the ``tune=`` keyword of :func:`~fpid_core.tune` (gains, and the FuzzyPID's sets
        and rules), or nothing when the section is absent."""
        from ..tuning.fis_tuning import WHAT, what_to_tune

        section = self.section("tune")
        for key in section:
            if key != "what":
                raise self.error("tune", key, "unknown key", ["what"])
        if "what" not in section:
            return {}
        what = section["what"]
        if not isinstance(what, list):
            raise self.error("tune", "what", f"must be a list of {', '.join(map(toml_value, WHAT))}, got {toml_value(what)}")
        try:
            chosen = what_to_tune(what)
        except (TypeError, ValueError) as exc:
            raise self.error("tune", "what", str(exc).replace("tune must", "must").replace("tune: ", "")) from None
        if chosen != ("gains",) and self.controller_kind() != "fuzzy_pid":
            raise self.error("tune", "what", f"{toml_value(list(chosen))} needs [controller] kind = \"fuzzy_pid\"")
        return {"tune": chosen}

    def api_error(self, exc: Exception, sections: tuple[str, ...]) -> ConfigError:
        """``exc`` of an API call that took keys of several ``sections``, located at the key it names."""
        message = str(exc)
        for section in sections:
            values = self.section(section)
            for key in sorted(values, key=len, reverse=True):
                if re.search(rf"\b{re.escape(key)}\b", message):
                    return self.error(section, key, toml_spelling(message, values))
        return self.error(None, None, toml_spelling(message, {s: self.section(s) for s in sections}))

    def _gains_from(self, file: Any) -> tuple[list[float], dict[str, Any]]:
        from ..tuning import load_result
        from ..tuning.records import KIND_KEY, record_kind

        if not isinstance(file, str):
            raise self.error("controller", "gains_from", f"must be a result file path, got {toml_value(file)}")
        path = Path(self._relative(file))
        try:
            result = load_result(path)
        except OSError as exc:
            raise self.error("controller", "gains_from", f"cannot read {path}: {exc}") from None
        except ValueError as exc:
            results = _reproduce_results(path)
            if results is None:
                raise self.error("controller", "gains_from", f"{exc}; expected what `fpid tune` writes "
                                 "(result.json) or the results.json of `fpid reproduce`") from None
            return self._gains_of_results(path, results)
        for key in ("gains_path", "gains_controller"):
            if key in self.section("controller"):
                raise self.error("controller", key, f"{path} is a tuning result with one set of gains: remove {key}")
        tuned = dict(result.settings["controller"])
        kind = record_kind(tuned)
        tuned = {k: v for k, v in tuned.items() if k not in (KIND_KEY, "name")}
        self._same_kind(path, kind)
        if KINDS[kind].structure:
            self._same_structure(path, tuned)
        return self.gain_list("gains_from", result.x.tolist(), f"{path}: "), self._adoptable(tuned)

    def _same_kind(self, path: Path, kind: str) -> None:
        if kind != self.controller_kind():
            raise self.error("controller", "kind", f"gains_from = {toml_value(str(path))} holds gains of a "
                             f"{toml_value(kind)} controller: set kind = {toml_value(kind)}")

    def _adoptable(self, tuned: Mapping[str, Any]) -> dict[str, Any]:
        # The structure keys of a tuned controller that this file's kind takes (its FIS is named by the file).
        kind = self.controller_kind()
        return {k: v for k, v in tuned.items() if k in _structure().get(kind, ()) and k != "fis"}

    def _same_structure(self, path: Path, tuned: Mapping[str, Any]) -> None:
        """Refuse gains tuned for another structure (frame, feed-forward, FIS) than the one this file's
        controller states; the keys it leaves out take the tuned values (see :meth:`controller`)."""
        from ..tuning.container import normalized as _normalized
        from ..tuning.records import controller_settings as _controller_settings

        options = self.controller_options()
        ours = _normalized(_controller_settings(self.controller_kind(), {**self._adoptable(tuned), **options}))
        for key, value in sorted(ours.items()):
            if key in tuned and tuned[key] != value:
                fix = "point fis at the FIS it was tuned with" if key == "fis" else f"set {key} = {toml_value(tuned[key])}"
                raise self.error("controller", key, f"gains_from = {toml_value(str(path))} was tuned with another "
                                 f"{key}: {fix}, or tune again")

    def _gains_of_results(self, path: Path, results: Mapping[str, Any]) -> tuple[list[float], dict[str, Any]]:
        """Gains from the ``results.json`` of ``fpid reproduce``: per path, then per controller."""
        from ..paper.experiments import DEFAULT

        from ..paper.protocol import SCHEMA as PROTOCOL

        sec = self.section("controller")
        if results.get("schema") == PROTOCOL:
            # The held-out protocol: the first seed's gains on the primary robot, per path and variant
            # ("fuzzy_pid_ff/nominal", "kanayama/nominal", ...).
            robot = results["protocol"]["robot"][0]["name"]
            runs: dict[str, Any] = next(iter(results["runs"].values()), {}).get(robot, {})
            table = {p: {v: rec["gains"] for v, rec in per.items()} for p, per in runs.items()}
            controllers = {v: rec["controller"] for per in runs.values() for v, rec in per.items()}
            bases = {p: {v: rec["kanayama_base"] for v, rec in per.items() if "kanayama_base" in rec}
                     for p, per in runs.items()}
        else:
            table = results.get("metadata", {}).get("gains")
            # The literal setting's file stores each tuned Kanayama base beside the gains (fpid 0.3 on).
            controllers, bases = {}, results.get("metadata", {}).get("kanayama_base", {})
        if not isinstance(table, Mapping) or not table:
            raise self.error("controller", "gains_from", f"{path} holds no gains (metadata.gains)")
        path_name = self._pick(path, "gains_path", sec.get("gains_path"), table, "path")
        per = table[path_name]
        name = self._pick(path, "gains_controller", sec.get("gains_controller"), per, "controller")
        spec = dict(DEFAULT["controllers"].get(controllers.get(name, name), {}))
        if name in bases.get(path_name, {}):  # the Kanayama base this run tuned, in place of "tuned"
            spec["kanayama_base"] = bases[path_name][name]
        kind = spec.pop("kind", self.controller_kind())
        self._same_kind(path, kind)
        if KINDS[kind].structure:
            self._same_structure(path, spec)
        return self.gain_list("gains_from", per[name], f"{path} [{path_name}][{name}]: "), self._adoptable(spec)

    def _pick(self, path: Path, key: str, value: Any, choices: Mapping[str, Any], what: str) -> str:
        listed = ", ".join(map(toml_value, choices))
        if value is None:
            if len(choices) == 1:
                return next(iter(choices))
            raise self.error("controller", None, f"gains_from = {toml_value(str(path))} holds gains for more than one "
                             f"{what}: set {key} = one of {listed}")
        if not isinstance(value, str) or value not in choices:
            raise self.error("controller", key, f"{path} has no {what} {toml_value(value)}; choose one of {listed}")
        return value

    def _relative(self, file: str) -> str:
        """Paths in a file are relative to the file."""
        p = Path(file)
        if not p.is_absolute() and self.source not in ("<config>", "<default>"):
            p = Path(self.source).parent / p
        return str(p)


def _gain_names(kind: str) -> tuple[str, ...]:
    from ..tuning.records import GAIN_NAMES as _GAIN_NAMES

    return _GAIN_NAMES[kind]


def _name_range(names: tuple[str, ...]) -> str:
    return ", ".join(names) if len(names) <= 3 else f"{names[0]}, {names[1]}, ..., {names[-1]}"


def _reproduce_results(path: Path) -> dict | None:
    """The results of ``fpid reproduce`` in ``path``, or None if it is not such a file."""
    from ..paper.protocol import SCHEMAS, upgrade
    from ..report import SCHEMA, read_results

    try:
        results = read_results(path)
    except (OSError, ValueError):
        return None
    if results.get("schema") in SCHEMAS:
        return upgrade(results)
    return results if results.get("schema") == SCHEMA else None


def _floats(cfg: Config, key: str, value: Any) -> list[float]:
    if not isinstance(value, list):  # a string or a table would iterate as characters or keys
        raise cfg.error("controller", key, f"must be a list of numbers, got {toml_value(value)}")
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        raise cfg.error("controller", key, f"must be a list of numbers, got {toml_value(value)}")
    out = [float(v) for v in value]
    if not all(math.isfinite(v) for v in out):
        raise cfg.error("controller", key, f"must be finite numbers, got {toml_value(value)}")
    return out


def _read_csv(cfg: Config, path: Path) -> list[np.ndarray]:
    try:
        return trajectories.read_sample_columns(path)
    except ValueError as exc:
        raise cfg.error("reference", "file", str(exc)) from None


def loads(text: str, source: str = "<config>") -> Config:
    """Parse a configuration from TOML text."""
    return Config(_io.parse_toml(text, source, ConfigError), source)


def load(path: str | Path) -> Config:
    """Read a configuration file.

    Raises
    ------
    ConfigError
        If the file cannot be read, is not valid TOML (the message has the line), or has unknown sections.
    """
    return Config(_io.read_toml(path, "configuration", ConfigError), str(path))


def keys_text() -> str:
    """Every key of every section and what it reaches, as ``fpid config --keys`` prints it."""
    from ..tuning.options import OPTION_KINDS as _OPTION_KINDS

    def keywords(fn: Callable[..., Any], skip: int = 0) -> str:
        params = list(inspect.signature(fn).parameters.values())[skip:]
        return ", ".join(p.name for p in params if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD))

    lines = [f"top level: {', '.join(TOP_LEVEL)}", "[reference] path = one of " + ", ".join(PATHS) + ", plus:"]
    for name, fn in _PATHS.items():
        own = "" if name == "line" else "start, "  # a line's `start` is its own first point
        lines.append(f"  {name}: {own}{keywords(fn)}  (fpid_core.trajectories.{fn.__name__})")
    lines.append(f"  samples: start, file, {keywords(trajectories.from_samples, 6)}  (a CSV file of t, x, y[, theta, "
                 "v, omega] read into fpid_core.trajectories.from_samples)")
    lines.append(f"[robot] plant = one of {', '.join(ROBOT_MODELS)}; kinematic: {keywords(Robot)}  (fpid_core.Robot)")
    from ..plant.mujoco import MujocoRobot

    lines.append(f"  mujoco: {keywords(MujocoRobot)}  (fpid_core.plant.MujocoRobot, the [physics] extra)")
    lines.append(f"[disturbance] type = one of {', '.join(DISTURBANCES)}")
    lines.append(f"[controller] kind = one of {', '.join(_CONTROLLERS)} (type until fpid 0.4); {', '.join(_GAIN_KEYS)}; "
                 "and")
    for kind, keys in _structure().items():
        fixed = ", ".join(f"{k} = {toml_value(v)}" for k, v in KINDS[kind].fixed.items())
        lines.append(f"  {kind}: {', '.join(keys)}" if keys else f"  {kind}: none (it always has {fixed})")
    lines.append(f"[cost] {', '.join(COST_KEYS)}  (fpid_core.tune)")
    from ..tuning.fis_tuning import WHAT
    from ..tuning.recipes import RECIPES

    lines.append("[optimizer] recipe = one of " + ", ".join(RECIPES) + " (\"default\" when the section and [cost] "
                 "are absent: the recipe chooses the search; \"literal\" when they name the search without it); "
                 "name = one of " + ", ".join(_OPTION_KINDS) + "; bounds, checkpoint_every; and")
    for name, kinds in _OPTION_KINDS.items():
        lines.append(f"  {name}: {', '.join(kinds)}  (fpid_core.optimize.{name})")
    lines.append(f"[tune] what = a list of {', '.join(WHAT)}  (the tune= keyword of fpid_core.tune)")
    lines.append("[[scenario]] start = [x, y, theta] or a preset, disturbance = one of "
                 f"{', '.join(DISTURBANCES)}, weight  (fpid_core.Scenario)")
    return "\n".join(lines) + "\n"
