"""Fuzzy inference systems: build, evaluate, inspect, exchange them as MATLAB ``.fis`` files, and say which of
their numbers a search may change (:func:`tunable`; :func:`fpid_core.fit` fits a system to data)."""

from .fis import FIS, MembershipFunction, Rule, Trace, Variable
from .fis_io import FisParseError, dumps_fis, loads_fis, read_fis, write_fis
from .presets import paper_flc
from .tunable import Tunable, TunableParameter, tunable

__all__ = [
    "FIS",
    "FisParseError",
    "MembershipFunction",
    "Rule",
    "Trace",
    "Tunable",
    "TunableParameter",
    "Variable",
    "dumps_fis",
    "loads_fis",
    "paper_flc",
    "read_fis",
    "tunable",
    "write_fis",
]
