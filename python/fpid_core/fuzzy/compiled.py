"""The compiled form of a fuzzy system, for the stages after this one (control, rollout, tuning).

The C++ engines are private to the package: users evaluate a :class:`~fpid_core.FIS` through its methods. The
later stages need the engine itself (a controller runs it, a population cost changes its parameters in place),
and these functions are the one named way they reach it across the stage boundary (docs/architecture.md,
"Crossings between stages"); ``tests/test_layout.py`` refuses the private attributes used directly elsewhere.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .. import _core
from .fis import FIS
from .tunable import Tunable
from .type2 import Type2FIS

if TYPE_CHECKING:  # tree.py imports this module
    from .tree import FISTree


def engine_of(system: FIS | Type2FIS | FISTree, samples: int = 101, sampling: str = "linspace") -> Any:
    """The system's cached engine for this output sampling (a ``FuzzyEngine``, a ``Type2Engine``, or a tree's
    ``FisTree``); ValueError names the part at fault of a system that cannot be evaluated."""
    return system._engine(samples, sampling)


def tree_with_engines(tree: FISTree, engines: list[Any]) -> _core.FisTree:
    """The core tree of ``tree``'s wiring over the given member engines (one per member, in member order), which
    it shares: a fit changes them in place and evaluates the tree."""
    return _core.FisTree([(m.name, e) for m, e in zip(tree.members, engines)], list(tree.wires),
                         list(tree.output_ports))


def own_engine(fis: FIS, samples: int, sampling: str) -> _core.FuzzyEngine:
    """An engine of its own (not the cached one), for a caller that changes its parameters in place (a fit)."""
    return fis._new_engine(samples, sampling)


def parameter_map_of(tunable: Tunable, fis: FIS | None = None) -> _core.ParameterMap:
    """What a search vector of ``tunable`` sets in ``fis`` (default the tunable's own system), in the core's form;
    ValueError when ``fis`` has another structure than the tunable was made for."""
    return tunable._parameter_map(fis)
