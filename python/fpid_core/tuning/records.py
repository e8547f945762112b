"""What a tuning run depended on, as JSON-ready records, and back: controller, robot and scenarios.

A record is what :attr:`TuneResult.settings <fpid_core.tuning.TuneResult.settings>` stores: a controller
by its structure (kind, error frame, feed-forward, its FIS as ``.fis`` text; :func:`record_kind` reads the kind), the robot by its fields, a
scenario by its reference arrays, start pose, disturbance and weight. :func:`build_controller` is the one
place a controller is made from such a description, for :func:`~fpid_core.tuning.tune` and for the
paper's experiments alike.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from .. import _names
from ..control import KINDS, Controller, kind_for, kind_of
from ..control.base import LOOP_DEFAULTS, checked_error_frame, checked_loop_options
from ..fuzzy import FIS, Type2FIS, dumps_fis, loads_fis
from ..plant.robot import Robot
from ..rollout.simulate import Scenario, as_scenarios
from .options import choice, flag
from .settings import CONTROLLERS

class _GainNames(Mapping[str, tuple[str, ...]]):
    """Each registered kind's gain names, read when used."""

    def __getitem__(self, name: str) -> tuple[str, ...]:
        return KINDS[name].gain_names

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(KINDS))

    def __len__(self) -> int:
        return len(KINDS)


#: The gain names of each controller, in the order of its gain vector.
GAIN_NAMES: Mapping[str, tuple[str, ...]] = _GainNames()
#: The columns of a reference record.
COLUMNS = ("t", "x", "y", "theta", "v", "omega")


# -- controllers -----------------------------------------------------------------------------------------------


def fis_record(fis: FIS | Type2FIS) -> dict:
    return {"text": dumps_fis(fis), "clamp_inputs": fis.clamp_inputs, "no_fire_value": fis.no_fire_value}


def fis_from_record(rec: dict) -> FIS | Type2FIS:
    return loads_fis(rec["text"], clamp_inputs=rec["clamp_inputs"], no_fire_value=rec["no_fire_value"])


def _systems(fis: Any) -> list[FIS | Type2FIS] | None:
    # A FIS, a Type2FIS or a sequence of them, as a list; None for anything else.
    if isinstance(fis, (FIS, Type2FIS)):
        return [fis]
    if isinstance(fis, Sequence) and not isinstance(fis, str) and all(isinstance(s, (FIS, Type2FIS)) for s in fis):
        return list(fis)
    return None


def _fis_records(fis: Any) -> list[dict]:
    systems = _systems(fis)
    if systems is None:
        raise TypeError(f"fis must be a FIS or Type2FIS, or a sequence of 6 of them, got {type(fis).__name__}")
    return [fis_record(s) for s in systems]


def _fis_of(records: list[dict]) -> Any:
    # One system for all blocks, or one per block, as the controller takes them.
    systems = [fis_from_record(r) for r in records]
    return systems[0] if len(systems) == 1 else systems


# A structure key whose value a record holds in another form than the controller: (to record, from record).
_ENCODED = {"fis": (_fis_records, _fis_of)}


def _encoded(structure: Mapping[str, Any]) -> dict:
    return {k: _ENCODED[k][0](v) if k in _ENCODED else v for k, v in structure.items()}


def _decoded(record: Mapping[str, Any]) -> dict:
    return {k: _ENCODED[k][1](v) if k in _ENCODED and v is not None else v for k, v in record.items()}


#: The key of a controller record that names its kind, as ``[controller] kind`` and the paper's ``controllers``
#: name it; records of fpid 0.2 and before call it ``name`` (:func:`record_kind` reads both).
KIND_KEY = "kind"


def record_kind(record: Mapping[str, Any]) -> str:
    """The kind of a controller record: its ``kind``, or in a record of fpid 0.2 and before its ``name``.

    The old spelling is read without a warning: it sits inside checksummed files (saved results, study rows)
    that were right when written, and a reader can do nothing about it but tune again.
    """
    return record[KIND_KEY] if KIND_KEY in record else record["name"]


def controller_settings(controller: Any, options: dict) -> dict:
    """The record of the controller ``tune`` was asked for: a name with structure options, or an object.

    ``options``: ``error_frame``, ``feedforward``, ``anti_windup``, ``tracking_time``, ``lateral_gain``, ``kanayama_base``,
    ``fis``, ``samples``, ``sampling`` (None: not given). A kind takes the options its registered structure names
    (:data:`fpid_core.control.KINDS`).
    """
    given = {k: v for k, v in options.items() if v is not None}
    if isinstance(controller, Controller):
        if given:
            raise ValueError(
                f"{', '.join(sorted(given))} cannot be combined with a controller object; set them on the object"
            )
        kind = kind_for(controller)
        if kind is None:
            classes = [k.cls.__name__ for k in KINDS.values()]
            raise TypeError(f"controller must be one of {CONTROLLERS} or a {', '.join(classes[:-1])} or "
                            f"{classes[-1]}, got {type(controller).__name__}")
        return {KIND_KEY: kind.name, **_encoded(kind.structure_of(controller))}
    name = choice("controller", controller, CONTROLLERS)
    kind = kind_of(name)
    extra = sorted(set(given) - set(kind.structure))
    if extra:
        takes = f"{', '.join(kind.structure)} only" if kind.structure else "no options"
        raise ValueError(f"controller {name!r} takes {takes}; got {', '.join(extra)}")
    out: dict[str, Any] = {KIND_KEY: name}
    if not kind.structure:
        return out
    out.update(error_frame=checked_error_frame(given.get("error_frame", "robot")),
               feedforward=flag("feedforward", given.get("feedforward", False)),
               **checked_loop_options(*(given.get(k, d) for k, d in LOOP_DEFAULTS.items())))
    if "fis" in kind.structure:
        fis = given.get("fis")
        if fis is None:
            from ..fuzzy import paper_flc

            fis = paper_flc()
        out["fis"] = _fis_records(fis)
        out["samples"] = given.get("samples", 101)
        out["sampling"] = given.get("sampling", "linspace")
    return out


