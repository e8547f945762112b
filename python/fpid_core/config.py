"""TOML configuration for the command line: paths, robot, controller, cost and optimizer in one file.

Every key of a section is the keyword of the Python function or class it configures, so the configuration can
reach every option of the API and the API stays the one place where values are checked. This module only adds
what a file needs: unknown keys are rejected (with the closest known key suggested), and every error names the
file, the section and the key.

Sections
--------
``[reference]``
    ``path`` names the builder in :mod:`fpid_core.trajectories` (``infinity``, ``star``, ``circle``, ``line``,
    ``lissajous``, ``waypoints`` for :func:`~fpid_core.trajectories.from_waypoints`, ``samples`` for a CSV file
    of ``t, x, y[, theta, v, omega]`` read into :func:`~fpid_core.trajectories.from_samples`); the other keys
    are that builder's keywords (``file`` for ``samples``). ``start`` is an optional initial pose
    ``[x, y, theta]`` or the name of a preset (``"paper"``, ``"robust"`` for the paper's robustness test).
``[robot]``
    Keywords of :class:`fpid_core.Robot` (``dt`` defaults to the reference's step).
``[disturbance]``
    ``type = "none" | "paper"`` (the paper's ``0.1 sin(2t)`` on both wheels).
``[controller]``
    ``type = "fuzzy_pid" | "pid" | "kanayama"``, ``gains`` (or ``gains_from`` = a saved tuning result), the
    controller's keywords (``error_frame``, ``feedforward``, ...), ``fis`` = a MATLAB ``.fis`` file for the
    fuzzy PID.
``[cost]``, ``[optimizer]``, ``[[scenario]]``
    Tuning: keywords of :class:`fpid_core.PopulationCost` and of the optimizer, and extra scenarios
    (``start``, ``disturbance``, ``weight``) scored together with the nominal case.
"""

from __future__ import annotations

import difflib
import inspect
import math
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

from . import trajectories
from .controllers import PID, FuzzyPID, Kanayama
from .robot import Robot

SECTIONS = ("reference", "robot", "disturbance", "controller", "cost", "optimizer", "scenario", "output")
TOP_LEVEL = ("seed", "threads")

_PATHS: dict[str, Callable[..., trajectories.Reference]] = {
    "infinity": trajectories.infinity,
    "star": trajectories.star,
    "circle": trajectories.circle,
    "line": trajectories.line,
    "lissajous": trajectories.lissajous,
    "waypoints": trajectories.from_waypoints,
}
_CONTROLLERS: dict[str, type] = {"fuzzy_pid": FuzzyPID, "pid": PID, "kanayama": Kanayama}
DISTURBANCES = ("none", "paper")


