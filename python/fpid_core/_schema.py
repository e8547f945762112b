"""The one configuration schema every TOML file of fpid is read with, and the one deprecation helper.

A file kind (a tune configuration, a study, the protocol, a paper setting, a fit file) is a composition of the
tables here: :class:`PathTable`, :class:`RobotTable`, :class:`ControllerTable`, :class:`ScenarioTable`,
:class:`CostOptions` and :class:`MonteCarlo`, each a frozen dataclass read by ``from_toml(table, where)``. This
module checks what a file adds to the API: which keys a table has (unknown ones refused once, with the closest
known one), their TOML types, and where each sits. The values themselves are checked by the function or class
they reach (``Robot``, a path builder, ``Recipe``), whose message the loader locates with :meth:`Where.wrap`.

Every refusal is a :class:`ConfigError` (a ``ValueError``) whose message names the file, the table and the key,
with values spelled as TOML spells them: ``x.toml: [robot] half_trak: unknown key (did you mean 'half_track'?)``.

This module sits at the bottom of the stack: it imports none of the package's stages (the registries a name is
checked against, such as the path kinds, are passed in by the loader).
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, NoReturn

import numpy as np

__all__ = ["ConfigError", "ControllerTable", "CostOptions", "MonteCarlo", "PathTable", "RobotTable",
           "ScenarioTable", "Where", "deprecated", "known_keys", "respelled", "toml_spelling", "toml_value"]


class ConfigError(ValueError):
    """A configuration file (or table) that cannot be used; the message names the file, table and key."""


def deprecated(message: str, removed_in: str, *, stacklevel: int = 2) -> None:
    """Warn that an old spelling or API goes away in fpid ``removed_in``.

    ``message`` says what is old and what replaces it, and holds ``{removed_in}`` where the release is named, so
    that no deprecation can be issued without the version that ends it (``stacklevel`` counts from the caller).
    """
    if "{removed_in}" not in message:
        raise ValueError(f"a deprecation message must name its release with {{removed_in}}: {message!r}")
    warnings.warn(message.replace("{removed_in}", removed_in), DeprecationWarning, stacklevel=stacklevel + 1)


def toml_value(value: Any) -> str:
    """``value`` spelled as TOML writes it (``true``, ``"text"``, ``[1.0, 2]``), for messages."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a JSON string is a TOML basic string (same escapes)
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    if value is None:
        return "(unset)"
    return str(value)  # dates and times: TOML writes them as ISO 8601, as str() does


def _leaves(value: Any) -> list[Any]:
    """``value`` and, for a list or table, everything inside it."""
    if isinstance(value, Mapping):
        return [value, *(x for v in value.values() for x in _leaves(v))]
    if isinstance(value, list):
        return [value, *(x for v in value for x in _leaves(v))]
    return [value]


def toml_spelling(message: str, values: Any) -> str:
    """An API message about ``values`` with their Python spelling replaced by TOML's."""
    for v in sorted(_leaves(values), key=lambda v: -len(repr(v))):
        if isinstance(v, (str, list, Mapping, float)) and repr(v) != toml_value(v):
            message = message.replace(repr(v), toml_value(v))
    message = re.sub(r"\bTrue\b", "true", re.sub(r"\bFalse\b", "false", message))
    return re.sub(r"\bor None\b", "or left out", message)


def hint(key: str, known: Sequence[str]) -> str:
    """`` (did you mean 'x'?)`` with the known key closest to ``key``, or the list of known ones."""
    close = difflib.get_close_matches(str(key), list(known), n=1)
    return f" (did you mean '{close[0]}'?)" if close else f" (expected one of {', '.join(known)})"


