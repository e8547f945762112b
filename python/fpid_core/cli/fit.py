"""`fpid fit FIT.toml`: fit a fuzzy system to input-output data (:func:`fpid_core.fit`) from a TOML file.

A fit file::

    fis = "start.fis"            # the start system (its structure stays): .fis, .fll or .fcl, or "paper"
    data = "measured.csv"        # rows: the inputs, then the outputs (a header line is allowed)
    validation = "held_out.csv"  # optional: its RMSE is reported, never searched on

    [tunable]                    # what may change (fpid_core.fuzzy.tunable); default every MF parameter
    free = ["rule."]             # parameter-name prefixes to free ...
    fix = ["input.CE"]           # ... and to fix, in this order
    symmetric = [["input", "E"], ["output", "u"]]   # Gaussian sets mirrored about 0, one sigma
    share = [["input.E.NB.0", "input.E.PB.0"]]      # the later names take the first one's value

    [fit]                        # keywords of fpid_core.fit
    method = "least_squares"     # or "firefly", "pso" (then n, generations, seed, polish, tol)

Relative paths are relative to the fit file. Writes ``<out>/fitted.fis`` (``--format fll|fcl``: ``fitted.fll`` /
``.fcl``) and ``<out>/fit.json`` (the searched names and values, the RMSEs, the evaluations, the settings),
atomically.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NoReturn

from .._schema import ConfigError, Where, known_keys, toml_value
from ._common import EXIT_OK, CommandError, run_metadata

TOP = ("fis", "data", "validation", "tunable", "fit")
TUNABLE = ("free", "fix", "symmetric", "share")
FIT_SCHEMA = "fpid-fit/1"  # fit.json
FIT = ("method", "n", "generations", "seed", "polish", "max_polish_evals", "tol", "samples", "sampling")


def add_parser(sub: Any) -> None:
    p = sub.add_parser("fit", help="fit a fuzzy system to input-output data (a TOML fit file)")
    p.add_argument("spec", help="the fit file (see `fpid fit --help` and docs/fitting.md)")
    p.add_argument("--out", default="fpid-fit", help="folder for fitted.fis and fit.json (default: fpid-fit)")
    p.add_argument("--format", choices=("fis", "fll", "fcl"), default="fis",
                   help="format of the fitted system written (default: fis)")
    p.set_defaults(func=run)


class FitError(CommandError, ConfigError):
    """A fit file that cannot be used; the message names the file, the table and the key. A ``CommandError`` (the
    command reports it in one line) and a ``ConfigError`` (as every configuration's refusal is)."""


def _fail(where: Where, key: str | None, message: str) -> NoReturn:
    raise FitError(where.text(key) + message)


def _table(where: Where, value: Any, keys: tuple[str, ...]) -> Mapping[str, Any]:
    try:
        return known_keys(where, value, keys)
    except ConfigError as e:
        raise FitError(str(e)) from None


def _strings(where: Where, key: str, value: Any) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        _fail(where, key, f"must be a list of strings, got {toml_value(value)}")
    return value


def _groups(where: Where, key: str, value: Any, size: int | None) -> list[list[str]]:
    """A list of lists of strings, each of ``size`` (None: two or more)."""
    ok = isinstance(value, list) and all(
        isinstance(g, list) and all(isinstance(v, str) for v in g) and (len(g) == size if size else len(g) >= 2)
        for g in value)
    if not ok:
        what = f"lists of {size} strings" if size else "lists of two or more strings"
        _fail(where, key, f"must be a list of {what}, got {toml_value(value)}")
    return value


def _system(where: Where, value: Any, base: Path) -> Any:
    from ..fuzzy import paper_flc, read_system

    if not isinstance(value, str):
        _fail(where, "fis", f"must be a .fis, .fll or .fcl path or \"paper\", got {toml_value(value)}")
    return paper_flc() if value == "paper" else read_system(base / value)


def _data(where: Where, key: str, value: Any, base: Path, fis: Any) -> tuple[Any, Any]:
    from .. import _io

    if not isinstance(value, str):
        _fail(where, key, f"must name a CSV file (rows: inputs then outputs), got {toml_value(value)}")
    rows = _io.read_number_rows(base / value, f"{key} file", "samples_file_bytes")
    width = fis.n_inputs + fis.n_outputs
    if rows.shape[1] != width:
        _fail(where, key, f"{value} has {rows.shape[1]} columns; the system needs {fis.n_inputs} inputs + "
                          f"{fis.n_outputs} outputs = {width}")
    return rows[:, :fis.n_inputs], rows[:, fis.n_inputs:]


def _tunable(where: Where, spec: Mapping[str, Any], fis: Any) -> Any:
    from ..fuzzy import tunable

    t = tunable(fis)
    try:
        if "free" in spec:
            t.free(*_strings(where, "free", spec["free"]))
        if "fix" in spec:
            t.fix(*_strings(where, "fix", spec["fix"]))
        for kind, variable in _groups(where, "symmetric", spec.get("symmetric", []), 2):
            t.symmetric(kind, variable)
        for names in _groups(where, "share", spec.get("share", []), None):
            t.share(*names)
    except KeyError as e:  # a parameter name the system does not have: the message suggests the closest
        _fail(where, None, e.args[0])
    return t


def run(args: argparse.Namespace) -> int:
    """Fit, then write the fitted system and the record."""
    from .. import _io
    from ..fuzzy import FIS, write_system
    from ..tuning.fit import fit

    path = Path(args.spec)
    top = Where(str(path))
    spec = _table(top, _io.read_toml(path, "fit file", FitError), TOP)
    base = path.parent
    for key in ("fis", "data"):
        if key not in spec:
            _fail(top, key, "missing (the system to start from and the data to fit)")
    fis = _system(top, spec["fis"], base)
    X, y = _data(top, "data", spec["data"], base, fis)
    X_val = y_val = None
    if "validation" in spec:
        X_val, y_val = _data(top, "validation", spec["validation"], base, fis)
    tun = _tunable(top.sub("tunable"), _table(top.sub("tunable"), spec.get("tunable", {}), TUNABLE), fis)
    options = dict(_table(top.sub("fit"), spec.get("fit", {}), FIT))
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise CommandError(f"--out {args.out!r} is a file; fpid fit writes a folder")
    res = fit(fis, X, y, tunable=tun, X_validation=X_val, y_validation=y_val, **options)
    assert isinstance(res.fis, FIS)  # a fit file starts from one system
    out.mkdir(parents=True, exist_ok=True)
    fitted = write_system(res.fis, out / f"fitted.{args.format}")
    record = {"names": list(tun.names), "x": [float(v) for v in res.x], "rmse": res.rmse,
              "rmse_validation": res.rmse_validation, "nfev": res.nfev, "elapsed_s": res.elapsed,
              "message": res.message, "samples": int(X.shape[0]), "fit": options, "spec": str(path),
              **run_metadata("fpid fit")}
    _io.atomic_write_text(out / "fit.json", _io.dumps_envelope(FIT_SCHEMA, record, indent=1))
    val = "" if res.rmse_validation is None else f", validation RMSE {res.rmse_validation:.4g}"
    print(f"fitted {len(tun.names)} parameter(s) on {X.shape[0]} samples: RMSE {res.rmse:.4g}{val}, "
          f"{res.nfev} evaluations, {res.elapsed:.1f} s ({res.message})")
    print(f"wrote {fitted} and {out / 'fit.json'}")
    return EXIT_OK if math.isfinite(res.rmse) else 1
