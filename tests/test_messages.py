"""Numbers in messages read the same under numpy 1 and 2 (numpy 2's repr of a scalar is ``np.float64(0.2)``)."""

import numpy as np
import pytest

from fpid_core import _checks, trajectories


@pytest.mark.parametrize(("value", "text"), [(np.float64(0.2), "0.2"), (np.int64(3), "3"), (np.bool_(True), "True"),
                                             (np.array([1.5, 2.0]), "[1.5, 2.0]"), ("a", "'a'"), (0.1, "0.1")])
def test_shown_writes_numpy_values_as_python_ones(value, text):
    assert _checks.shown(value) == text


def test_a_message_about_numpy_scalars_has_plain_numbers():
    with pytest.raises(ValueError, match=r"points is not finite at index \(1, 0\): inf$"):
        trajectories.from_waypoints(np.array([[0.0, 0.0], [np.inf, 1.0], [2.0, 0.0]]), 1.0)
    with pytest.raises(ValueError, match=r"t\[2\] = 0.1 <= t\[1\] = 0.1 "):
        _checks.strictly_increasing("t", np.array([0.0, 0.1, 0.1]))