@dataclass(frozen=True)
class Where:
    """A place in a configuration: the file (or a label such as ``<config>``) and the TOML table.

    ``table`` is the table as its header spells it (``robot``, ``monte_carlo.perturb``, ``scenario[0]``), None
    for the top level. Messages read ``file: [table] key: message``.
    """

    source: str
    table: str | None = None

    @classmethod
    def split(cls, source: str, at: str, tables: Sequence[str]) -> tuple[Where, str | None]:
        """The table and the key of a dotted location ``at`` (``monte_carlo.perturb.slip.uniform``,
        ``robot[0].name``) in a file whose tables are ``tables``: the longest table ``at`` starts with (an entry
        of an array of tables with its index), the rest as the key (None: the table itself)."""
        for table in sorted(tables, key=len, reverse=True):
            if at == table or at.startswith(table + "."):
                return cls(source, table), at[len(table) + 1:] or None
            if at.startswith(table + "["):
                end = at.index("]") + 1
                return cls(source, at[:end]), at[end + 1:] or None
        return cls(source), at or None

    def sub(self, table: str) -> Where:
        """The table ``table`` inside this one."""
        return Where(self.source, table if self.table is None else f"{self.table}.{table}")

    def text(self, key: str | None = None) -> str:
        return f"{self.source}: " + (f"[{self.table}] " if self.table else "") + (f"{key}: " if key else "")

    def error(self, key: str | None, message: str, known: Sequence[str] | None = None,
              near: str | None = None) -> ConfigError:
        """A :class:`ConfigError` at ``key`` of this table (None: the table itself), with the name of ``known``
        closest to ``near`` (an unknown name given as a value), or to ``key`` itself (its last part: ``paths[0].x``
        is matched as ``x``)."""
        near = key.rsplit(".", 1)[-1] if near is None and key is not None else near
        return ConfigError(self.text(key) + message + (hint(near, known) if near is not None and known else ""))

    def fail(self, key: str | None, message: str, known: Sequence[str] | None = None,
             near: str | None = None) -> NoReturn:
        raise self.error(key, message, known, near)

    def wrap(self, key: str | None, exc: BaseException) -> ConfigError:
        """The API's own refusal ``exc`` of the value at ``key``, located."""
        return self.error(key, str(exc))


def known_keys(where: Where, table: Any, keys: Sequence[str], what: str = "") -> Mapping[str, Any]:
    """``table`` if it is a TOML table whose keys are all in ``keys``; else a :class:`ConfigError` naming the first
    unknown key and the closest known one (``what``: whose keys these are, e.g. ``for path = "star"``)."""
    if not isinstance(table, Mapping):
        where.fail(None, f"must be a table, got {toml_value(table)}")
    for key in table:
        if key not in keys:
            where.fail(key, "unknown key" + (f" {what}" if what else ""), keys)
    return table


def choice(where: Where, key: str, value: Any, known: Sequence[str], what: str) -> str:
    """``value`` if it names one of ``known`` (a registry's names); else ``unknown <what> "x" (did you mean ...)``."""
    if not isinstance(value, str) or value not in known:
        where.fail(key, f"unknown {what} {toml_value(value)}", known, near=str(value))
    return value


def _plain(v: Any) -> Any:
    # TOML arrays are lists; a table is frozen and hashable, so they become tuples.
    return tuple(_plain(x) for x in v) if isinstance(v, list) else v


def _options(table: Mapping[str, Any], skip: Sequence[str]) -> tuple[tuple[str, Any], ...]:
    return tuple((k, _plain(v)) for k, v in table.items() if k not in skip)


@dataclass(frozen=True)
class PathTable:
    """A reference path: its kind (a name of ``trajectories.PATH_KINDS``) and its builder's keywords.

    Written ``path = "circle"`` plus keywords in a configuration's ``[reference]``, and as ``"circle"`` or
    ``{ path = "circle", radius = 1.0 }`` in a study's ``axes.paths``.
    """

    KEY: ClassVar[str] = "path"
    path: str
    options: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def from_toml(cls, table: Any, where: Where, kinds: Sequence[str], default: str | None = None,
                  key: str | None = None) -> PathTable:
        """The path of ``table`` (a name alone, or a table with ``path``); ``kinds``: the registered path kinds.

        ``key``: where ``table`` sits inside ``where`` (a study's ``paths[0]``), None when it is the table itself.
        """
        if isinstance(table, str):
            table = {cls.KEY: table}
        if not isinstance(table, Mapping) or (default is None and cls.KEY not in table):
            where.fail(key, f"must be a path name or a table with `{cls.KEY}`, got {toml_value(table)}")
        name = choice(where, cls.KEY if key is None else f"{key}.{cls.KEY}", table.get(cls.KEY, default), kinds, "path")
        return cls(name, _options(table, (cls.KEY,)))


