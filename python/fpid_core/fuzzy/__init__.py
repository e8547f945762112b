"""Fuzzy inference systems: build, evaluate, inspect, and exchange them as MATLAB ``.fis`` files."""

from .fis import FIS, MembershipFunction, Rule, Trace, Variable
from .fis_io import FisParseError, dumps_fis, loads_fis, read_fis, write_fis
from .presets import paper_flc

__all__ = [
    "FIS",
    "FisParseError",
    "MembershipFunction",
    "Rule",
    "Trace",
    "Variable",
    "dumps_fis",
    "loads_fis",
    "paper_flc",
    "read_fis",
    "write_fis",
]
