"""The resource policy: how large an input may grow before it is refused (docs/reliability.md states it).

Every limit is checked where the size enters (the argument check, the file reader), before anything of that
size is allocated or parsed, and its refusal is a ValueError naming the value, the limit and how to raise
it. A user with a reason overrides a limit for a block of code with :func:`override_limits`, or for a whole
process (the command line included) with the environment variable ``FPID_LIMITS``, e.g.
``FPID_LIMITS="samples=50000000,fis_bytes=1e9"``. Overrides are per thread (a context variable).
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Limits:
    """The current limits (see :func:`current_limits`).

    Attributes
    ----------
    samples : int
        Samples of one path: a reference's length, a rollout's steps + 1, a time grid ``duration / dt``.
        10^7 samples are about 0.5 GB for a reference and its rollout record.
    rules : int
        Rules of one fuzzy system.
    mfs : int
        Membership functions of one fuzzy system, all variables together.
    fis_bytes : int
        Size of a ``.fis`` file in bytes.
    fis_line : int
        Length of one ``.fis`` line in characters.
    config_bytes : int
        Size of a TOML file fpid reads (a configuration, a study) in bytes.
    samples_file_bytes : int
        Size of a samples file (a user path: rows ``t, x, y[, theta, v, omega]``) in bytes; with the
        ``samples`` limit it bounds what parsing one may allocate.
    population : int
        Candidates per generation of an optimizer.
    json_depth : int
        Nesting depth of a JSON file fpid reads (results, checkpoints); fpid writes at most about 8.
    json_bytes : int
        Size of a JSON file fpid reads (results, checkpoints, a study's records) in bytes.
    delay_steps : int
        A robot's actuation delay in samples (the rollout holds that many commands in flight); a run also
        refuses a delay that is not shorter than its own steps.
    study_tasks : int
        Tasks of one study (tunings plus Monte Carlo batches): each is an object before anything runs, and a
        file when it has.
    output_samples : int
        Sample points of a Mamdani output (``samples=`` of an evaluation, a controller, a fit): an engine holds
        every consequent set on them.
    nesting : int
        Parentheses nested in one rule of an FLL or FCL file (the rule reader recurses).
    function_chars : int
        Characters of one Function term's formula (``functionmf``).
    function_depth : int
        Depth of one Function formula's expression tree (its evaluation stack); the core evaluates at most
        64 deep whatever this says.

    Every field must be a positive integer (numpy's too), checked when the limits are made.
    """

    samples: int = 10_000_000
    rules: int = 1_000_000
    mfs: int = 100_000
    fis_bytes: int = 64 * 2**20
    fis_line: int = 100_000
    samples_file_bytes: int = 1024 * 2**20
    config_bytes: int = 16 * 2**20
    population: int = 100_000
    json_depth: int = 100
    json_bytes: int = 1024 * 2**20
    delay_steps: int = 1_000_000
    study_tasks: int = 100_000
    output_samples: int = 100_000
    nesting: int = 100
    function_chars: int = 1000
    function_depth: int = 32

    def __post_init__(self) -> None:
        for name, value in _checked(dataclasses.asdict(self), "Limits").items():
            object.__setattr__(self, name, value)


_NAMES = tuple(f.name for f in dataclasses.fields(Limits))


def _checked(overrides: dict[str, Any], source: str) -> dict[str, int]:
    out = {}
    for name, value in overrides.items():
        if name not in _NAMES:
            raise ValueError(f"{source}: unknown limit {name!r}; the limits are {', '.join(_NAMES)}")
        # numpy's integers and floats too: a limit is often computed (np.int64 was "not a positive integer").
        real = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
        if not real or not 1 <= value < 2**63 or value != int(value):
            shown = f"{type(value).__name__} {value!r}" if real else repr(value)
            raise ValueError(f"{source}: limit {name} must be a positive integer, got {shown}")
        out[name] = int(value)
    return out


def _from_environment() -> Limits:
    text = os.environ.get("FPID_LIMITS", "").strip()
    if not text:
        return Limits()
    pairs: dict[str, Any] = {}
    for item in text.split(","):
        name, eq, value = item.partition("=")
        try:
            pairs[name.strip()] = float(value) if eq else None
        except ValueError:
            pairs[name.strip()] = value.strip()
    return Limits(**_checked(pairs, "FPID_LIMITS"))


_CURRENT: contextvars.ContextVar[Limits | None] = contextvars.ContextVar("fpid_limits", default=None)
_DEFAULT: Limits | None = None


def current_limits() -> Limits:
    """The limits in force here: the defaults, ``FPID_LIMITS``, then any :func:`override_limits` block."""
    global _DEFAULT
    cur = _CURRENT.get()
    if cur is not None:
        return cur
    if _DEFAULT is None:
        _DEFAULT = _from_environment()
    return _DEFAULT


@contextlib.contextmanager
def override_limits(**limits: int) -> Iterator[Limits]:
    """Raise (or lower) limits inside a ``with`` block, e.g. ``with override_limits(samples=10**8): ...``.

    Parameters
    ----------
    **limits : int
        New values by name (the attributes of :class:`Limits`), each a positive integer.

    Yields
    ------
    Limits
        The limits in force inside the block.
    """
    new = dataclasses.replace(current_limits(), **_checked(limits, "override_limits"))
    token = _CURRENT.set(new)
    try:
        yield new
    finally:
        _CURRENT.reset(token)


def check(name: str, value: float, what: str) -> None:
    """ValueError if ``value`` (a count, possibly a float that overflowed) exceeds the limit ``name``; ``what``
    says what was counted."""
    limit = getattr(current_limits(), name)
    if not value <= limit:
        shown = f"{value:.6g}" if isinstance(value, float) else str(value)
        raise ValueError(
            f"{what} is {shown}, more than the limit of {limit} ({name}); if you mean it, raise it with "
            f"fpid_core.override_limits({name}=...) or FPID_LIMITS=\"{name}=...\""
        )