def respelled(table: Mapping[str, Any], where: Where, renamed: Mapping[str, tuple[str, str]], *,
              warn: bool = True) -> dict[str, Any]:
    """``table`` with each old key spelling of ``renamed`` (old -> (new, the release that stops reading it))
    renamed to the current one, warning once per old key (``warn=False``: a file fpid wrote itself, right when
    it was written); both spellings at once are refused."""
    out = dict(table)
    for old, (new, removed_in) in renamed.items():
        if old not in out:
            continue
        if new in out:
            where.fail(old, f"{old} is the old spelling of {new}, which is set too: keep {new} only")
        if warn:
            value = toml_value(out[old])
            deprecated(f"{where.text()}{old} = {value} is now {new} = {value}; the old spelling will be refused "
                       "in fpid {removed_in}", removed_in, stacklevel=5)
        out = {(new if k == old else k): v for k, v in out.items()}
    return out


@dataclass(frozen=True)
class RobotTable:
    """A robot: its plant (a name of ``plant.PLANT_MODELS``; ``"kinematic"`` unless given) and its keywords
    (``Robot``'s, or ``MujocoRobot``'s).

    The plant is ``plant = "mujoco"``, as a study's ``axes.plants`` names it; fpid 0.2's ``[robot] model`` is
    still read, with a DeprecationWarning naming the file and the release that stops reading it.
    """

    KEY: ClassVar[str] = "plant"
    #: Old spellings of the table's keys: old -> (new, the release that stops reading it).
    RENAMED: ClassVar[Mapping[str, tuple[str, str]]] = {"model": ("plant", "0.4")}
    plant: str = "kinematic"
    options: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def spelled(cls, table: Mapping[str, Any], where: Where, *, warn: bool = True) -> dict[str, Any]:
        """``table`` with an old key spelling (``model``) renamed to the current one, warning once."""
        return respelled(table, where, cls.RENAMED, warn=warn)

    @classmethod
    def from_toml(cls, table: Any, where: Where, models: Sequence[str], *, warn: bool = True) -> RobotTable:
        if not isinstance(table, Mapping):
            where.fail(None, f"must be a table of Robot keywords, got {toml_value(table)}")
        table = cls.spelled(table, where, warn=warn)
        plant = choice(where, cls.KEY, table.get(cls.KEY, "kinematic"), models, "plant")
        return cls(plant, _options(table, (cls.KEY,)))


@dataclass(frozen=True)
class ControllerTable:
    """A controller: its kind (a name of ``control.KINDS``) and the rest of its table, as given.

    The kind is ``kind = "pid"``, as in the paper's ``experiments.toml``; fpid 0.2's ``type = "pid"`` is still
    read, with a DeprecationWarning naming the file and the release that stops reading it.
    """

    KEY: ClassVar[str] = "kind"
    #: Old spellings of the table's keys: old -> (new, the release that stops reading it).
    RENAMED: ClassVar[Mapping[str, tuple[str, str]]] = {"type": ("kind", "0.4")}
    kind: str = "fuzzy_pid"
    options: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def spelled(cls, table: Mapping[str, Any], where: Where, *, warn: bool = True) -> dict[str, Any]:
        """``table`` with an old key spelling (``type``) renamed to the current one, warning once."""
        return respelled(table, where, cls.RENAMED, warn=warn)

    @classmethod
    def from_toml(cls, table: Any, where: Where, kinds: Sequence[str], *, warn: bool = True) -> ControllerTable:
        if not isinstance(table, Mapping):
            where.fail(None, f"must be a table, got {toml_value(table)}")
        table = cls.spelled(table, where, warn=warn)
        kind = choice(where, cls.KEY, table.get(cls.KEY, "fuzzy_pid"), kinds, "controller")
        return cls(kind, _options(table, (cls.KEY,)))