def build_controller(spec: Mapping[str, Any], gains: Any = None) -> Controller:
    """The controller ``spec`` describes, with ``gains`` (default zeros; for Kanayama its textbook gains).

    Parameters
    ----------
    spec : mapping
        A controller record (``result.settings["controller"]``: ``kind`` (``name`` in a record of fpid 0.2),
        ``error_frame``, ``feedforward``, ``anti_windup``, ``tracking_time``, ``lateral_gain``, for "fuzzy_pid"
        ``fis`` records, ``samples``, ``sampling``) or a ``controllers`` entry of the paper's experiments.
        Missing entries take the controller's defaults: robot frame, no feed-forward, no anti-windup, no
        lateral coupling, the paper FLC, 101 linspace samples.
    gains : array_like, optional
    """
    kind = kind_of(record_kind(spec))
    structure = {k: v for k, v in _decoded({k: spec[k] for k in kind.structure if k in spec}).items() if v is not None}
    if "feedforward" in structure:  # a record may spell it 0 or 1
        structure["feedforward"] = bool(structure["feedforward"])
    return kind.build(gains, **structure)


def controller_options(record: Mapping[str, Any]) -> dict:
    """``tune``'s keyword arguments that make the controller of a record again (``controller`` included)."""
    c = {k: v for k, v in record.items() if k not in (KIND_KEY, "name")}
    return {"controller": record_kind(record), **_decoded(c)}


# -- robot and scenarios -----------------------------------------------------------------------------------------


def robot_record(robot: Robot) -> dict:
    return {f.name: getattr(robot, f.name) for f in dataclasses.fields(robot)}


def robot_from_record(rec: dict) -> Robot:
    # A record fpid 0.1 wrote spells the wheel sign and integration the old way: it was right then.
    rec = {k: _names.current(k, v, warn=False) if k in ("wheel_sign", "integration") else v for k, v in rec.items()}
    return Robot(**rec)


def scenario_records(reference: Any, initial_pose: Any, disturbance: Any) -> list[dict]:
    """The records of ``tune``'s ``reference`` argument (one or several scenarios)."""
    out = []
    for s in as_scenarios(reference, initial_pose, disturbance):
        ref, pose, dist, weight = s.sampled()
        name = getattr(s.reference, "name", None)
        out.append(
            {
                "name": name if isinstance(name, str) else None,
                "reference": {c: ref[:, k] for k, c in enumerate(COLUMNS)},
                "initial_pose": pose,
                "disturbance": dist,
                "weight": weight,
                "robot": None if s.robot is None else robot_record(s.robot),
            }
        )
    return out


def _columns(record: dict) -> list[np.ndarray]:
    return [np.asarray(record["reference"][c], dtype=float) for c in COLUMNS]


def reference_array(record: dict) -> np.ndarray:
    """A scenario record's reference as the ``(N, 6)`` array ``t, x, y, theta, v, omega``."""
    return np.column_stack(_columns(record))


def _scenario_robot(record: dict) -> Robot | None:
    # A record written before scenarios could have a robot of their own runs on the run's robot.
    rec = record.get("robot")
    return None if rec is None else robot_from_record(rec)


def core_scenario(record: dict) -> Scenario:
    """The scenario of a record, on the reference array (what the cost of a run is built on)."""
    return Scenario(reference_array(record), record["initial_pose"], record["disturbance"], record["weight"],
                    _scenario_robot(record))


def scenarios_from_records(records: list) -> list[Scenario]:
    """The scenarios of stored records, each with a :class:`~fpid_core.Reference` (names kept)."""
    from ..trajectories import Reference

    out = []
    for r in records:
        ref = Reference(*_columns(r), initial_pose=r["initial_pose"], name=r["name"] or "reference")
        dist = None if r["disturbance"] is None else np.asarray(r["disturbance"], dtype=float)
        out.append(Scenario(ref, np.asarray(r["initial_pose"], dtype=float), dist, float(r["weight"]),
                            _scenario_robot(r)))
    return out


def offset_record(record: dict, offset: tuple[float, float], weight: float) -> dict:
    """The scenario with its start shifted ``offset = (lateral, heading)`` to the left of the path's first
    pose (its normal) and turned: a start off the path, its weight scaled by ``weight``."""
    x, y, th = (float(v) for v in record["initial_pose"])
    lateral, heading = offset
    out = dict(record)
    out["initial_pose"] = np.array([x - lateral * math.sin(th), y + lateral * math.cos(th), th + heading])
    out["name"] = f"{record['name'] or 'reference'} (offset start)"
    out["weight"] = float(record["weight"]) * weight
    return out
