"""The numbers Mohamed & Abbas publish, in one place.

Every value here is read off the paper ("Design a Fuzzy PID Controller for Trajectory Tracking of Mobile
Robot"); :data:`SOURCES` keeps, for each one, where it stands and the text exactly as the paper prints it,
so a test can check one against the other. Nothing in this module is a project choice: the choices the
paper leaves open (time step, MSE window, ``beta0``, ...) are documented where they are made.

Cases
-----
``infinity`` and ``star`` are the nominal runs of Table 2 (start poses :data:`START`); ``infinity_robust``
and ``star_robust`` are the robustness runs (start poses :data:`ROBUST_START`, the wheel disturbance
``0.1 sin(2t)`` on both wheels, gains not re-tuned). The paper gives no "MSE of path" for the robustness
runs; :func:`paper_mse` can fill it in as the sum of the three published MSEs (Table 2's path column is
that sum), flagged as derived.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

METRICS = ("mse_x", "mse_y", "mse_theta", "mse_path")
CASES = ("infinity", "star", "infinity_robust", "star_robust")
NOMINAL_CASES = ("infinity", "star")
ROBUST_CASES = ("infinity_robust", "star_robust")


def _frozen(d: dict) -> Mapping:
    return MappingProxyType({k: MappingProxyType(dict(v)) if isinstance(v, dict) else v for k, v in d.items()})


#: Table 2, "The values of MSE of two cases" (Path 1 = infinity, Path 2 = star). "MSE of Path" is the sum
#: of the other three, rounded to three digits.
TABLE2: Mapping[str, Mapping[str, float]] = _frozen(
    {
        "infinity": {"mse_x": 1.6529e-6, "mse_y": 6.22e-6, "mse_theta": 6.7944e-7, "mse_path": 8.55e-6},
        "star": {"mse_x": 4.9951e-5, "mse_y": 6.86e-6, "mse_theta": 5.9123e-6, "mse_path": 6.27e-5},
    }
)

#: The robustness runs: infinity from the text of Section 4, star from Table 3 (the fuzzy PID column).
ROBUST: Mapping[str, Mapping[str, float]] = _frozen(
    {
        "infinity_robust": {"mse_x": 1.7e-5, "mse_y": 1.1e-5, "mse_theta": 5.5e-4},
        "star_robust": {"mse_x": 0.000214, "mse_y": 0.00187, "mse_theta": 0.000404},
    }
)

#: Table 3, the comparison column: the nonlinear PID neural controller tuned by PSO of the paper's ref [3],
#: star path with the start offset and the disturbance.
REF3: Mapping[str, Mapping[str, float]] = _frozen(
    {"star_robust": {"mse_x": 0.0013, "mse_y": 0.0038, "mse_theta": 1.18}}
)

#: Every published MSE by case (Table 2 and the robustness results); only the values the paper prints.
PUBLISHED: Mapping[str, Mapping[str, float]] = MappingProxyType({**TABLE2, **ROBUST})

#: The firefly settings of Section 3: ``n`` fireflies, ``generations`` (max generation), step size
#: ``alpha``, attractiveness ``beta`` (read as Yang's ``betamin``, see docs/conventions.md, firefly), absorption
#: ``gamma``, and the number of tuned gains.
FIREFLY: Mapping[str, float] = MappingProxyType(
    {"n": 20, "generations": 1000, "alpha": 0.5, "beta": 0.2, "gamma": 1.0, "n_gains": 24}
)

#: Start poses ``(x [m], y [m], theta [rad])`` of the nominal runs.
START: Mapping[str, tuple[float, float, float]] = MappingProxyType(
    {"infinity": (0.75, 0.0, 0.0), "star": (0.0, 0.0, -4.1243)}
)

#: Start poses of the robustness runs.
ROBUST_START: Mapping[str, tuple[float, float, float]] = MappingProxyType(
    {"infinity_robust": (0.69, -0.02, math.pi / 2), "star_robust": (0.2, 0.1, -4.1243)}
)

#: Amplitude [m/s] and angular frequency [rad/s] of the robustness disturbance ``0.1 sin(2t)`` (both wheels).
DISTURBANCE: Mapping[str, float] = MappingProxyType({"amplitude": 0.1, "frequency": 2.0})

#: Robot dimensions of Section 4 [m] (``width`` is the track 2L; the tyres are drawn by the animation).
ROBOT: Mapping[str, float] = MappingProxyType({"length": 0.4, "width": 0.2, "tire_width": 0.1, "tire_length": 0.2})

#: Where each number stands and how the paper prints it: ``(place, verbatim text)``.
SOURCES: Mapping[tuple[str, str], tuple[str, str]] = MappingProxyType(
    {
        ("infinity", "mse_x"): ("Table 2, Path 1", "$1.6529 * 10^{-6}$"),
        ("infinity", "mse_y"): ("Table 2, Path 1", "$6.22 * 10^{-6}$"),
        ("infinity", "mse_theta"): ("Table 2, Path 1", "$6.7944*10^{-7}$"),
        ("infinity", "mse_path"): ("Table 2, Path 1", "$8.55 * 10^{-6}$"),
        ("star", "mse_x"): ("Table 2, Path 2", "$4.9951 * 10^{-5}$"),
        ("star", "mse_y"): ("Table 2, Path 2", "$6.86*10^{-6}$"),
        ("star", "mse_theta"): ("Table 2, Path 2", "$5.9123*10^{-6}$"),
        ("star", "mse_path"): ("Table 2, Path 2", "$6.27 * 10^{-5}$"),
        ("infinity_robust", "mse_x"): ("Section 4, text", "$(1.7 * 10^{-5}"),
        ("infinity_robust", "mse_y"): ("Section 4, text", "1.1 * 10^{-5},$"),
        ("infinity_robust", "mse_theta"): ("Section 4, text", "$5.5 * 10^{-4}$"),
        ("star_robust", "mse_x"): ("Table 3, fuzzy PID", "0.000214"),
        ("star_robust", "mse_y"): ("Table 3, fuzzy PID", "0.00187"),
        ("star_robust", "mse_theta"): ("Table 3, fuzzy PID", "0.000404"),
        ("ref3", "mse_x"): ("Table 3, ref [3]", "0.0013"),
        ("ref3", "mse_y"): ("Table 3, ref [3]", "0.0038"),
        ("ref3", "mse_theta"): ("Table 3, ref [3]", "1.18"),
        ("firefly", "n"): ("Section 3, pseudo code", "n=20"),
        ("firefly", "generations"): ("Section 3, pseudo code", "max\\ generation = 1000"),
        ("firefly", "alpha"): ("Section 3", "$\\alpha = 0.5$"),
        ("firefly", "beta"): ("Section 3", "$\\beta = 0.2$"),
        ("firefly", "gamma"): ("Section 3", "$\\gamma = 1$"),
        ("firefly", "n_gains"): ("Section 3", "optimized =24"),
        ("start", "infinity"): ("Section 4", "[0.75, 0, 0]"),
        ("start", "star"): ("Section 4", "[0, 0, -4.1243]"),
        ("start", "infinity_robust"): ("Section 4", "[0.69, -0.02, pi/2]"),
        ("start", "star_robust"): ("Section 4", "[0.2, 0.1, -4.1243]"),
        ("disturbance", "wheels"): ("Section 4", "[0.1sin(2t), 0.1sin(2t)]"),
    }
)


def paper_mse(case: str, *, derive_path: bool = True) -> dict[str, float | None]:
    """The paper's MSEs for one case.

    Parameters
    ----------
    case : {"infinity", "star", "infinity_robust", "star_robust", "ref3"}
        ``"ref3"`` is the paper's ref [3] on the star robustness run (Table 3).
    derive_path : bool, optional
        Where the paper prints no "MSE of path", fill it in as the sum of the published x, y and theta
        MSEs (see :func:`is_derived`). Default True; False leaves it None.

    Returns
    -------
    dict
        ``{"mse_x", "mse_y", "mse_theta", "mse_path"}``; a value the paper does not give is None.
    """
    if case == "ref3":
        src = REF3["star_robust"]
    elif case in PUBLISHED:
        src = PUBLISHED[case]
    else:
        raise ValueError(f"case must be one of {', '.join(CASES)}, ref3; got {case!r}")
    out: dict[str, float | None] = {m: src.get(m) for m in METRICS}
    x, y, theta = out["mse_x"], out["mse_y"], out["mse_theta"]
    if out["mse_path"] is None and derive_path and x is not None and y is not None and theta is not None:
        out["mse_path"] = x + y + theta
    return out


def is_derived(case: str, metric: str) -> bool:
    """True if :func:`paper_mse` computed ``metric`` of ``case`` rather than reading it off the paper."""
    src = REF3["star_robust"] if case == "ref3" else PUBLISHED.get(case, {})
    return metric == "mse_path" and metric not in src


def as_dict() -> dict:
    """All published numbers as plain, JSON-ready dicts (the ``paper`` block of ``results.json``)."""
    return {
        "source": "Mohamed & Abbas, Design a Fuzzy PID Controller for Trajectory Tracking of Mobile Robot",
        "mse": {case: {m: v for m, v in PUBLISHED[case].items()} for case in CASES},
        "ref3": {m: v for m, v in REF3["star_robust"].items()},
        "firefly": dict(FIREFLY),
        "start": {**{k: list(v) for k, v in START.items()}, **{k: list(v) for k, v in ROBUST_START.items()}},
        "disturbance": dict(DISTURBANCE),
        "robot": dict(ROBOT),
    }


__all__ = [
    "CASES",
    "DISTURBANCE",
    "FIREFLY",
    "METRICS",
    "NOMINAL_CASES",
    "PUBLISHED",
    "REF3",
    "ROBOT",
    "ROBUST",
    "ROBUST_CASES",
    "ROBUST_START",
    "SOURCES",
    "START",
    "TABLE2",
    "as_dict",
    "is_derived",
    "paper_mse",
]
