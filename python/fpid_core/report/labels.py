"""The display names of cases, controllers, tuned variants and MSE windows: the one place for them.

Tables and figure titles and legends show these texts; a key without an entry is shown as it is.
:mod:`fpid_core.plotting` imports them from here (plotting depends on report's labels, never the other way).
The plain-text summary (:func:`fpid_core.report.summary_text`) shows the keys themselves, to stay within
100 ASCII columns.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from ..control.kinds import KINDS

# The experiments' variants of the registered kinds (each kind's own name is its label, control.KINDS).
_VARIANT_NAMES = {
    "fuzzy_pid_ff": "fuzzy PID + feed-forward",
    "fuzzy_pid_coupled": "coupled fuzzy PID",  # + feed-forward, anti-windup, lateral coupling (docs/holds.md)
    "fuzzy_pid_kanayama": "fuzzy PID on Kanayama",  # the coupled fuzzy PID as a correction on Kanayama's law
    "pid_coupled": "coupled PID",
}


class _ControllerNames(Mapping[str, str]):
    """Every registered kind's label, then the experiments' variants, read when used."""

    def _all(self) -> dict[str, str]:
        return {**{name: kind.display_name for name, kind in KINDS.items()}, **_VARIANT_NAMES}

    def __getitem__(self, key: str) -> str:
        return self._all()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


#: Display names of the controllers: the registered kinds' and the experiments' variants.
CONTROLLER_NAMES: Mapping[str, str] = _ControllerNames()
#: Display names of the paper's cases.
CASE_NAMES: dict[str, str] = {
    "infinity": "Infinity path",
    "star": "Star path",
    "infinity_robust": "Infinity path, robustness test",
    "star_robust": "Star path, robustness test",
}
#: What each MSE window of :data:`fpid_core.rollout.WINDOWS` covers.
WINDOW_TEXT: dict[str, str] = {
    "after_first_update": "k = 1..N, the samples after the first control update",
    "all_samples": "k = 0..N, every sample including the start",
}
_TRAINING_TEXT = {"nominal": "nominal-trained", "robust": "robust-trained", "randomised": "randomised-trained"}


def controller_name(key: str) -> str:
    """The display name of a controller key (the key itself when it has none)."""
    return CONTROLLER_NAMES.get(key, key)


def case_name(key: str) -> str:
    """The display name of a case key (the key itself when it has none)."""
    return CASE_NAMES.get(key, key)


def variant_label(key: str) -> str:
    """``"fuzzy_pid_ff/nominal"`` -> ``"fuzzy PID + feed-forward (nominal-trained)"``, for tables and legends."""
    controller, training = key.split("/")
    return f"{controller_name(controller)} ({_TRAINING_TEXT.get(training, training)})"


__all__ = ["CASE_NAMES", "CONTROLLER_NAMES", "WINDOW_TEXT", "case_name", "controller_name", "variant_label"]
