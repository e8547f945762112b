"""What a tuning run depended on, as JSON-ready records, and back: controller, robot and scenarios.

A record is what :attr:`TuneResult.settings <fpid_core.tuning.TuneResult.settings>` stores: a controller
by its structure (name, error frame, feed-forward, its FIS as ``.fis`` text), the robot by its fields, a
scenario by its reference arrays, start pose, disturbance and weight. :func:`build_controller` is the one
place a controller is made from such a description, for :func:`~fpid_core.tuning.tune` and for the
paper's experiments alike.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .. import _names
from ..control import KINDS, PID, Controller, FuzzyPID, Kanayama
from ..control.base import LOOP_DEFAULTS, checked_error_frame, checked_loop_options
from ..fuzzy import FIS, Type2FIS, dumps_fis, loads_fis
from ..plant.robot import Robot
from ..rollout.simulate import Scenario, as_scenarios
from .options import choice, flag
from .settings import CONTROLLERS

#: The gain names of each controller, in the order of its gain vector.
GAIN_NAMES = {name: kind.gain_names for name, kind in KINDS.items()}
#: The columns of a reference record.
COLUMNS = ("t", "x", "y", "theta", "v", "omega")


# -- controllers -----------------------------------------------------------------------------------------------


def fis_record(fis: FIS) -> dict:
    return {"text": dumps_fis(fis), "clamp_inputs": fis.clamp_inputs, "no_fire_value": fis.no_fire_value}


def fis_from_record(rec: dict) -> FIS:
    return loads_fis(rec["text"], clamp_inputs=rec["clamp_inputs"], no_fire_value=rec["no_fire_value"])


def controller_settings(controller: Any, options: dict) -> dict:
    """The record of the controller ``tune`` was asked for: a name with structure options, or an object.

    ``options``: ``error_frame``, ``feedforward``, ``anti_windup``, ``tracking_time``, ``lateral_gain``, ``kanayama_base``,
    ``fis``, ``samples``, ``sampling`` (None: not given).
    """
    given = {k: v for k, v in options.items() if v is not None}
    if isinstance(controller, Controller):
        if given:
            raise ValueError(
                f"{', '.join(sorted(given))} cannot be combined with a controller object; set them on the object"
            )
        if isinstance(controller, FuzzyPID):
            fis = controller.fis
            systems = [fis] if isinstance(fis, (FIS, Type2FIS)) else list(fis)
            return {
                "name": "fuzzy_pid",
                **controller.structure,
                "fis": [fis_record(s) for s in systems],
                "samples": controller.samples,
                "sampling": controller.sampling,
            }
        if isinstance(controller, PID):
            return {"name": "pid", **controller.structure}
        if isinstance(controller, Kanayama):
            return {"name": "kanayama"}
        raise TypeError(
            f"controller must be one of {CONTROLLERS} or a FuzzyPID, PID or Kanayama, got {type(controller).__name__}"
        )
    name = choice("controller", controller, CONTROLLERS)
    if name == "kanayama":
        if given:
            raise ValueError(f"controller 'kanayama' takes no options; got {', '.join(sorted(given))}")
        return {"name": name}
    feedforward = flag("feedforward", given.get("feedforward", False))
    out = {"name": name, "error_frame": checked_error_frame(given.get("error_frame", "robot")), "feedforward": feedforward,
           **checked_loop_options(*(given.get(k, d) for k, d in LOOP_DEFAULTS.items()))}
    if name == "pid":
        extra = sorted(set(given) - {"error_frame", "feedforward", *LOOP_DEFAULTS})
        if extra:
            raise ValueError(f"controller 'pid' takes error_frame, feedforward, {', '.join(LOOP_DEFAULTS)} only; "
                             f"got {', '.join(extra)}")
        return out
    fis = given.get("fis")
    if fis is None:
        from ..fuzzy import paper_flc

        fis = paper_flc()
    systems = (
        [fis] if isinstance(fis, (FIS, Type2FIS)) else list(fis) if isinstance(fis, Sequence) and not isinstance(fis, str)
        else None
    )
    if systems is None or not all(isinstance(s, (FIS, Type2FIS)) for s in systems):
        raise TypeError(f"fis must be a FIS or Type2FIS, or a sequence of 6 of them, got {type(fis).__name__}")
    out["fis"] = [fis_record(s) for s in systems]
    out["samples"] = given.get("samples", 101)
    out["sampling"] = given.get("sampling", "linspace")
    return out


def build_controller(spec: Mapping[str, Any], gains: Any = None) -> Controller:
    """The controller ``spec`` describes, with ``gains`` (default zeros; for Kanayama its textbook gains).

    Parameters
    ----------
    spec : mapping
        A controller record (``result.settings["controller"]``: ``name``, ``error_frame``, ``feedforward``,
        ``anti_windup``, ``tracking_time``, ``lateral_gain``, for "fuzzy_pid" ``fis`` records, ``samples``,
        ``sampling``) or a ``controllers`` entry of the paper's experiments (``kind`` in place of ``name``).
        Missing entries take the controller's defaults: robot frame, no feed-forward, no anti-windup, no
        lateral coupling, the paper FLC, 101 linspace samples.
    gains : array_like, optional
    """
    name = spec["name"] if "name" in spec else spec["kind"]
    error_frame, feedforward = spec.get("error_frame", "robot"), bool(spec.get("feedforward", False))
    loop = {k: spec.get(k, d) for k, d in LOOP_DEFAULTS.items()}
    if name == "fuzzy_pid":
        systems = None if spec.get("fis") is None else [fis_from_record(r) for r in spec["fis"]]
        return FuzzyPID(
            np.zeros(24) if gains is None else gains,
            systems[0] if systems is not None and len(systems) == 1 else systems,
            error_frame,
            feedforward,
            samples=spec.get("samples", 101),
            sampling=spec.get("sampling", "linspace"),
            **loop,
        )
    if name == "pid":
        return PID(np.zeros(18) if gains is None else gains, error_frame, feedforward, **loop)
    if name == "kanayama":
        return Kanayama() if gains is None else Kanayama(*np.asarray(gains, dtype=float))
    raise ValueError(f"controller kind must be one of {', '.join(CONTROLLERS)}, got {name!r}")


def controller_options(record: Mapping[str, Any]) -> dict:
    """``tune``'s keyword arguments that make the controller of a record again (``controller`` included)."""
    c = dict(record)
    name = c.pop("name")
    if name == "kanayama":
        return {"controller": name}
    if name == "fuzzy_pid":
        systems = [fis_from_record(r) for r in c["fis"]]
        c["fis"] = systems[0] if len(systems) == 1 else systems
    return {"controller": name, **c}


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
