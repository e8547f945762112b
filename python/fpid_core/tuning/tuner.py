"""Closed-loop tuning of a tracking controller: one call from a reference (or several scenarios) to tuned gains.

:func:`tune` builds one :class:`~fpid_core.PopulationCost` per scenario (every candidate is a full rollout, in
C++, on ``threads`` threads, the GIL released, a whole generation per call), runs the recipe's stages of the
firefly algorithm or the PSO of :mod:`fpid_core.optimize` on their sum, and returns a
:class:`TuneResult`: the best gains, their cost, the best cost per generation, the evaluation count, the
time, why it stopped, and every setting needed to run it again.

How it searches is a recipe (:mod:`fpid_core.recipes`): ``tune(reference)`` follows ``"default"`` (mirrored
gains, log bounds, feed-forward, a tuned Kanayama base, firefly then PSO, nominal plus offset start and drawn
conditions), whatever else is passed; ``recipe="literal"`` is the paper-literal run. After tuning, a quality
check (``compare_baseline``) warns when the result diverges, saturates, chatters or is clearly worse than a
small Kanayama baseline.

Long runs: a progress bar on stderr (on by default when stderr is a terminal), Ctrl-C returns the best
result so far (``message == "interrupted"``), ``checkpoint="run.json"`` writes where the search stands every
``checkpoint_every`` generations (the stage running, its optimizer's complete state, the stages that ended;
atomically: a crash never leaves a half-written file), and ``resume="run.json"`` continues such a run, of any
recipe, to a result identical bit for bit (``x``, ``fun``, ``history``) to the uninterrupted one. A checkpoint
records the settings, seed and package version it belongs to; resuming with anything else raises ValueError.

The run itself is a :class:`~.run.Tuning` (the paper's runner builds one too). The search boxes: :mod:`.bounds`;
each job of a run has its module (:mod:`.settings`, :mod:`.records`,
:mod:`.cost`, :mod:`.staged`, :mod:`.checkpoint`, :mod:`.progress`, :mod:`.result`, :mod:`.quality`).
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Sequence
from typing import Any, Callable

from .. import _checks
from ..control.kinds import KINDS
from ..plant.robot import Robot
from ..rollout.simulate import Scenario, robot_for
from . import fis_tuning, quality
from .bounds import resolve_bounds
from .checkpoint import Checkpoints, carried_base
from .conditions import draw_records, is_drawn
from .options import flag
from .recipes import Recipe
from .records import controller_settings, offset_record, record_kind, reference_array, scenario_records
from .result import TuneResult
from .run import Tuning
from .settings import effective_recipe, run_options

__all__ = ["tune"]


def tune(
    reference: Any,
    controller: Any = "fuzzy_pid",
    optimizer: str | None = None,
    bounds: Any = None,
    seed: int = 0,
    *,
    recipe: str | Recipe | None = None,
    compare_baseline: bool = True,
    robot: Robot | None = None,
    initial_pose: Any = None,
    disturbance: Any = None,
    error_frame: str | None = None,
    feedforward: bool | None = None,
    anti_windup: str | None = None,
    tracking_time: float | None = None,
    lateral_gain: float | None = None,
    kanayama_base: Any = None,
    observer_gain: float | None = None,
    observer_lead: bool | None = None,
    integral_leak: float | None = None,
    integral_band: float | None = None,
    fis: Any = None,
    samples: int | None = None,
    sampling: str | None = None,
    window: str | None = None,
    weights: Sequence[float] | None = None,
    smoothness: float | None = None,
    effort: float | None = None,
    divergence_cost: float | None = None,
    runaway_bound: float | None = None,
    lost_cost: float | None = None,
    threads: int | None = None,
    progress: bool | None = None,
    callback: Callable | None = None,
    checkpoint: str | os.PathLike | None = None,
    checkpoint_every: int = 10,
    resume: str | os.PathLike | None = None,
    tune: Sequence[str] = ("gains",),
    tunable: Any = None,
    **optimizer_options: Any,
) -> TuneResult:
    """Tune a tracking controller's gains on one reference or several scenarios, in C++.

    Parameters
    ----------
    reference : Reference, Scenario or sequence of them
        One reference (with ``initial_pose`` / ``disturbance`` below), or several :class:`~fpid_core.Scenario`
        whose weighted costs are summed, e.g. the nominal and the robustness case of the paper at once::

            [Scenario(infinity()), Scenario(infinity(), ROBUST_START["infinity"], "wheel_sine")]
    controller : str or a controller object
        A registered kind (:data:`fpid_core.control.KINDS`: "fuzzy_pid", "pid", "kanayama", ...) or a controller
        object of one. The structure to tune: the paper's 24-gain fuzzy PI+PD (:class:`~fpid_core.FuzzyPID`), the 18-gain
        linear PID with the same loops, or Kanayama's 3 gains. A controller object gives the structure
        (its gains are ignored).
    optimizer : {"firefly", "pso"} or None
        :func:`fpid_core.optimize.firefly` (the paper's) or :func:`fpid_core.optimize.pso`: one run of it
        (with the optimizer options below, the optimizer's defaults otherwise) replaces the recipe's stages;
        the rest of the recipe stays. None: the recipe's stages.
    bounds : None, array_like of shape (n_gains, 2), or dict
        The search box, on the controller's own gains (it replaces the recipe's box and parametrisation; the
        rest of the recipe stays). None: the recipe's (for "literal", the prototype's box per kind). A dict maps
        gain names (``"Ke_x_L"``, see :data:`~fpid_core.controllers.FUZZY_PID_GAIN_NAMES`) or gain kinds
        applying to every block (``"Ke"``, ``"alpha"``, ``"kp"``) to ``(lower, upper)``; unnamed gains keep
        their defaults. With a tuned Kanayama base it is the correction's box; the law is searched in the
        recipe's.
    recipe : {"default", "literal", "protocol"}, Recipe or None, optional
        How to search (:mod:`fpid_core.recipes`): parametrisation, bounds, feed-forward, optimizer stages,
        cost. None (default): ``"default"``, whatever else is given (fpid 0.2 switched to ``"literal"``
        when an optimizer, bounds, an optimizer option, a checkpoint or a resume was given; pass
        ``recipe="literal"`` for that run). Explicit arguments override the recipe: ``optimizer`` replaces
        its stages by one run, optimizer options (``n``, ``generations``, ...) apply to every stage whose
        optimizer takes them, ``bounds`` sets the box on the full gains, ``feedforward`` and the cost options
        replace its own (an explicit ``smoothness`` is the raw weight). ``result.recipe`` is the recipe with
        every override.
    compare_baseline : bool, optional
        After tuning, check the result (default True) and warn (``UserWarning``, and ``result.warnings``)
        when it diverges, when its commands sit at the wheel-speed limit in more than
        :data:`~.quality.SATURATION_SHARE` of the samples, when their total variation exceeds
        :data:`~.quality.CHATTER_K` times the reference wheel speeds' own, or when its ``mse_path`` exceeds
        :data:`~.quality.WORSE_FACTOR` times that of a Kanayama controller tuned on the same scenarios and
        robot with :data:`~.quality.BASELINE_RECIPE` (plus :data:`~.quality.WORSE_FLOOR`), both measured by
        ``mse_path`` summed over the scenarios. False skips the check (and its cost: one small Kanayama
        tuning).
    seed : int, numpy.random.Generator or None, optional
        The optimizer's seed (default 0; the same seed gives the same result bit for bit, for any
        ``threads``). None draws a fresh one; the seed used is ``result.seed``.
    robot : Robot, optional
        Default ``Robot(dt=<step of the first reference>)``.
    initial_pose, disturbance : optional
        For a single plain ``reference``, as for :func:`fpid_core.simulate`.
    error_frame, feedforward, anti_windup, tracking_time, lateral_gain, kanayama_base, observer_gain, \
    observer_lead, integral_leak, integral_band, fis, samples, sampling : optional
        Controller structure (see :class:`~fpid_core.FuzzyPID`; "pid" takes all but the last three).
        Defaults: robot frame, the paper FLC, 101 linspace samples, and the recipe's feed-forward,
        anti-windup, lateral coupling and Kanayama base. ``kanayama_base="tuned"`` tunes Kanayama's law first
        (the same scenarios, recipe, robot and seed; ``result.settings["kanayama_base_tuning"]`` keeps its
        cost and evaluations), then the controller as a correction on top of it; the correction is dropped
        (all gains zero: the law alone) unless it costs less than the law alone in training and, when the
        recipe's conditions ask for it (``validation``), on fresh scenarios of the family
        (:mod:`fpid_core.tuning.correction`). A Ctrl-C or a callback's stop while the law is tuned returns the
        law's own result.
    window, weights, smoothness, effort, divergence_cost, runaway_bound, lost_cost : optional
        Cost options of :class:`~fpid_core.PopulationCost`; None: the recipe's (for "literal": ``mse_x + mse_y
        + mse_theta`` on the paper window, 1e3 for a rollout that diverges or passes 1e3 m / rad).
    threads : int or None, optional
        Rollout threads (None: all cores). Does not change the result.
    progress : bool or None, optional
        Progress bar on stderr; None (default): on when stderr is a terminal.
    callback : callable, optional
        ``callback(intermediate)`` after every generation (``x``, ``fun``, ``nit``, ``nfev``, ``state``);
        returning True stops the run (``message == "stopped by callback"``). In a staged recipe the
        intermediate is the current stage's (``x`` in its searched coordinates, ``nit`` and ``nfev`` counted
        within the stage).
    checkpoint : path, optional
        JSON file to write where the search stands to, every ``checkpoint_every`` generations of a stage and
        when the run ends (also on Ctrl-C), atomically: the stage running with its optimizer's complete state and
        the stages that ended (a single optimizer run is a one-stage recipe). With
        ``kanayama_base="tuned"`` the file holds the law's search, then the correction's with the law's result.
    checkpoint_every : int, optional
        Generations between checkpoints (default 10).
    resume : path, optional
        A checkpoint of a run with the same settings, seed and fpid version: the run continues from it, in the
        stage it was in (the stages before it are read back, not searched again), and ends exactly as the
        uninterrupted run (x, fun, history bit for bit). May be the same file as ``checkpoint``.
    tune : sequence of {"gains", "mf", "rules"}, optional
        What to tune: the gains (always), and with ``"mf"`` / ``"rules"`` the FuzzyPID's fuzzy system too, in
        the same search (:mod:`fpid_core.tuning.fis_tuning`): every candidate is the gains plus the system's
        coordinates, its FLC changed in place in C++. Default ``("gains",)``.
    tunable : Tunable, optional
        The fuzzy system's search space (:func:`fpid_core.fuzzy.tunable` of the controller's FIS). Default for
        ``"mf"``: every set, Gaussian variables symmetric with one sigma; for ``"rules"``: every consequent.
        ``result.fis`` is the tuned system, and the result's controller runs it.
    **optimizer_options
        Each goes to every stage of the recipe whose optimizer takes it, in place of the stage's own (with
        ``optimizer``, to its one run); an option neither gives takes the optimizer's default: for "firefly"
        ``n`` (20), ``generations`` (1000), ``alpha`` (0.5), ``beta_min`` (0.2), ``beta0`` (1), ``gamma`` (1),
        ``alpha_decay`` (1e-4 / 0.9),
        ``normalized_distance`` (False, Yang's raw distances; True measures them on the bound-normalised box
        so that ``gamma`` means the same for every gain), ``max_evals`` (None); for "pso" ``n``,
        ``generations``, ``chi``, ``c1``, ``c2``, ``velocity_clamp``, ``max_evals``.

    Returns
    -------
    TuneResult

    Raises
    ------
    ValueError, TypeError
        For unknown controller / optimizer / recipe / option names, bounds of the wrong shape, non-finite or with
        lower >= upper, bad option values or types (the message names the parameter), or a checkpoint that
        is corrupt or belongs to another run.

    Notes
    -----
    Ctrl-C during the run returns the best result so far with ``message == "interrupted"`` (and writes a
    last checkpoint when ``checkpoint`` is set); it is checked once per generation.

    Examples
    --------
    >>> import fpid_core
    >>> from fpid_core.trajectories import infinity
    >>> res = fpid_core.tune(infinity(duration=10), n=6, generations=3, progress=False, compare_baseline=False)
    >>> res.recipe.name, [st["generations"] for st in res.recipe.stages], res.x.shape
    ('default', [3, 3], (24,))
    >>> fpid_core.tune(infinity(duration=10), recipe="literal", n=6, generations=3, progress=False,
    ...                compare_baseline=False).nfev
    18
    """
    t_start = time.perf_counter()
    rec = effective_recipe(
        recipe, optimizer, optimizer_options,
        {"window": window, "weights": weights, "smoothness": smoothness, "effort": effort,
         "divergence_cost": divergence_cost, "runaway_bound": runaway_bound, "lost_cost": lost_cost},
    )
    flag("compare_baseline", compare_baseline)
    show, checkpoint_every = run_options(progress, callback, checkpoint_every, checkpoint, resume)
    loops, structure = _loop_structure(controller, rec, {
        "feedforward": feedforward, "anti_windup": anti_windup, "tracking_time": tracking_time,
        "lateral_gain": lateral_gain, "kanayama_base": kanayama_base, "observer_gain": observer_gain,
        "observer_lead": observer_lead, "integral_leak": integral_leak, "integral_band": integral_band})
    seed = _checks.seed(seed)
    base = None
    checkpoints = Checkpoints(checkpoint, checkpoint_every, resume)
    if loops and structure["kanayama_base"] == "tuned":
        # Two searches, one checkpoint file: the law's checkpoints are a Kanayama run's; the correction's carry
        # the law's result, so a resume in the correction takes it from there instead of tuning the law again.
        base = None if resume is None else carried_base(resume)
        if base is None:
            law = _tune(reference, "kanayama", seed=seed, recipe=rec, robot=robot, initial_pose=initial_pose,
                        disturbance=disturbance, threads=threads, progress=progress, callback=callback,
                        compare_baseline=False, checkpoint=checkpoint, checkpoint_every=checkpoint_every,
                        resume=resume)
            if law.message in ("interrupted", "stopped by callback"):
                # The best so far, the law alone, which the correction would have started from; its checkpoint
                # continues the law's search.
                return law
            base = {"x": [float(v) for v in law.x], "fun": law.fun, "nfev": law.nfev, "elapsed": law.elapsed}
            checkpoints = Checkpoints(checkpoint, checkpoint_every)  # the correction starts afresh
        checkpoints = dataclasses.replace(checkpoints, carried={"kanayama_base": base})
        structure["kanayama_base"] = tuple(base["x"])
    ctrl = controller_settings(
        controller, {"error_frame": error_frame, **structure, "fis": fis, "samples": samples,
                     "sampling": sampling},
    )
    rec, records, rob, judge = _scenarios(reference, initial_pose, disturbance, robot, rec, bounds, ctrl, seed)
    run = Tuning(rec, records, rob, ctrl, seed, what=fis_tuning.what_to_tune(tune), tunable=tunable, judge=judge)
    result = run.run(threads=threads, show=show, callback=callback, checkpoints=checkpoints, base=base,
                     t_start=t_start)
    if compare_baseline and result.message != "interrupted":
        result = quality.checked(result, rec, threads, stacklevel=2)
    return result


def _loop_structure(controller: Any, rec: Recipe, given: dict[str, Any]) -> tuple[bool, dict[str, Any]]:
    """Whether ``controller`` is a kind with the loop structure (a correction on Kanayama's law among it), and
    its structure: such a kind takes the recipe's choices where ``given`` (tune's arguments) leaves them None."""
    loops = isinstance(controller, str) and "kanayama_base" in getattr(KINDS.get(controller), "structure", ())
    if not loops:
        return False, given
    structure = {k: getattr(rec, k) if v is None else v for k, v in given.items()}
    if not structure["feedforward"] and given["kanayama_base"] is None:
        structure["kanayama_base"] = None  # nothing fed forward, so no law to correct
    return True, structure


def _scenarios(reference: Any, initial_pose: Any, disturbance: Any, robot: Any, rec: Recipe, bounds: Any,
               ctrl: dict[str, Any], seed: Any) -> tuple[Recipe, list[dict[str, Any]], Any, Any]:
    """The scenario records a run trains on (the given ones; for a plain reference also the recipe's offset start
    and drawn family), the robot, the recipe with ``bounds`` applied, and the family a correction is judged on."""
    plain = not isinstance(reference, (Scenario, list, tuple))
    records = scenario_records(reference, initial_pose, disturbance)
    rob = robot_for(robot, reference_array(records[0]))
    if bounds is not None:
        rec = rec.replace(parametrization="full", bounds=resolve_bounds(bounds, record_kind(ctrl), rob).tolist())
    if plain and rec.offset_start is not None:
        records.append(offset_record(records[0], rec.offset_start, rec.offset_weight))
    if plain and rec.conditions is not None:
        records += draw_records(rec.conditions, records[0], rob, seed)
    # A correction is judged on the family when the family was trained on: drawn here, or drawn by the run a
    # rerun repeats.
    trained = plain or any(is_drawn(r["name"]) for r in records)
    judge = (rec.conditions, records[0], seed) if trained and rec.conditions is not None else None
    return rec, records, rob, judge


# tune() itself, for the Kanayama base: inside it the name is its `tune` parameter (what to tune).
_tune = tune
