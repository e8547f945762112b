"""Names that say one thing each, and the 0.1 spellings they replace.

fpid 0.1 called six different things "paper": an integration order, a wheel sign, a disturbance, a start
preset, an experiment setting and an MSE window (whose sibling was "strict"). Each now has a name of its own (:data:`RENAMED`); the old
spelling is still accepted for one release, with a :class:`DeprecationWarning` naming the new one. Records
fpid wrote itself (result files, the shipped protocol) are read with ``warn=False``: they were right when
they were written.

The compiled core takes the current names only.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from ._schema import deprecated

#: The release that refuses the 0.1 spellings of :data:`RENAMED`.
REMOVED_IN = "0.3"

RENAMED: dict[str, dict[str, str]] = {
    "integration": {"paper": "heading_first"},
    "wheel_sign": {"paper": "left_minus_right"},
    "disturbance": {"paper": "wheel_sine"},
    "start": {"paper": "nominal"},
    "setting": {"paper": "literal"},
    "recipe": {"paper": "literal"},
    "window": {"paper": "after_first_update", "strict": "all_samples"},
}

def current(kind: str, value: Any, *, warn: bool = True, stacklevel: int = 3) -> Any:
    """``value`` with a 0.1 spelling of ``kind`` replaced by its current name (other values as given)."""
    if not isinstance(value, str):
        return value
    new = RENAMED[kind].get(value)
    if new is None:
        return value
    if warn:
        deprecated(f'{kind}="{value}" is now {kind}="{new}"; the old spelling will be refused in fpid {{removed_in}}',
                   REMOVED_IN, stacklevel=stacklevel)
    return new


def upgrade_windows(obj: Any) -> Any:
    """``obj`` (parsed JSON) with every window pair ``{"paper": ..., "strict": ...}`` of a 0.1 file renamed."""
    if isinstance(obj, dict):
        old = RENAMED["window"]
        pair = all(k in obj for k in old)
        return {(old[k] if pair and k in old else k): upgrade_windows(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [upgrade_windows(v) for v in obj]
    return obj


class WindowMetrics(dict):
    """``{window: metrics}``; a 0.1 window name still finds its window, with a DeprecationWarning."""

    def __missing__(self, key: Any) -> Any:
        new = current("window", key, stacklevel=4)
        if new is key:
            raise KeyError(key)
        return self[new]


def renamed_attributes(module: str, renamed: dict[str, str], removed_in: str = "0.4") -> Callable[[str], Any]:
    """A module ``__getattr__`` under which each old name of ``renamed`` (old -> new) still finds the new one, with
    a DeprecationWarning that names it and the release that removes the old one."""

    def __getattr__(name: str) -> Any:
        if name in renamed:
            warn_renamed(f"{module}.{name}", f"{module}.{renamed[name]}", removed_in)
            return getattr(sys.modules[module], renamed[name])
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__


def warn_renamed(old: str, new: str, removed_in: str = "0.4", stacklevel: int = 3) -> None:
    """The DeprecationWarning of a renamed attribute: ``old`` is now ``new``, until fpid ``removed_in``."""
    deprecated(f"{old} is now {new}; the old name will be removed in fpid {{removed_in}}", removed_in,
               stacklevel=stacklevel)
