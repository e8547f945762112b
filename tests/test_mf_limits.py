"""Membership parameters at the edge of the double range: a gaussmf / gauss2mf sigma whose 2 sigma^2 is not a
normal finite double used to give NaN memberships (0/0 at the centre, inf/inf far from it), which min / max then
dropped without a trace; such sigmas are now refused, naming the parameter. A sigmoid with slope a = 0 is
MATLAB's constant 0.5, also where x - c overflows (it was 0 * inf = NaN)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from fpid_core.fuzzy import FIS, FisParseError, MembershipFunction, loads_fis

# sigma in [sqrt(DBL_MIN / 2), sqrt(DBL_MAX / 2)]: the closed form of "2 sigma^2 normal and finite".
SIGMA_LO = np.sqrt(sys.float_info.min / 2) * (1 + 4e-16)
SIGMA_HI = np.sqrt(sys.float_info.max / 2) * (1 - 4e-16)


def firing(mf: MembershipFunction, x: float, lo: float = -1e308, hi: float = 1e308) -> float:
    """The membership of ``x`` as the engine computes it: one rule, Sugeno weighted sum of the constant 1."""
    f = FIS("m", "sugeno", defuzz="wtsum", no_fire_value=0.0)  # no rule fired: membership 0
    f.add_input("x", (lo, hi), [mf])
    f.add_output("y", (0.0, 1.0), [MembershipFunction("one", "constant", (1.0,))])
    f.add_rule([1], [1])
    return float(f.evaluate([x]))


@pytest.mark.parametrize("sigma", [5e-324, 1e-300, 1e-160, 1.05e-154, 9.49e153, 1e200, sys.float_info.max])
def test_extreme_sigmas_are_refused_naming_the_parameter(sigma):
    f = FIS("m", "sugeno")
    with pytest.raises(ValueError, match=r"'g' \(gaussmf\): sigma = .* is out of range: 2 sigma\^2 must be a normal"):
        f.add_input("x", (-1.0, 1.0), [MembershipFunction("g", "gaussmf", (sigma, 0.0))])
    with pytest.raises(ValueError, match=r"'g2' \(gauss2mf\): sigma2 = "):
        f.add_input("x", (-1.0, 1.0), [MembershipFunction("g2", "gauss2mf", (1.0, 0.0, sigma, 0.5))])
    # In a file, the error is at the MF's line.
    text = f"""[System]
Name='m'
Type='sugeno'
NumInputs=1
NumOutputs=1
NumRules=1

[Input1]
Name='x'
Range=[-1 1]
NumMFs=1
MF1='g':'gaussmf',[{sigma!r} 0]

[Output1]
Name='y'
Range=[0 1]
NumMFs=1
MF1='one':'constant',[1]

[Rules]
1, 1 (1) : 1
"""
    with pytest.raises(FisParseError, match="sigma = ") as e:
        loads_fis(text)
    assert e.value.line == 12


@pytest.mark.parametrize("sigma", [SIGMA_LO, 1e-150, 1.0, 1e150, SIGMA_HI])
def test_accepted_sigmas_give_memberships_in_the_unit_interval(sigma):
    g = MembershipFunction("g", "gaussmf", (sigma, 0.0))
    assert firing(g, 0.0) == 1.0  # exp(-0 / (2 sigma^2)), was 0/0 = NaN below the limit
    for x in (-1e308, -1.0, -1e-300, 1e-300, 1.0, 1e308):
        mu = firing(g, x)
        assert 0.0 <= mu <= 1.0
    # Closed form where it is representable.
    assert firing(g, sigma) == pytest.approx(np.exp(-0.5), rel=1e-12)


def test_sigmoid_with_zero_slope_is_one_half_everywhere():
    big = 1e308
    s = MembershipFunction("s", "sigmf", (0.0, -big))
    assert firing(s, big) == 0.5  # a (x - c) = 0 * inf gave NaN
    assert firing(MembershipFunction("p", "psigmf", (0.0, -big, 0.0, big)), big) == 0.25
    assert firing(MembershipFunction("d", "dsigmf", (0.0, -big, -0.0, big)), -big) == 0.0
    # A non-zero slope still saturates to 0 or 1 where x - c overflows.
    assert firing(MembershipFunction("s", "sigmf", (1e-300, -big)), big) == 1.0
    assert firing(MembershipFunction("s", "sigmf", (-1e-300, -big)), big) == 0.0