class ConfigError(ValueError):
    """A configuration that cannot be used; the message names the file, section and key."""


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

    # -- messages --------------------------------------------------------------------------------------
    def error(self, section: str | None, key: str | None, message: str, known: Any = None) -> ConfigError:
        where = f"{self.source}: " + (f"[{section}] " if section else "") + (f"{key}: " if key else "")
        hint = ""
        if key is not None and known:
            close = difflib.get_close_matches(key, list(known), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else f" (expected one of {', '.join(known)})"
        return ConfigError(where + message + hint)

    def section(self, name: str) -> dict[str, Any]:
        return dict(self.data.get(name, {}))

    @property
    def seed(self) -> int:
        seed = self.data.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise self.error(None, "seed", f"must be a non-negative integer, got {seed!r}")
        return seed

    @property
    def threads(self) -> int | None:
        threads = self.data.get("threads")
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
            raise self.error(None, "threads", f"must be a positive integer, got {threads!r}")
        return threads

    def call(self, section: str, fn: Callable[..., Any], kwargs: Mapping[str, Any], *args: Any) -> Any:
        """``fn(*args, **kwargs)`` with unknown keys refused and the API's own errors given a location."""
        params = inspect.signature(fn).parameters
        accepts_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
        names = [n for n, p in params.items() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)]
        for key in kwargs:
            if not accepts_any and key not in names:
                raise self.error(section, key, "unknown key", names)
        try:
            return fn(*args, **kwargs)
        except (TypeError, ValueError, ArithmeticError) as exc:
            # ArithmeticError: e.g. int(duration / dt) of a path far too long for the double range.
            raise self.error(section, None, str(exc)) from None

    # -- builders --------------------------------------------------------------------------------------
    def reference(self) -> trajectories.Reference:
        """The reference path of ``[reference]`` with its start pose applied."""
        sec = self.section("reference")
        path = sec.pop("path", "infinity")
        start = sec.pop("start", None)
        if not isinstance(path, str):
            raise self.error("reference", "path", f"must be a path name, got {path!r}", [*_PATHS, "samples"])
        if path == "samples":
            file = sec.pop("file", None)
            if not isinstance(file, str):
                raise self.error("reference", "file", "a CSV file path is required for path = 'samples'")
            columns = _read_csv(self, Path(self._relative(file)))
            ref = self.call("reference", trajectories.from_samples, sec, *columns)
        elif path in _PATHS:
            ref = self.call("reference", _PATHS[path], sec)
        else:
            raise self.error("reference", "path", f"unknown path {path!r}", [*_PATHS, "samples"])
        if start is not None:
            ref = ref.with_initial_pose(self.pose("reference", "start", start, path))
        return ref

    def pose(self, section: str, key: str, value: Any, path: str | None = None) -> np.ndarray:
        """A start pose: ``[x, y, theta]`` or a preset name of the paper's paths."""
        if isinstance(value, str):
            presets = {"paper": trajectories.PAPER_START, "robust": trajectories.ROBUST_START}
            if not isinstance(path, str):
                raise self.error(section, key, f"a preset start needs a path name, got path = {path!r}")
            if value not in presets:
                raise self.error(section, key, f"unknown preset {value!r}", list(presets))
            if path not in presets[value]:
                raise self.error(section, key, f"preset {value!r} exists for {', '.join(presets[value])} only")
            return np.asarray(presets[value][path], dtype=float)
        try:
            p = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise self.error(section, key, f"must be [x, y, theta] numbers, got {value!r}") from None
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise self.error(section, key, f"must be three finite numbers [x, y, theta], got {value!r}")
        return p

    def robot(self, reference: trajectories.Reference | None = None) -> Robot:
        sec = self.section("robot")
        if "dt" not in sec and reference is not None and reference.dt is not None:
            sec["dt"] = reference.dt
        return self.call("robot", Robot, sec)

    def disturbance(self, section: str = "disturbance", value: Any = None) -> str | None:
        if value is None:
            value = self.section("disturbance").get("type", "none")
            extra = set(self.section("disturbance")) - {"type"}
            if extra:
                raise self.error("disturbance", sorted(extra)[0], "unknown key", ["type"])
        if not isinstance(value, str) or value not in DISTURBANCES:
            raise self.error(section, "type" if section == "disturbance" else "disturbance",
                             f"must be one of {', '.join(DISTURBANCES)}, got {value!r}")
        return None if value == "none" else "paper"

    def controller_kind(self) -> str:
        kind = self.section("controller").get("type", "fuzzy_pid")
        if not isinstance(kind, str) or kind not in _CONTROLLERS:
            raise self.error("controller", "type", f"unknown controller {kind!r}", list(_CONTROLLERS))
        return kind

    def controller_options(self) -> dict[str, Any]:
        """The controller's keywords other than its gains (a ``fis`` file is read here)."""
        sec = self.section("controller")
        kind = self.controller_kind()
        for key in ("type", "gains", "gains_from"):
            sec.pop(key, None)
        if "fis" in sec:
            if kind != "fuzzy_pid":
                raise self.error("controller", "fis", "only the fuzzy_pid controller takes a FIS")
            from .fuzzy import read_fis

            if not isinstance(sec["fis"], str):
                raise self.error("controller", "fis", f"must be a .fis file path, got {sec['fis']!r}")
            try:
                sec["fis"] = read_fis(self._relative(sec["fis"]), clamp_inputs=True)
            except (OSError, ValueError) as exc:
                raise self.error("controller", "fis", str(exc)) from None
        return sec

    def controller(self, gains: Any = None) -> Any:
        """The controller of ``[controller]`` with ``gains`` (else ``gains`` or ``gains_from`` from the file)."""
        sec = self.section("controller")
        kind = self.controller_kind()
        options = self.controller_options()
        if gains is None:
            gains = sec.get("gains")
            if gains is None and "gains_from" in sec:
                gains = self._gains_from(sec["gains_from"])
        if kind == "kanayama":
            if gains is not None:
                options = {**dict(zip(("kx", "ky", "ktheta"), _floats(self, "gains", gains))), **options}
            return self.call("controller", Kanayama, options)
        if gains is None:
            raise self.error("controller", "gains", f"the {kind} controller needs gains (or gains_from = a result file)")
        return self.call("controller", _CONTROLLERS[kind], options, _floats(self, "gains", gains))

    def _gains_from(self, file: Any) -> list[float]:
        import json

        if not isinstance(file, str):
            raise self.error("controller", "gains_from", f"must be a result file path, got {file!r}")
        path = Path(self._relative(file))
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise self.error("controller", "gains_from", f"cannot read {path}: {exc}") from None
        gains = data.get("gains") if isinstance(data, dict) else None
        if gains is None:
            raise self.error("controller", "gains_from", f"{path} holds no 'gains'")
        return _floats(self, "gains_from", gains)

    def _relative(self, file: str) -> str:
        """Paths in a file are relative to the file."""
        p = Path(file)
        if not p.is_absolute() and self.source not in ("<config>", "<default>"):
            p = Path(self.source).parent / p
        return str(p)


def _floats(cfg: Config, key: str, value: Any) -> list[float]:
    if not isinstance(value, list):  # a string or a table would iterate as characters or keys
        raise cfg.error("controller", key, f"must be a list of numbers, got {value!r}")
    try:
        out = [float(v) for v in value]
    except (TypeError, ValueError):
        raise cfg.error("controller", key, f"must be a list of numbers, got {value!r}") from None
    if not all(math.isfinite(v) for v in out):
        raise cfg.error("controller", key, "must be finite numbers")
    return out


def _read_csv(cfg: Config, path: Path) -> list[np.ndarray]:
    try:
        text = path.read_text()
    except OSError as exc:
        raise cfg.error("reference", "file", f"cannot read {path}: {exc}") from None
    rows = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        try:
            rows.append([float(v) for v in line.replace(";", ",").split(",")])
        except ValueError:
            if not rows:  # a header line
                continue
            raise cfg.error("reference", "file", f"{path}, line {lineno}: not a row of numbers: {line!r}") from None
    widths = {len(r) for r in rows}
    if not rows or len(widths) != 1 or not 3 <= widths.pop() <= 6:
        raise cfg.error("reference", "file", f"{path}: expected rows of 3 to 6 numbers (t, x, y[, theta, v, omega])")
    return list(np.asarray(rows, dtype=float).T)


def loads(text: str, source: str = "<config>") -> Config:
    """Parse a configuration from TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    return Config(data, source)


def load(path: str | Path) -> Config:
    """Read a configuration file.

    Raises
    ------
    ConfigError
        If the file cannot be read, is not valid TOML (the message has the line), or has unknown sections.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read: {exc}") from None
    return loads(text, str(path))
