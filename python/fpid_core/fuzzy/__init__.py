"""Fuzzy inference systems: build, evaluate, inspect, exchange them as MATLAB ``.fis``, fuzzylite ``.fll`` and
IEC 61131-7 ``.fcl`` files (:func:`read_system` / :func:`write_system` choose by extension), and say which of
their numbers a search may change (:func:`tunable`; :func:`fpid_core.fit` fits a system to data). A
:class:`FISTree` wires systems output-to-input (MATLAB's ``fistree``), read and written as ``.fistree`` files
(:func:`read_fistree` / :func:`write_fistree`)."""

from .fis import FIS, MembershipFunction, Negation, Operator, Proposition, Rule, Trace, Variable
from .fcl import FclParseError, dumps_fcl, loads_fcl, read_fcl, write_fcl
from .fis_io import FisParseError, dumps_fis, loads_fis, read_fis, write_fis
from .fll import FllParseError, dumps_fll, loads_fll, read_fll, write_fll
from .formats import read_system, with_defuzz, write_system
from .presets import paper_flc
from .tunable import Tunable, TunableParameter, tunable
from .tree import FISTree
from .tree_io import FisTreeParseError, dumps_fistree, loads_fistree, read_fistree, write_fistree
from .type2 import LowerMF, Type2FIS, Type2Trace

__all__ = [
    "FIS",
    "FISTree",
    "FclParseError",
    "FisParseError",
    "FisTreeParseError",
    "FllParseError",
    "LowerMF",
    "MembershipFunction",
    "Negation",
    "Operator",
    "Proposition",
    "Rule",
    "Trace",
    "Tunable",
    "TunableParameter",
    "Type2FIS",
    "Type2Trace",
    "Variable",
    "dumps_fcl",
    "dumps_fis",
    "dumps_fistree",
    "dumps_fll",
    "loads_fcl",
    "loads_fis",
    "loads_fistree",
    "loads_fll",
    "paper_flc",
    "read_fcl",
    "read_fis",
    "read_fistree",
    "read_fll",
    "read_system",
    "tunable",
    "with_defuzz",
    "write_fcl",
    "write_fis",
    "write_fistree",
    "write_fll",
    "write_system",
]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
