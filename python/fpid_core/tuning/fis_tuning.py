"""Tuning a FuzzyPID's fuzzy system with its gains: what is tuned, the default search space, the record.

``tune(..., tune=("gains", "mf"))`` searches the gains and the controller's fuzzy system together: each
candidate row is the gains followed by a :class:`~fpid_core.fuzzy.Tunable`'s coordinates, and each
candidate's FLC is changed in place in C++ (:class:`~fpid_core.PopulationCost` with ``tunable``).

- ``"mf"``: every membership function's parameters; by default a variable of Gaussian sets is searched
  symmetric about the middle of its range with one sigma (:meth:`~fpid_core.fuzzy.Tunable.symmetric`), the
  paper FLC's shape, so its 21 sets are 12 coordinates;
- ``"rules"``: every rule's consequent (searched as a real, rounded to a term).

A result stores the tuned system as its controller's FIS, so everything that reads a result (simulation,
plots, export to C, studies) runs the tuned controller; ``settings["fis_tuning"]`` keeps what was tuned, the
search space, the coordinates found and the starting system, which :meth:`TuneResult.rerun` starts from.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Sequence
from typing import Any

from ..control import FuzzyPID
from ..fuzzy import FIS
from ..fuzzy.compiled import parameter_map_of
from ..fuzzy.type2 import refuse_type2
from ..fuzzy.tunable import Tunable, tunable as _tunable
from .records import fis_record

#: What ``tune`` may tune: the gains, and the fuzzy system's sets and rules.
WHAT = ("gains", "mf", "rules")


def what_to_tune(value: Any) -> tuple[str, ...]:
    """``tune=`` checked: a subset of :data:`WHAT` holding ``"gains"``, in :data:`WHAT`'s order."""
    items = (value,) if isinstance(value, str) else value
    if not isinstance(items, Sequence) or not all(isinstance(v, str) for v in items) or not items:
        raise TypeError(f"tune must be a sequence of names from {WHAT}, got {value!r}")
    unknown = [v for v in items if v not in WHAT]
    if unknown:
        raise ValueError(f"tune: unknown {unknown[0]!r}; choose from {', '.join(map(repr, WHAT))}")
    if "gains" not in items:
        raise ValueError(f"tune must include 'gains' (the fuzzy system is tuned with the gains), got {tuple(items)}")
    return tuple(w for w in WHAT if w in items)


def default_tunable(what: tuple[str, ...], fis: FIS) -> Tunable:
    """The search space of ``what`` on ``fis`` (see the module notes)."""
    t = _tunable(fis)
    if "mf" in what:
        for kind, variables in (("input", fis.inputs), ("output", fis.outputs)):
            for var in variables:
                if var.mfs and all(mf.type == "gaussmf" for mf in var.mfs):
                    t.symmetric(kind, var.name)
    else:
        t.fix("input.", "output.")
    if "rules" in what:
        t.free(*[f"rule.{r}.consequent." for r in range(len(fis.rules))])
    return t


def flc_tunable(what: tuple[str, ...], given: Tunable | None, controller: Any) -> tuple[Tunable, FIS] | None:
    """The Tunable a run searches and the controller's system it starts from (None: gains only), checked
    against the controller it tunes."""
    if what == ("gains",):
        if given is not None:
            raise ValueError("tunable is given but tune=('gains',) tunes no fuzzy system; add 'mf' or 'rules'")
        return None
    if isinstance(controller, FuzzyPID):
        refuse_type2(controller.fis, f"tune={what} (searching the fuzzy system)")
    fis = controller.fis if isinstance(controller, FuzzyPID) else None
    if not isinstance(fis, FIS):
        raise ValueError(f"tune={what} needs the fuzzy_pid controller with one fuzzy system shared by its blocks")
    if given is not None and not isinstance(given, Tunable):
        raise TypeError(f"tunable must be a Tunable (fpid_core.fuzzy.tunable), got {type(given).__name__}")
    t = default_tunable(what, fis) if given is None else given
    if not t.names:
        raise ValueError(f"tune={what}: the tunable frees no parameter of the fuzzy system")
    parameter_map_of(t, fis)  # refuses a Tunable made for another structure
    t.bounds()  # refuses bad bounds, naming the parameter
    return t, fis


def record(what: tuple[str, ...], t: Tunable, start: FIS) -> dict:
    """What a run's settings keep of its fuzzy-system search (``x`` is added when it ends)."""
    return {"what": list(what), "tunable": t.to_record(), "start": fis_record(start)}


def with_tuned_fis(result: Any, t: Tunable, start: FIS) -> Any:
    """The result of a joint run as a gains result on the tuned system: ``x`` the gains (``bounds`` their box),
    the controller's FIS the tuned one, ``settings["fis_tuning"]["x"]`` the system's coordinates."""
    n = len(result.settings["gain_names"])
    gains, z = result.x[:n], result.x[n:]
    settings = copy.deepcopy(result.settings)
    settings["bounds"] = settings["bounds"][:n]  # the gains' box; the system's is in its tunable record
    settings["controller"]["fis"] = [fis_record(t.apply(z, start))]
    settings["fis_tuning"]["x"] = [float(v) for v in z]
    return dataclasses.replace(result, x=gains, settings=settings)
