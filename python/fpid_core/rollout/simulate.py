"""Closed-loop rollouts of a tracking controller on the robot, their metrics, and population costs.

Timing: at sample ``k`` the controller sees the (possibly noisy) pose and the reference at ``t_k``; the
robot integrates its command over ``[t_k, t_k+1]``. Samples ``k = 0..N`` are recorded (the command at
``k = N`` is computed and recorded, never integrated).

Metrics (docs/conventions.md, MSE window) are reported for two windows, both always: ``"after_first_update"`` over ``k = 1..N`` (the samples
after the first control update: the only reading under which the paper's Table 2 is consistent) and
``"all_samples"`` over ``k = 0..N`` (0.1 named them "paper" and "strict"). Errors are global-frame ``x_r - x``, ``y_r - y``, ``wrap(theta_r - theta)``.
Per window: ``mse_x, mse_y, mse_theta, mse_path`` (their sum, Table 2), ``rmse_*``, ``max_abs_*``,
``iae_* = sum |e| dt``, ``ise_* = sum e^2 dt``, ``itae_* = sum (t_k - t_0) |e| dt``, ``effort = sum (vL^2 +
vR^2) dt`` and ``total_variation = sum |u_k - u_{k-1}|`` (both wheels, ``u_{-1} = 0``) of the commanded
wheel speeds, ``saturated_fraction`` (share of samples where a delayed command hit the wheel-speed limit),
``samples``.

Divergence: a non-finite command or pose, or ``|x|``, ``|y|`` or ``|theta|`` above ``runaway_bound``
(default 1e6 m / rad), stops the rollout. The result then holds the samples before the bad one,
``diverged`` is True, ``diverged_at`` is that sample's index, and every error/command metric is ``+inf``.

Lost path (docs/protocol.md, "Lost runs"): a run is ``lost`` when it diverged, when its position error
``|(x_r - x, y_r - y)|`` at any sample exceeds its error at ``k = 0`` by more than ``lost_distance`` (default
0.5 m), or when more than ``lost_command_share`` (default 5 %) of its samples command a wheel speed above
``lost_command_factor`` (default 5) times the robot's wheel-speed limit (robots with a limit only). Per window,
``max_position_error`` [m] and ``over_limit_commands`` (a count) are the two quantities it reads; the verdict
uses the whole run (``all_samples``). A run far from the path that never diverges used to count as tracked:
its MSEs are finite, and only this flag says it is not a tracking result.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, TypedDict

import numpy as np

from .. import _checks, _core, _limits, _names
from .._checks import threads as _threads
from .._schema import deprecated
from ..control import Controller, FuzzyPID
from ..control.compiled import core_of
from ..fuzzy import FIS
from ..fuzzy.compiled import engine_of, parameter_map_of
from ..fuzzy.tunable import Tunable
from ..fuzzy.type2 import refuse_type2
from ..plant.compiled import core_params
from ..plant.mujoco import MujocoRobot
from ..plant.robot import Robot, wheel_sine_disturbance

_REFERENCE_FIELDS = ("t", "x", "y", "theta", "v", "omega")
WINDOWS = ("after_first_update", "all_samples")
CELL_SCALES = ("linear", "log")
#: The lost-path thresholds' defaults (set, with why, in the core's ``fpid::LostPath``): [m], x the wheel-speed
#: limit, share of the samples.
LOST_DISTANCE = float(_core.lost_path_defaults["lost_distance"])
LOST_COMMAND_FACTOR = float(_core.lost_path_defaults["lost_command_factor"])
LOST_COMMAND_SHARE = float(_core.lost_path_defaults["lost_command_share"])


class LostThresholds(TypedDict):
    """The core's lost-path keywords (see :func:`simulate`)."""

    lost_distance: float
    lost_command_factor: float
    lost_command_share: float


def lost_thresholds(lost_distance: Any, lost_command_factor: Any, lost_command_share: Any) -> LostThresholds:
    """The core's lost-path keywords, each a real number (bool refused); the core checks their ranges (finite,
    > 0, a share at most 1) and names the key and the value."""
    for name, v in (("lost_distance", lost_distance), ("lost_command_factor", lost_command_factor),
                    ("lost_command_share", lost_command_share)):
        if not _checks.is_real(v):
            raise TypeError(f"{name} must be a number, got {_checks.shown(v)}")
    return LostThresholds(lost_distance=float(lost_distance), lost_command_factor=float(lost_command_factor),
                          lost_command_share=float(lost_command_share))


