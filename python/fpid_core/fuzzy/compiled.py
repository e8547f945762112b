"""The compiled form of a fuzzy system, for the stages after this one (control, rollout, tuning).

The C++ engines are private to the package: users evaluate a :class:`~fpid_core.FIS` through its methods. The
later stages need the engine itself (a controller runs it, a population cost changes its parameters in place),
and these functions are the one named way they reach it across the stage boundary (docs/architecture.md,
"Crossings between stages"); ``tests/test_layout.py`` refuses the private attributes used directly elsewhere.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .. import _core
from .fis import FIS, outputs_read
from .tunable import Tunable
from .type2 import Type2FIS

if TYPE_CHECKING:  # tree.py imports this module
    from .tree import FISTree


def engine_of(system: FIS | Type2FIS | FISTree, samples: int = 101, sampling: str = "linspace") -> Any:
    """The system's cached engine for this output sampling (a ``FuzzyEngine``, a ``Type2Engine``, or a tree's
    ``FisTree``); ValueError names the part at fault of a system that cannot be evaluated, or a stateful one
    (a controller, a tree and a fit evaluate each row on its own)."""
    if not isinstance(system, FIS):
        return system._engine(samples, sampling)
    eng = system._engine(samples, sampling)
    if eng.stateful:  # this engine says so: no second one at the default sampling to ask
        refuse_stateful(system, "its engine")
    return eng


def refuse_stateful(fis: FIS, what: str) -> None:
    """ValueError naming the outputs that make ``fis`` stateful, which ``what`` cannot carry."""
    if fis.is_stateful:
        locked = [v.name for v in fis.outputs if v.lock_previous]
        reading = list(dict.fromkeys(o for o, _, _ in outputs_read(fis)))
        why = "; ".join(p for p in (f"lock_previous on {', '.join(repr(n) for n in locked)}" if locked else "",
                                    f"Functions reading outputs in {', '.join(repr(n) for n in reading)}"
                                    if reading else "") if p)
        raise ValueError(f"FIS '{fis.name}' is stateful ({why}): {what} evaluates each row on its own; "
                         "FIS.evaluate runs it as a sequence")


def tree_with_engines(tree: FISTree, engines: list[Any]) -> _core.FisTree:
    """The core tree of ``tree``'s wiring over the given member engines (one per member, in member order), which
    it shares: a fit changes them in place and evaluates the tree."""
    return _core.FisTree([(m.name, e) for m, e in zip(tree.members, engines)], list(tree.wires),
                         list(tree.output_ports))


def own_engine(fis: FIS, samples: int, sampling: str) -> _core.FuzzyEngine:
    """An engine of its own (not the cached one), for a caller that changes its parameters in place (a fit)."""
    eng = fis._new_engine(samples, sampling)
    if eng.stateful:
        refuse_stateful(fis, "a fit")
    return eng


def parameter_map_of(tunable: Tunable, fis: FIS | None = None) -> _core.ParameterMap:
    """What a search vector of ``tunable`` sets in ``fis`` (default the tunable's own system), in the core's form;
    ValueError when ``fis`` has another structure than the tunable was made for."""
    return tunable._parameter_map(fis)
