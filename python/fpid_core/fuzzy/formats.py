"""One entry point for the three fuzzy-system formats: MATLAB ``.fis``, fuzzylite's ``.fll`` and IEC 61131-7
``.fcl``, chosen by the file's extension or an explicit ``format``."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from .fcl import read_fcl, write_fcl
from .fis import DEFUZZ_COUNTERPART, DEFUZZ_MEANINGS, FIS, FUZZYLITE_DEFUZZ, WEIGHTED_DEFUZZ
from .fis_io import own_settings_refusal, read_fis, write_fis
from .type2 import Type2FIS
from .fll import read_fll, write_fll

__all__ = ["FORMATS", "dropped_settings", "format_of", "read_system", "with_defuzz", "write_system"]

FORMATS = ("fis", "fll", "fcl")
_READERS: dict[str, Callable[..., FIS | Type2FIS]] = {"fis": read_fis, "fll": read_fll, "fcl": read_fcl}
# The keyword options each reader takes (read_system passes them on; another format's option is refused by name).
_READER_OPTIONS = {"fis": ("clamp_inputs", "no_fire_value"), "fll": (),
                   "fcl": ("clamp_inputs", "block", "dialect", "values")}
# write_fll and write_fcl take a Type2FIS too, to refuse it by name.
_WRITERS: dict[str, Callable[[Any, Any], Path]] = {"fis": write_fis, "fll": write_fll, "fcl": write_fcl}


def format_of(path: str | os.PathLike, format: str | None = None) -> str:
    """``format`` when given (fis, fll or fcl, any letter case), else the extension of ``path``.

    Raises
    ------
    ValueError
        If ``format`` is not one of them, or it is None and the extension is none of them.
    """
    if format is not None:
        if not isinstance(format, str) or format.lower().lstrip(".") not in FORMATS:
            raise ValueError(f"format must be one of {', '.join(FORMATS)}; got {format!r}")
        return format.lower().lstrip(".")
    ext = Path(os.fspath(path)).suffix.lower().lstrip(".")
    if ext == "fistree":
        raise ValueError(f"{os.fspath(path)!r} is a FIS tree, not one system: read it with "
                         "fpid_core.fuzzy.read_fistree (docs/fis_trees.md)")
    if ext not in FORMATS:
        raise ValueError(f"cannot tell the format of {os.fspath(path)!r} from its extension {ext or '(none)'!r}; "
                         f"name it .fis, .fll or .fcl, or give the format explicitly ({', '.join(FORMATS)})")
    return ext


def read_system(path: str | os.PathLike, format: str | None = None, **options: Any) -> FIS | Type2FIS:
    """Read a fuzzy system from a ``.fis``, ``.fll`` or ``.fcl`` file (see :func:`format_of`): a :class:`FIS`,
    or a :class:`~fpid_core.fuzzy.Type2FIS` from a type-2 ``.fis``.

    ``options`` go to the format's reader: ``clamp_inputs`` and ``no_fire_value`` for ``.fis``
    (:func:`~fpid_core.fuzzy.read_fis`); ``clamp_inputs``, ``block``, ``dialect`` and ``values`` for FCL
    (:func:`~fpid_core.fuzzy.fcl.read_fcl`, e.g. ``dialect="jfuzzylogic"``); none for FLL.

    Raises
    ------
    FisParseError
        (or its FllParseError / FclParseError) naming the file and line, if the file is malformed.
    TypeError
        For an option the format's reader does not take, naming it and the format.
    """
    fmt = format_of(path, format)
    unknown = sorted(set(options) - set(_READER_OPTIONS[fmt]))
    if unknown:
        takes = ", ".join(_READER_OPTIONS[fmt]) or "none"
        raise TypeError(f"read_system: {', '.join(unknown)} is not an option of {fmt} files (they take: {takes})")
    return _READERS[fmt](path, **options)


def write_system(fis: FIS | Type2FIS, path: str | os.PathLike, format: str | None = None) -> Path:
    """Write ``fis`` atomically as ``.fis``, ``.fll`` or ``.fcl`` (see :func:`format_of`); returns the path.

    FLL is written with fuzzylite's default resolution (100 midpoint samples, see
    :func:`fpid_core.fuzzy.fll.dumps_fll`). What the format cannot hold is left out: :func:`dropped_settings`
    names it (``fpid convert`` says so on stderr); pass it to the reader again (e.g. ``clamp_inputs=True``).
    """
    return _WRITERS[format_of(path, format)](fis, path)


# What a format's files cannot hold of a system, and so what reading one back loses: format -> settings.
_UNHELD = {"fis": ("clamp_inputs", "no_fire_value", "lock_previous"), "fcl": ("clamp_inputs",), "fll": ()}


def dropped_settings(fis: Any, format: str) -> list[str]:
    """The settings of ``fis`` a file of ``format`` ("fis", "fll", "fcl") cannot hold, in words; empty when
    reading the file back gives the same system. A .fis has no field for the input clamp or a no-fire value,
    FCL none for the clamp; FLL holds both (``lock-range``, ``default``). fuzzylite's lock-previous outputs
    (:class:`~fpid_core.fuzzy.Variable` ``lock_previous``) are held by FLL and FCL, not by a .fis."""
    out = []
    if "clamp_inputs" in _UNHELD[format] and getattr(fis, "clamp_inputs", False):
        out.append("the input clamp (clamp_inputs=True: inputs outside their ranges are clipped to them)")
    if "no_fire_value" in _UNHELD[format] and getattr(fis, "no_fire_value", None) is not None:
        out.append(f"the no-fire value ({fis.no_fire_value!r}, the output when no rule fires)")
    locked = [v.name for v in getattr(fis, "outputs", ()) if getattr(v, "lock_previous", False)]
    if "lock_previous" in _UNHELD[format] and locked:
        out.append(f"lock-previous on {', '.join(repr(n) for n in locked)} (an output no rule concludes keeps its "
                   "previous value)")
    return out


def with_defuzz(fis: FIS, defuzz: str) -> FIS:
    """``fis`` with another defuzzification method, all else the same: the explicit step between MATLAB's
    ``bisector`` / ``mom`` / ``som`` / ``lom`` and fuzzylite's ``fl_bisector`` / ``fl_mom`` / ``fl_som`` /
    ``fl_lom`` (their values differ; docs/fuzzy.md, "Defuzzification"). Every output of the method's kind takes
    it (a sampled method: the outputs that sample; a hybrid system's weighted outputs keep theirs).

    Raises
    ------
    ValueError
        If ``defuzz`` is not a method for the system's type.
    """
    if not isinstance(fis, FIS):
        raise TypeError(f"fis must be a FIS, got {type(fis).__name__}")
    kind = defuzz in WEIGHTED_DEFUZZ
    outputs = [v if v.defuzz is not None and (v.defuzz in WEIGHTED_DEFUZZ) != kind else replace(v, defuzz=None)
               for v in fis.outputs]
    return FIS(fis.name, fis.type, and_method=fis.and_method, or_method=fis.or_method, imp_method=fis.imp_method,
               agg_method=fis.agg_method, defuzz=defuzz, inputs=fis.inputs, outputs=outputs, rules=fis.rules,
               clamp_inputs=fis.clamp_inputs, no_fire_value=fis.no_fire_value)


def defuzz_change(old: str, new: str) -> str:
    """One line saying what replacing the method ``old`` by ``new`` changes (for ``fpid convert --defuzz``)."""
    return f"defuzz {old} -> {new} ({DEFUZZ_MEANINGS[old]} -> {DEFUZZ_MEANINGS[new]}): the outputs can change"


def matlab_refusal(fis: FIS | Type2FIS) -> str | None:
    """Why a ``.fis`` for MATLAB cannot hold ``fis`` (a fuzzylite method, which MATLAB's defuzz lacks; outputs with
    their own methods or sample counts, where a .fis has one DefuzzMethod), or None."""
    if isinstance(fis, FIS) and fis.mixed:
        return own_settings_refusal(fis, ".fis")
    d = getattr(fis, "defuzz", "centroid")  # a Type2FIS reduces by a centroid
    if d not in FUZZYLITE_DEFUZZ:
        return None
    return (f"defuzz {d!r} ({DEFUZZ_MEANINGS[d]}) has no MATLAB equivalent: MATLAB's nearest is "
            f"{DEFUZZ_COUNTERPART[d]!r} ({DEFUZZ_MEANINGS[DEFUZZ_COUNTERPART[d]]}); pass --defuzz "
            f"{DEFUZZ_COUNTERPART[d]} to convert to it")