def reference_array(reference: Any) -> np.ndarray:
    """The ``(N+1, 6)`` array ``[t x y theta v omega]`` of a reference object.

    Parameters
    ----------
    reference : object or ndarray
        Any object with equal-length float arrays ``t, x, y, theta, v, omega`` as attributes, or an
        ``(N+1, 6)`` array.

    Returns
    -------
    ndarray, shape (N+1, 6)
    """
    if isinstance(reference, np.ndarray):
        a = _checks.float_array("reference", reference)
        if a.ndim != 2 or a.shape[1] != 6:
            raise ValueError(f"reference array must have shape (N+1, 6) [t x y theta v omega], got {a.shape}")
        _limits.check("samples", a.shape[0], "the number of reference samples")
        return np.ascontiguousarray(a)
    cols = []
    for name in _REFERENCE_FIELDS:
        if not hasattr(reference, name):
            raise TypeError(
                f"reference must have attributes {', '.join(_REFERENCE_FIELDS)}; "
                f"{type(reference).__name__} has no '{name}'"
            )
        c = _checks.float_array(f"reference.{name}", getattr(reference, name))
        if c.ndim != 1:
            raise ValueError(f"reference.{name} must be 1-d, got shape {c.shape}")
        cols.append(c)
    lengths = [c.shape[0] for c in cols]
    if len(set(lengths)) != 1:
        raise ValueError(
            "reference arrays must have equal lengths, got "
            + ", ".join(f"{n}={m}" for n, m in zip(_REFERENCE_FIELDS, lengths))
        )
    _limits.check("samples", lengths[0], "the number of reference samples")
    return np.column_stack(cols)