@dataclass(frozen=True)
class ScenarioTable:
    """One more case a cost scores: a start (a pose or a preset name), a disturbance kind and a weight, each
    None when not given (the nominal case's start, no disturbance, weight 1)."""

    KEYS: ClassVar[tuple[str, ...]] = ("start", "disturbance", "weight")
    start: Any = None
    disturbance: Any = None
    weight: Any = None

    @classmethod
    def from_toml(cls, table: Any, where: Where) -> ScenarioTable:
        return cls(**{k: _plain(v) for k, v in known_keys(where, table, cls.KEYS).items()})


@dataclass(frozen=True)
class CostOptions:
    """The keywords of the cost a search minimises (:class:`~fpid_core.PopulationCost`, ``tune()``, a
    ``Recipe``), written once: every file kind's cost table takes its keys from :data:`KEYS`.

    A field is None when not given (the recipe's value then holds). ``weights`` is the cell weights (w_x, w_y,
    w_theta); ``cell_scale`` and ``smoothness`` are per scenario in a staged run, the others the same for every
    scenario of a run (:data:`PER_RUN`).
    """

    KEYS: ClassVar[tuple[str, ...]] = ("window", "weights", "cell_scale", "smoothness", "effort", "divergence_cost",
                                       "runaway_bound", "lost_cost")
    #: The options every scenario of a run shares (the keywords a cost part takes alike).
    PER_RUN: ClassVar[tuple[str, ...]] = ("window", "effort", "divergence_cost", "runaway_bound", "lost_cost")
    window: Any = None
    weights: Any = None
    cell_scale: Any = None
    smoothness: Any = None
    effort: Any = None
    divergence_cost: Any = None
    runaway_bound: Any = None
    lost_cost: Any = None

    @classmethod
    def from_toml(cls, table: Any, where: Where, keys: Sequence[str] = KEYS,
                  extra: Sequence[str] = ()) -> tuple[CostOptions, dict[str, Any]]:
        """The cost options of ``table`` (of those in ``keys``) and its ``extra`` keys (what only this file kind's
        cost table has, such as a paper setting's ``scenarios``), unknown keys refused."""
        given = known_keys(where, table, [*keys, *extra])
        return (cls(**{k: _plain(v) for k, v in given.items() if k in cls.KEYS and k not in extra}),
                {k: v for k, v in given.items() if k in extra})

    @classmethod
    def of(cls, obj: Any) -> CostOptions:
        """The cost options of an object that has them as attributes (a ``Recipe``, a ``PopulationCost``)."""
        return cls(**{k: getattr(obj, k) for k in cls.KEYS if hasattr(obj, k)})

    def given(self, keys: Sequence[str] = KEYS) -> dict[str, Any]:
        """The options of ``keys`` that are set (a file's: what it states), as keywords."""
        return {k: getattr(self, k) for k in keys if getattr(self, k) is not None}

    def keywords(self, keys: Sequence[str] = PER_RUN) -> dict[str, Any]:
        """The options of ``keys``, set or not (``lost_cost = None``: a lost path costs what any path does)."""
        return {k: getattr(self, k) for k in keys}


@dataclass(frozen=True)
class MonteCarlo:
    """A Monte Carlo block: ``n`` perturbed evaluations of each controller drawn from ``seed``, ``batch`` per task,
    and ``perturb``, one distribution table per perturbation name (checked by the study)."""

    KEYS: ClassVar[tuple[str, ...]] = ("n", "seed", "batch", "perturb")
    n: int = 0
    seed: int = 0
    batch: int = 200
    perturb: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    @classmethod
    def from_toml(cls, table: Any, where: Where, perturbations: Sequence[str]) -> MonteCarlo:
        mc = known_keys(where, table, cls.KEYS)
        defaults = cls()
        values = {k: integer(where, k, mc.get(k, getattr(defaults, k)), minimum)
                  for k, minimum in (("n", 0), ("seed", 0), ("batch", 1))}
        perturb = known_keys(where.sub("perturb"), mc.get("perturb", {}), perturbations)
        return cls(**values, perturb=dict(perturb))


def integer(where: Where, key: str, value: Any, minimum: int) -> int:
    """A TOML integer ``>= minimum`` at ``key`` (a bool or a float is refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        where.fail(key, f"must be an integer, got {toml_value(value)}")
    if value < minimum:
        where.fail(key, f"must be >= {minimum}, got {toml_value(value)}")
    return int(value)
