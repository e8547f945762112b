"""The schema of how a search runs: optimizer stages and search bounds, with the one validator of each.

A tuning search is written in four places - :func:`~fpid_core.tune`'s keywords, a :class:`~.recipes.Recipe`,
the paper's settings (``fpid_core/paper/settings/*.toml``) and the protocol (``protocol.toml``) - and all of
them describe it with the same two pieces:

- a **stage**: ``{"optimizer": "firefly" | "pso", "shrink": s (optional), <that optimizer's options>}``,
  checked by :func:`check_stages` (options by :data:`OPTION_KINDS`, the optimizer's own defaults for the
  ones not given);
- a **bound**: ``[lo, hi]`` or ``[lo, hi, "log"]``, checked by :func:`check_bound`.

Every check names where the bad value sits (``recipe stages[1].n``, ``settings.best.stages[0].shrink``).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from .. import _checks, _limits, optimize
from .._checks import flag
from ..control.kinds import KIND_NAMES

OPTIMIZERS = ("firefly", "pso")
#: The controller kinds a search tunes (the registered ones, always current).
CONTROLLERS = KIND_NAMES

#: Option name -> kind, for the options a stage passes to its optimizer; defaults are the optimizer's.
OPTION_KINDS = {
    "firefly": {
        "n": "int2",
        "generations": "int1",
        "alpha": "real>=0",
        "beta_min": "real>=0",
        "beta0": "real",
        "gamma": "real>=0",
        "alpha_decay": "real>0",
        "normalized_distance": "bool",
        "max_evals": "int1|None",
    },
    "pso": {
        "n": "int2",
        "generations": "int1",
        "chi": "real>0",
        "c1": "real>=0",
        "c2": "real>=0",
        "velocity_clamp": "real>0|None",
        "max_evals": "int1|None",
    },
}
#: The optimizer functions by name.
OPTIMIZER_FUNCTIONS: dict[str, Callable[..., Any]] = {"firefly": optimize.firefly, "pso": optimize.pso}


def choice(kind: str, value: Any, options: Sequence[str]) -> str:
    """``value`` if it is one of ``options``; TypeError / ValueError naming ``kind`` otherwise."""
    if not isinstance(value, str):
        raise TypeError(f"{kind} must be one of {', '.join(map(repr, options))}, got {type(value).__name__} {value!r}")
    if value not in options:
        raise ValueError(f"{kind} must be one of {', '.join(map(repr, options))}, got {value!r}")
    return value


def _option(name: str, value: Any, kind: str) -> Any:
    if kind.endswith("|None"):
        if value is None:
            return None
        kind = kind[: -len("|None")]
    if kind == "bool":
        return flag(name, value)
    if kind.startswith("int"):
        return _checks.integer(name, value, int(kind[3:]))
    if kind == "real":
        return _checks.real(name, value)
    if kind == "real>=0":
        return _checks.real(name, value, minimum=0.0)
    return _checks.real(name, value, positive=True)


def optimizer_options(optimizer: str, given: Mapping[str, Any], where: str = "") -> dict:
    """Every option of ``optimizer``: the checked ``given`` ones, the optimizer's defaults for the others.

    ``where`` prefixes the option's name in a message (``"recipe stages[0]."``); without it an unknown
    option is reported as ``tune()``'s.
    """
    kinds = OPTION_KINDS[optimizer]
    unknown = sorted(set(given) - set(kinds))
    if unknown:
        who = where.rstrip(".") if where else "tune()"
        raise TypeError(
            f"{who} got unknown option(s) {', '.join(map(repr, unknown))} for optimizer {optimizer!r}; "
            f"its options are {', '.join(kinds)}"
        )
    sig = inspect.signature(OPTIMIZER_FUNCTIONS[optimizer]).parameters
    options = {k: _option(f"{where}{k}", given.get(k, sig[k].default), kind) for k, kind in kinds.items()}
    # The optimizer checks it too, but only when its stage starts: after the stages before it, in every task.
    _limits.check("population", options["n"], f"{where}n (the {optimizer} population per generation)")
    return options


def check_stage(stage: Any, where: str) -> dict[str, Any]:
    """A checked copy of one stage (its options as given; the optimizer fills in the rest when it runs)."""
    if not isinstance(stage, Mapping):
        raise TypeError(f"{where} must be a table (dict) with an optimizer, got {_checks.shown(stage)}")
    name = stage.get("optimizer")
    if name not in OPTIMIZERS:
        raise ValueError(f"{where}.optimizer must be one of {', '.join(OPTIMIZERS)}, got {_checks.shown(name)}")
    options = {k: v for k, v in stage.items() if k not in ("optimizer", "shrink")}
    optimizer_options(name, options, f"{where}.")
    shrink = stage.get("shrink")
    if shrink is not None:
        v = _checks.real(f"{where}.shrink", shrink)
        if not 0 < v <= 1:
            raise ValueError(f"{where}.shrink must be in (0, 1], got {_checks.shown(shrink)}")
    return dict(stage)


def check_stages(stages: Any, where: str) -> tuple[dict[str, Any], ...]:
    """A checked tuple of stages: a non-empty sequence of stage tables."""
    if isinstance(stages, (str, bytes, Mapping)) or not isinstance(stages, Sequence) or not stages:
        raise ValueError(f"{where} must be a non-empty list of stages, got {_checks.shown(stages)}")
    return tuple(check_stage(st, f"{where}[{k}]") for k, st in enumerate(stages))


def check_bound(where: str, bound: Any) -> None:
    """A bound ``[lo, hi]`` or ``[lo, hi, "log" | "lin"]`` with finite ``lo < hi`` (``lo > 0`` when log)."""
    if isinstance(bound, (str, bytes, Mapping)) or not isinstance(bound, Sequence) or len(bound) not in (2, 3):
        raise ValueError(f"{where}: a bound must be [lo, hi] or [lo, hi, 'log'], got {_checks.shown(bound)}")
    lo, hi = bound[0], bound[1]
    for v in (lo, hi):
        if not _checks.is_real(v) or not math.isfinite(v):
            raise ValueError(f"{where}: bound values must be finite numbers, got {_checks.shown(bound)}")
    if not lo < hi:
        raise ValueError(f"{where}: bound must satisfy lo < hi, got {_checks.shown(bound)}")
    if not math.isfinite(float(hi) - float(lo)):
        raise ValueError(f"{where}: the width hi - lo of {_checks.shown(bound)} overflows")
    if len(bound) == 3:
        if bound[2] not in ("log", "lin"):
            raise ValueError(f"{where}: bound scale must be 'log' or 'lin', got {_checks.shown(bound[2])}")
        if bound[2] == "log" and not lo > 0:
            raise ValueError(f"{where}: a log bound needs lo > 0, got {_checks.shown(bound)}")