def _initial_pose(reference: Any, ref: np.ndarray, initial_pose: Any) -> np.ndarray:
    if initial_pose is None:
        initial_pose = getattr(reference, "initial_pose", None)
    if initial_pose is None:
        if ref.shape[0] == 0:
            raise ValueError("reference must have at least 2 samples, got 0")
        return ref[0, 1:4].copy()
    p = _checks.float_array("initial_pose", initial_pose)
    if p.shape != (3,):
        raise ValueError(f"initial_pose must be (x, y, theta), got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"initial_pose must be finite, got {p.tolist()}")
    return p


def _disturbance(disturbance: Any, t: np.ndarray) -> np.ndarray | None:
    if disturbance is None:
        return None
    if isinstance(disturbance, str):
        disturbance = _names.current("disturbance", disturbance, stacklevel=5)
        if disturbance != "wheel_sine":
            raise ValueError(f"disturbance must be None, 'wheel_sine', a callable or an array; got {disturbance!r}")
        disturbance = wheel_sine_disturbance
    if callable(disturbance):
        disturbance = disturbance(t)
    d = _checks.float_array("disturbance", disturbance)
    n = t.shape[0]
    if d.shape == (n,):
        d = np.column_stack([d, d])
    if d.shape != (n, 2):
        raise ValueError(f"disturbance must have shape ({n},) or ({n}, 2) [left, right], got {d.shape}")
    return np.ascontiguousarray(d)


def robot_for(robot: Robot | None, ref: np.ndarray) -> Robot:
    """``robot``, checked, or (None) the ideal robot at the reference's own step."""
    if robot is None:
        if ref.shape[0] < 2:
            raise ValueError(f"reference must have at least 2 samples, got {ref.shape[0]}")
        return Robot(dt=float((ref[-1, 0] - ref[0, 0]) / (ref.shape[0] - 1)))
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a fpid_core.Robot, got {type(robot).__name__}")
    robot.check_delay(ref.shape[0])
    return robot


def _core_controller(controller: Any) -> _core.Controller:
    if isinstance(controller, Controller):
        return core_of(controller)
    if isinstance(controller, _core.Controller):
        deprecated("passing a compiled core controller is deprecated and will be refused in fpid {removed_in}; pass "
                   "FuzzyPID, PID or Kanayama", "0.3", stacklevel=3)
        return controller
    raise TypeError(f"controller must be a fpid_core controller (FuzzyPID, PID, Kanayama), got {type(controller).__name__}")


@dataclass(frozen=True)
class SimulationResult:
    """The records and metrics of one rollout.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times [s]; ``n = N + 1`` unless the rollout diverged.
    pose : ndarray, shape (n, 3)
        True robot pose ``(x, y, theta)``.
    measured_pose : ndarray, shape (n, 3)
        What the controller saw (``pose`` plus measurement noise).
    reference_pose : ndarray, shape (n, 3)
    error : ndarray, shape (n, 3)
        ``x_r - x``, ``y_r - y``, ``wrap(theta_r - theta)`` (global frame, true pose).
    commanded : ndarray, shape (n, 2)
        Controller output ``(vL, vR)`` [m/s].
    applied : ndarray, shape (n, 2)
        Wheel speeds integrated: after delay, saturation, slip / radius scaling and disturbance.
    saturated : ndarray of bool, shape (n,)
    diverged : bool
    diverged_at : int or None
        Index of the first bad sample.
    lost : bool
        The run lost the path (see the module notes); a diverged run is lost.
    metrics : dict
        ``{"after_first_update": {...}, "all_samples": {...}}``, see the module notes.
    robot : Robot or MujocoRobot
    """

    t: np.ndarray
    pose: np.ndarray
    measured_pose: np.ndarray
    reference_pose: np.ndarray
    error: np.ndarray
    commanded: np.ndarray
    applied: np.ndarray
    saturated: np.ndarray
    diverged: bool
    diverged_at: int | None
    lost: bool
    metrics: dict[str, dict[str, float]]
    robot: Robot | MujocoRobot

    @property
    def x(self) -> np.ndarray:
        return self.pose[:, 0]

    @property
    def y(self) -> np.ndarray:
        return self.pose[:, 1]

    @property
    def theta(self) -> np.ndarray:
        return self.pose[:, 2]

    @property
    def wheel_angular_speed(self) -> np.ndarray:
        """Applied wheel angular speeds ``(omega_L, omega_R)`` [rad/s] = applied / wheel_radius."""
        return self.robot.wheel_angular_speed(self.applied)

    def mse(self, window: str = "after_first_update") -> tuple[float, float, float]:
        """``(mse_x, mse_y, mse_theta)`` on ``window`` ("after_first_update" or "all_samples")."""
        m = self.metrics[_window(window)]
        return m["mse_x"], m["mse_y"], m["mse_theta"]


def simulate(
    reference: Any,
    controller: Controller,
    robot: Robot | MujocoRobot | None = None,
    initial_pose: Any = None,
    disturbance: Any = None,
    *,
    runaway_bound: float = 1e6,
    lost_distance: float = LOST_DISTANCE,
    lost_command_factor: float = LOST_COMMAND_FACTOR,
    lost_command_share: float = LOST_COMMAND_SHARE,
) -> SimulationResult:
    """Run one closed-loop rollout (C++; the GIL is released).

    Parameters
    ----------
    reference : object
        Equal-length float arrays ``t, x, y, theta, v, omega`` as attributes (e.g.
        :class:`fpid_core.trajectories.Reference`) or an ``(N+1, 6)`` array. ``t`` must be uniform with the
        robot's ``dt``.
    controller : FuzzyPID, PID or Kanayama
        Not modified: the rollout runs on a private copy, reset at the start.
    robot : Robot or MujocoRobot, optional
        Default ``Robot(dt=<reference step>)``. A :class:`~fpid_core.plant.MujocoRobot` (the ``[physics]``
        extra) runs the loop on its dynamic model instead (:mod:`fpid_core.rollout.dynamic`), in Python.
    initial_pose : array_like, shape (3,), optional
        Start pose; default ``reference.initial_pose`` if the reference has one, else its first sample.
    disturbance : None, "wheel_sine", callable or array_like, optional
        Additive wheel-speed disturbance [m/s]: an array of shape ``(N+1, 2)`` ``[left, right]`` or
        ``(N+1,)`` (both wheels), a callable ``f(t) -> array`` evaluated at the reference times, or
        ``"wheel_sine"`` for the paper's ``0.1 sin(2 t)`` on both wheels (0.1 spelled it ``"paper"``).
    runaway_bound : float, optional
        ``|x|``, ``|y|`` or ``|theta|`` above it counts as divergence. Default 1e6.
    lost_distance : float, optional
        [m] How far the position error may grow above its value at the start before the run is lost. Default 0.5.
    lost_command_factor : float, optional
        A command above this many times ``robot.wheel_speed_limit`` counts as runaway. Default 5.
    lost_command_share : float, optional
        The run is lost when more than this share of its samples command a runaway speed. Default 0.05.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        Non-finite or mismatched reference arrays, non-monotone time, a time step other than ``robot.dt``,
        a bad initial pose or disturbance shape, a lost-path threshold not finite and > 0 (a share above 1).
    """
    ref = reference_array(reference)
    rob = robot if isinstance(robot, MujocoRobot) else robot_for(robot, ref)
    p0 = _initial_pose(reference, ref, initial_pose)
    dist = _disturbance(disturbance, ref[:, 0])
    bound = _checks.magnitude("runaway_bound", runaway_bound)
    lost = lost_thresholds(lost_distance, lost_command_factor, lost_command_share)
    if isinstance(rob, MujocoRobot):
        from .dynamic import rollout

        return rollout(ref, controller, rob, p0, dist, bound, lost)
    d = _core.simulate(ref, _core_controller(controller), core_params(rob), p0, dist, bound, **lost)
    return SimulationResult(
        t=d["t"],
        pose=d["pose"],
        measured_pose=d["measured_pose"],
        reference_pose=d["reference_pose"],
        error=d["error"],
        commanded=d["commanded"],
        applied=d["applied"],
        saturated=d["saturated"],
        diverged=bool(d["diverged"]),
        diverged_at=d["diverged_at"],
        lost=bool(d["lost"]),
        metrics=_names.WindowMetrics({w: dict(d["metrics"][w]) for w in WINDOWS}),
        robot=rob,
    )


@dataclass(frozen=True)
class Scenario:
    """One case of a tuning cost.

    Parameters
    ----------
    reference : object
        As for :func:`simulate`.
    initial_pose : array_like, optional
        Default as for :func:`simulate`.
    disturbance : None, "wheel_sine", callable or array_like, optional
        As for :func:`simulate`.
    weight : float, optional
        Multiplies this scenario's cost. Default 1.
    robot : Robot, optional
        The robot this scenario runs on, e.g. one with a delay or a radius mismatch a tuning should survive
        (same ``dt`` as the cost's robot). None (default): the cost's robot.
    """

    reference: Any
    initial_pose: Any = None
    disturbance: Any = None
    weight: float = 1.0
    robot: Any = None

    def __post_init__(self) -> None:
        if self.robot is not None and not isinstance(self.robot, Robot):
            raise TypeError(f"scenario robot must be a fpid_core.Robot or None, got {type(self.robot).__name__}")

    def core(self) -> tuple:
        """What the core's population cost takes: :meth:`sampled`, plus this scenario's robot if it has one."""
        return self.sampled() + (() if self.robot is None else (core_params(self.robot),))

    def sampled(self) -> tuple:
        """``(reference array, start pose, disturbance samples or None, weight)``, each checked: what the core runs."""
        ref = reference_array(self.reference)
        w = self.weight
        if isinstance(w, bool) or not isinstance(w, (int, float, np.integer, np.floating)) or not (
            math.isfinite(w) and w >= 0
        ):
            raise ValueError(f"scenario weight must be a finite number >= 0, got {_checks.shown(w)}")
        return (ref, _initial_pose(self.reference, ref, self.initial_pose), _disturbance(self.disturbance, ref[:, 0]), float(w))


def as_scenarios(reference: Any, initial_pose: Any, disturbance: Any) -> list[Scenario]:
    """The scenarios a ``reference`` argument names: one plain reference (with its start and disturbance), a
    :class:`Scenario`, or a sequence of either."""
    if isinstance(reference, Scenario):
        scenarios = [reference]
    elif isinstance(reference, (list, tuple)):
        if not reference:
            raise ValueError("reference must be a reference, a Scenario or a non-empty sequence of them")
        scenarios = [s if isinstance(s, Scenario) else Scenario(s) for s in reference]
    else:
        return [Scenario(reference, initial_pose, disturbance)]
    if initial_pose is not None or disturbance is not None:
        raise ValueError("initial_pose and disturbance apply to a single plain reference; put them in each Scenario")
    return scenarios


def _weight(name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a number, got {_checks.shown(v)}")
    if not (math.isfinite(v) and v >= 0):
        raise ValueError(f"{name} must be finite and >= 0, got {_checks.shown(v)}")
    return float(v)


@dataclass(frozen=True)
class PopulationOutcome:
    """What a population's rows did: their costs and, per row and scenario (in the cost's order), the lost-path
    quantities of :func:`simulate` (window all_samples).

    Attributes
    ----------
    cost : ndarray, shape (n,)
    diverged, lost : ndarray of bool, shape (n, n_scenarios)
    max_position_error : ndarray, shape (n, n_scenarios)
        [m]; ``inf`` for a diverged rollout.
    over_limit_commands : ndarray of int, shape (n, n_scenarios)
    """

    cost: np.ndarray
    diverged: np.ndarray
    lost: np.ndarray
    max_position_error: np.ndarray
    over_limit_commands: np.ndarray


class PopulationCost:
    """A prepared population cost: scenarios converted once, then called with one gain matrix per generation.

    ``cost = sum_s weight_s (w_x mse_x + w_y mse_y + w_theta mse_theta + smoothness TV + effort E)`` on
    ``window``; a diverged scenario contributes ``weight_s * divergence_cost``, and one that lost the path
    ``weight_s * lost_cost`` on top of its ordinary cost when that is given. Every candidate runs in C++
    on its own controller copy, rows handed out one at a time to the core's persistent worker threads (GIL
    released): the costs are bit-identical for any thread count and equal to :func:`simulate` run row by row.

    Parameters
    ----------
    reference : object, Scenario, or sequence of them
        One reference (with ``initial_pose`` and ``disturbance`` below) or several scenarios summed, e.g.
        ``[Scenario(infinity), Scenario(infinity, (0.69, -0.02, pi/2), "wheel_sine")]`` to tune on the nominal
        and the robustness case together.
    robot : Robot, optional
        Default ``Robot(dt=<step of the first reference>)``.
    controller : FuzzyPID, PID or Kanayama, optional
        The structure (FIS, error frame, feed-forward) whose gains are replaced by each row; its own gains
        are ignored. Default ``FuzzyPID`` with the paper FLC, robot-frame errors, no feed-forward.
    initial_pose, disturbance : optional
        For a single ``reference`` that is not a Scenario; as for :func:`simulate`.
    window : {"after_first_update", "all_samples"}, optional
        MSE window (see the module notes). Default "after_first_update".
    weights : (float, float, float), optional
        ``(w_x, w_y, w_theta)``, each >= 0. Default ``(1, 1, 1)``: ``mse_path``.
    smoothness : float, optional
        Weight on the total variation of the wheel commands (>= 0). Default 0.
    effort : float, optional
        Weight on the control effort (>= 0). Default 0.
    divergence_cost : float, optional
        Cost of a diverged scenario (times its weight). Default ``+inf``; a large finite value suits
        optimizers that average costs.
    lost_cost : float or None, optional
        Added to the cost of a scenario whose rollout lost the path without diverging (times its weight;
        >= 0, ``inf`` allowed): a penalty, not a replacement, so candidates that all lose the path somewhere
        stay ranked by their ordinary costs. Default None: nothing added, the costs of fpid before lost paths
        were detected.
    runaway_bound, lost_distance, lost_command_factor, lost_command_share : float, optional
        As for :func:`simulate`.
    threads : int or None, optional
        Worker threads; None uses all cores.
    cell_scale : {"linear", "log"}, optional
        ``"log"``: each cell enters as ``log(w_c mse_c)`` instead of ``w_c mse_c`` (a zero weight drops it),
        so halving a cell gains the same however small it already is; with ``w_c = 1 / paper_c`` the cost is
        the sum of the log ratios to the paper. Default "linear".
    tunable : Tunable, optional
        Tune the controller's fuzzy system too (:func:`fpid_core.fuzzy.tunable` of it): each row is then the
        gains followed by the Tunable's coordinates (:attr:`n_columns`), and each candidate's FLC is the
        controller's with those coordinates applied, changed in place in C++ (nothing is compiled per
        candidate); its cost equals that of a controller built on ``tunable.apply(coordinates)``, to the bit.
        The controller must be a FuzzyPID whose six blocks share one system.
    """

    def __init__(
        self,
        reference: Any,
        robot: Robot | None = None,
        *,
        controller: Controller | None = None,
        initial_pose: Any = None,
        disturbance: Any = None,
        window: str = "after_first_update",
        weights: Sequence[float] = (1.0, 1.0, 1.0),
        smoothness: float = 0.0,
        effort: float = 0.0,
        divergence_cost: float = math.inf,
        lost_cost: float | None = None,
        runaway_bound: float = 1e6,
        lost_distance: float = LOST_DISTANCE,
        lost_command_factor: float = LOST_COMMAND_FACTOR,
        lost_command_share: float = LOST_COMMAND_SHARE,
        threads: int | None = None,
        cell_scale: str = "linear",
        tunable: Tunable | None = None,
    ) -> None:
        if cell_scale not in CELL_SCALES:
            raise ValueError(f"cell_scale must be one of {', '.join(CELL_SCALES)}, got {cell_scale!r}")
        self.cell_scale = cell_scale
        self.scenarios = tuple(as_scenarios(reference, initial_pose, disturbance))
        core_scenarios = [s.core() for s in self.scenarios]
        self.robot = robot_for(robot, core_scenarios[0][0])
        for k, (s, c) in enumerate(zip(self.scenarios, core_scenarios)):
            (s.robot or self.robot).check_delay(c[0].shape[0], f"scenario {k}'s robot")
        self.controller = FuzzyPID(np.zeros(24)) if controller is None else controller
        try:
            w = tuple(weights)
        except TypeError:
            raise TypeError(f"weights must be a sequence (w_x, w_y, w_theta), got {weights!r}") from None
        if len(w) != 3:
            raise ValueError(f"weights must be (w_x, w_y, w_theta), got {len(w)} values")
        self.weights = tuple(_weight(n, v) for n, v in zip(("weight_x", "weight_y", "weight_theta"), w))
        self.window = _window(window)
        self.smoothness = _weight("smoothness", smoothness)
        self.effort = _weight("effort", effort)
        # A negative cost would make the tuner prefer controllers that diverge.
        self.divergence_cost = _checks.magnitude("divergence_cost", divergence_cost,
                                                 why=" (inf: a diverged candidate is never chosen)")
        self.lost_cost = None if lost_cost is None else _checks.magnitude("lost_cost", lost_cost)
        self.runaway_bound = _checks.magnitude("runaway_bound", runaway_bound)
        self.lost = lost_thresholds(lost_distance, lost_command_factor, lost_command_share)
        self.threads = _threads(threads)
        self.tunable = tunable
        flc = _flc_tuning(self.controller, tunable)
        self._core = _core.PopulationCost(
            core_scenarios,
            _core_controller(self.controller),
            core_params(self.robot),
            window=self.window,
            weights=list(self.weights),
            smoothness=self.smoothness,
            effort=self.effort,
            divergence_cost=self.divergence_cost,
            runaway_bound=self.runaway_bound,
            threads=self.threads,
            log_cells=self.cell_scale == "log",
            lost_cost=self.lost_cost,
            **self.lost,
            **flc,
        )

    @property
    def n_gains(self) -> int:
        """The controller's gains: the first columns of a row."""
        return self.controller.n_gains

    @property
    def n_columns(self) -> int:
        """Columns the gain matrix must have: the gains, then the Tunable's coordinates if any."""
        return int(self._core.n_columns)

    def __call__(self, gains: Any, threads: int | None = None) -> np.ndarray:
        """Costs of the rows of ``gains`` (shape ``(n, n_gains)``), shape ``(n,)``.

        ``threads`` overrides the value given at construction.
        """
        return self._core(self._rows(gains), -1 if threads is None else _threads(threads))

    def _rows(self, gains: Any) -> np.ndarray:
        g = _checks.float_array("gains", gains)
        if g.ndim == 1 and g.shape[0] == self.n_columns:
            raise ValueError(
                f"gains must have shape (n, {self.n_columns}); got a single row of shape {g.shape} (use gains[None, :])"
            )
        return g

    def outcomes(self, gains: Any, threads: int | None = None) -> PopulationOutcome:
        """The costs of the rows of ``gains``, as :meth:`__call__` gives them, and what each row did on each
        scenario: diverged, lost, peak position error, runaway commands (:class:`PopulationOutcome`).

        A scenario of weight 0 is rolled out here too: its outcome is reported, its cost still adds nothing.
        """
        d = self._core.outcomes(self._rows(gains), -1 if threads is None else _threads(threads))
        return PopulationOutcome(cost=d["cost"], diverged=d["diverged"], lost=d["lost"],
                                 max_position_error=d["max_position_error"],
                                 over_limit_commands=d["over_limit_commands"])

    def _batch_objective(self) -> Any:
        """Native-objective protocol of :mod:`fpid_core.optimize`: the optimizers evaluate this cost in C++
        without the GIL (pass the PopulationCost itself as ``fun``)."""
        return self._core._batch_objective()


def _flc_tuning(controller: Any, tunable: Tunable | None) -> dict[str, Any]:
    # The core's flc / flc_map arguments: the controller's one system, compiled as the controller compiles it.
    if tunable is None:
        return {}
    if not isinstance(tunable, Tunable):
        raise TypeError(f"tunable must be a Tunable (fpid_core.fuzzy.tunable), got {type(tunable).__name__}")
    if not isinstance(controller, FuzzyPID):
        raise TypeError(f"tunable needs a FuzzyPID controller (its fuzzy system), got {type(controller).__name__}")
    fis = controller.fis
    refuse_type2(fis, "PopulationCost(tunable=...)")
    if not isinstance(fis, FIS):
        raise ValueError("tunable needs a FuzzyPID whose six blocks share one fuzzy system; this one has six")
    return {"flc": engine_of(fis, controller.samples, controller.sampling), "flc_map": parameter_map_of(tunable, fis)}


def evaluate_population(
    reference: Any,
    gains: Any,
    robot: Robot | None = None,
    *,
    controller: Controller | None = None,
    initial_pose: Any = None,
    disturbance: Any = None,
    window: str = "after_first_update",
    weights: Sequence[float] = (1.0, 1.0, 1.0),
    smoothness: float = 0.0,
    effort: float = 0.0,
    divergence_cost: float = math.inf,
    lost_cost: float | None = None,
    runaway_bound: float = 1e6,
    lost_distance: float = LOST_DISTANCE,
    lost_command_factor: float = LOST_COMMAND_FACTOR,
    lost_command_share: float = LOST_COMMAND_SHARE,
    threads: int | None = None,
    cell_scale: str = "linear",
    outcomes: bool = False,
) -> np.ndarray | PopulationOutcome:
    """Costs of many gain vectors (an optimizer's population), each a full closed-loop rollout per scenario.

    A one-shot :class:`PopulationCost`; build one of those instead when calling repeatedly (it converts the
    scenarios once).

    Parameters
    ----------
    reference : object, Scenario, or sequence of them
        See :class:`PopulationCost`.
    gains : array_like, shape (n, controller.n_gains)
        One row per candidate; for the default FuzzyPID, 24 block-major gains (see
        :class:`fpid_core.controllers.FuzzyPID`).
    robot : Robot, optional
        Default ``Robot(dt=<step of the first reference>)``.
    **options
        ``controller``, ``initial_pose``, ``disturbance``, ``window``, ``weights``, ``smoothness``, ``effort``,
        ``divergence_cost``, ``lost_cost``, ``runaway_bound``, ``lost_distance``, ``lost_command_factor``,
        ``lost_command_share``, ``threads``, ``cell_scale``: see :class:`PopulationCost`. The default cost is
        ``mse_x + mse_y + mse_theta`` on the paper window.
    outcomes : bool, optional
        True: return a :class:`PopulationOutcome` (the costs and, per row and scenario, whether it was lost).

    Returns
    -------
    ndarray, shape (n,), or PopulationOutcome
    """
    cost = PopulationCost(
        reference,
        robot,
        controller=controller,
        initial_pose=initial_pose,
        disturbance=disturbance,
        window=window,
        weights=weights,
        smoothness=smoothness,
        effort=effort,
        divergence_cost=divergence_cost,
        lost_cost=lost_cost,
        runaway_bound=runaway_bound,
        lost_distance=lost_distance,
        lost_command_factor=lost_command_factor,
        lost_command_share=lost_command_share,
        threads=threads,
        cell_scale=cell_scale,
    )
    return cost.outcomes(gains) if outcomes else cost(gains)


def _window(window: Any) -> str:
    window = _names.current("window", window, stacklevel=4)
    if not isinstance(window, str) or window not in WINDOWS:
        raise ValueError(f"window must be one of {', '.join(WINDOWS)}; got {window!r}")
    return window


__all__ = ["LOST_COMMAND_FACTOR", "LOST_COMMAND_SHARE", "LOST_DISTANCE", "WINDOWS", "PopulationCost", "PopulationOutcome", "Scenario", "SimulationResult", "evaluate_population", "reference_array", "simulate"]
