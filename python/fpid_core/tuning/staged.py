"""Running a tuning search: the recipe's optimizer stages one after the other.

:func:`tune_staged` runs a recipe's stages (a single optimizer run is a one-stage recipe) on its
parametrisation (e.g. full, mirrored, log-scaled), on one cost per scenario (:func:`~.cost.scenario_costs`).
:func:`search_stages` is its search, shared with the paper's experiments; its :class:`Ledger` (the stages that
ended, the running one's optimizer state) is what its checkpoints hold, so it resumes bit for bit. Ctrl-C
returns the best point so far as a result with ``message == "interrupted"``.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .. import _version, optimize
from ..optimize.optimizers import MESSAGES
from ..plant.robot import Robot
from ..rollout.simulate import PopulationCost
from .bounds import search_box
from .checkpoint import Checkpoints, checkpoint_settings, load_staged_checkpoint
from .container import normalized
from .cost import CostSum, cost_record, staged_cost, staged_smoothness
from .progress import Progress
from .recipes import Recipe
from .records import record_kind
from .result import TuneResult
from .parametrization import SearchBox, expand_rows


# -- the staged search ---------------------------------------------------------------------------------------------


def derived_seed(seed: int, robot: int = 0, path: int = 0, run: int = 0, stage: int = 0) -> int:
    """A distinct, stable seed for one tuning run and stage, derived from the one user seed.

    The paper's experiments index a run by path and controller (``run``), the protocol by robot, path and
    variant; the multipliers are primes far enough apart that no two index tuples of those sizes collide.
    """
    return (int(seed) * 1_000_003 + robot * 100_003 + path * 10_007 + run * 101 + stage) % 2**64


def stage_seeds(seed: int, n_stages: int) -> list[int]:
    """The seed of each stage of a staged run: ``seed`` for the first, a stream of its own for each other."""
    return [seed] + [derived_seed(seed, stage=k) for k in range(1, n_stages)]


def gains_of(kind: str, parametrization: str, box: SearchBox, z: Any, n_fis: int = 0) -> np.ndarray:
    """The controller's gains (then the ``n_fis`` fuzzy-system coordinates) at a point ``z`` of the searched
    coordinates."""
    return expand_rows(kind, parametrization, box.params(z), n_fis)[0]


@dataclasses.dataclass
class Ledger:
    """Where a staged run stands, what its checkpoint records: the records of the stages that ended
    (``finished``) and the optimizer state the next one continues from (``state``; None: it starts afresh).

    :func:`run_stages` keeps it up to date; a run resumed from a checkpoint passes it in filled. ``current`` is
    False while a stage's optimizer runs: then only its callback's state says where it stands.
    """

    finished: list[dict] = dataclasses.field(default_factory=list)
    state: dict | None = None
    current: bool = True

    def record(self) -> dict[str, Any]:
        """The ledger as a checkpoint stores it (:mod:`.checkpoint`), with ``state`` as the running stage's."""
        return {"finished": self.finished, "running": self.state}


def _stage_record(opt: str, res: Any, seed: int, time_s: float) -> dict[str, Any]:
    # What a finished stage leaves for the stages after it and for the result: a resumed run reads it back.
    return {"optimizer": opt, "x": np.asarray(res.x, dtype=float), "fun": float(res.fun),
            "history": [float(h) for h in res.history], "nfev": int(res.nfev), "nit": int(res.nit),
            "nan_count": int(res.get("nan_count", 0)), "message": res.message, "seed": int(seed), "time_s": time_s}


def run_stages(
    cost: Callable[[np.ndarray], np.ndarray],
    box: SearchBox,
    stages: Sequence[Mapping[str, Any]],
    seeds: Sequence[int],
    callback: Callable[[Any], Any] | None = None,
    ledger: Ledger | None = None,
) -> dict[str, Any]:
    """Run optimizer stages one after the other on ``cost`` (vectorised, on searched coordinates).

    A stage with ``shrink`` searches the box ``best +- shrink * (hi - lo)`` (clipped to the box) around the
    best point so far; the others search the whole box.

    Parameters
    ----------
    cost : callable
        ``cost(Z) -> costs`` for rows of searched coordinates.
    box : SearchBox
    stages : sequence of dict
        ``{"optimizer": "firefly" | "pso", "shrink": optional, **options of that optimizer}``.
    seeds : sequence of int
        One per stage.
    callback : callable, optional
        Passed to every stage's optimizer.
    ledger : Ledger, optional
        Where the run stands, kept up to date as it goes (for checkpoints). Filled from a checkpoint, the run
        continues from it: its finished stages are read back, not searched again, and the next one resumes
        from its state, so the run ends exactly as the uninterrupted one.

    Returns
    -------
    dict
        ``best_z``, ``best_f``, ``history`` (per generation over all stages), ``nfev``, ``nit``, ``message``
        (the last stage's), ``nan_count`` and ``stages`` (``optimizer, fun, nfev, seed, generations, time_s`` each).

    Raises
    ------
    KeyboardInterrupt
        When Ctrl-C stopped a stage (the optimizer returns early): the whole run stops, not just the stage.
    """
    ledger = Ledger() if ledger is None else ledger
    best_z, best_f = None, math.inf
    history: list[float] = []
    nfev = nit = nan_count = 0
    message = ""
    stage_log = []
    for k, st in enumerate(stages):
        st = dict(st)
        opt = st.pop("optimizer")
        shrink = st.pop("shrink", None)
        if k < len(ledger.finished):
            done = ledger.finished[k]  # ended before the run was resumed
        else:
            if shrink is not None and best_z is not None:
                w = float(shrink) * (box.hi - box.lo)
                bounds = np.column_stack([np.maximum(box.lo, best_z - w), np.minimum(box.hi, best_z + w)])
            else:
                bounds = np.column_stack([box.lo, box.hi])
            run = optimize.firefly if opt == "firefly" else optimize.pso
            resume, ledger.state, ledger.current = ledger.state, None, False
            ts = time.perf_counter()
            res = run(cost, bounds, vectorized=True, seed=seeds[k], callback=callback, resume=resume, **st)
            done = _stage_record(opt, res, seeds[k], time.perf_counter() - ts)
            if res.message in (MESSAGES["interrupted"], MESSAGES["callback"]):
                ledger.state = res.state  # the stage goes on from here when the run is resumed
            else:
                ledger.finished.append(done)
            ledger.current = True
            if res.message == MESSAGES["interrupted"]:
                raise KeyboardInterrupt
        nfev += done["nfev"]
        nit += done["nit"]
        nan_count += done["nan_count"]
        message = done["message"]
        history.extend(done["history"])
        if best_z is None or done["fun"] < best_f:
            best_z, best_f = np.asarray(done["x"], dtype=float), done["fun"]
        stage_log.append({"optimizer": opt, "fun": done["fun"], "nfev": done["nfev"], "seed": done["seed"],
                          "generations": len(done["history"]), "time_s": done["time_s"]})
        if message == MESSAGES["callback"]:
            break
    return {"best_z": best_z, "best_f": best_f, "history": history, "nfev": nfev, "nit": nit, "message": message,
            "nan_count": nan_count, "stages": stage_log}


def search_stages(cost: CostSum, kind: str, parametrization: str, box: SearchBox,
                  stages: Sequence[Mapping[str, Any]], seeds: Sequence[int],
                  callback: Callable[[Any], Any] | None = None, n_fis: int = 0,
                  ledger: Ledger | None = None) -> dict[str, Any]:
    """Run ``stages`` on ``cost`` searched in ``box`` (:func:`run_stages`, with its ``ledger``).

    Returns
    -------
    dict
        What :func:`run_stages` returns, plus ``params`` (the best point's parameters,
        one per name of ``box``), ``gains`` (the controller's gains there) and ``best_history`` (the best
        cost after each generation).
    """
    run = run_stages(cost.searched(kind, parametrization, box, n_fis), box, stages, seeds, callback, ledger)
    params = box.params(run["best_z"])[0]
    return {**run, "params": params, "gains": expand_rows(kind, parametrization, params, n_fis)[0],
            "best_history": np.minimum.accumulate(np.asarray(run["history"], dtype=float))}


# -- the two runs ----------------------------------------------------------------------------------------------------


def _settings(common: dict, **specific: Any) -> dict:
    # Everything the run depended on, as it reads back from JSON.
    order = ("controller", "gain_names", "bounds", "optimizer", "search", "cost", "scenarios", "robot", "seed",
             "threads", "recipe", "fis_tuning")
    merged = {**common, **specific}
    return normalized({k: merged[k] for k in order if k in merged})


def _result(settings_json: dict, **fields: Any) -> TuneResult:
    return TuneResult(seed=settings_json["seed"], settings=settings_json, version=_version.__version__, **fields)


def _interrupted(best: dict, history: list, elapsed: float, settings_json: dict) -> TuneResult:
    return _result(settings_json, x=best["x"], fun=best["fun"], history=np.array(history), nfev=best["nfev"],
                   nit=best["nit"], elapsed=elapsed, message="interrupted", success=False)


def _answer(callback: Callable | None, intermediate: Any) -> bool:
    return bool(callback(intermediate)) if callback is not None else False


def _resume_error(e: ValueError, checkpoints: Checkpoints) -> ValueError:
    # The optimizer's refusal of a state names the checkpoint it was read from.
    if checkpoints.resume is not None and str(e).startswith("resume state"):
        return ValueError(f"checkpoint {os.fspath(checkpoints.resume)!r}: {e}")
    return e


def _standing(ledger: Ledger) -> tuple[list[float], dict[str, Any], dict[str, int]]:
    # What the staged run's callback had counted when the ledger was written: the best cost after each
    # generation, the best point so far (searched coordinates), generations and evaluations (before the
    # running stage and within it), so that a resumed run reports and counts as the uninterrupted one.
    parts = [(st["history"], st["x"], st["fun"], st["nfev"]) for st in ledger.finished]
    if ledger.state is not None and int(ledger.state.get("generation", 0)) > 0:
        parts.append((list(ledger.state["history"]), ledger.state["best_x"], float(ledger.state["best_f"]), 0))
    history: list[float] = []
    best: dict[str, Any] = {}
    for h, z, fun, _ in parts:
        history.extend(h)
        if not best or fun < best["fun"]:
            best.update(z=np.array(z, dtype=float), fun=fun)
    if history:
        history = np.minimum.accumulate(np.asarray(history, dtype=float)).tolist()
    count = {"nit": len(history), "nfev_before": sum(p[3] for p in parts),
             "nfev_stage": 0 if ledger.state is None else int(ledger.state.get("nfev", 0))}
    if best:
        best.update(nit=count["nit"], nfev=count["nfev_before"] + count["nfev_stage"])
    return history, best, count


def _staged_settings(rec: Recipe, records: list, common: dict, box: SearchBox, n_fis: int, total: CostSum,
                     smooth: list[float], threads: Any, seeds: list[int] | None) -> dict:
    # Everything a staged run depends on: the gain-space box it covers (its corners; the mirroring flips signs,
    # so each pair is sorted), its stages, cost, scenarios and, when given, the seed of each stage.
    kind = record_kind(common["controller"])
    corners = expand_rows(kind, rec.parametrization, box.params(np.vstack([box.lo, box.hi])), n_fis)
    first = total.parts[0]
    assert isinstance(first, PopulationCost)  # staged_cost sums one PopulationCost per scenario
    search: dict[str, Any] = {"names": box.names}
    if seeds is not None:
        search["seeds"] = seeds
    if len(rec.stages) == 1:  # one optimizer run: its options, as a single run always recorded them
        optimizer = {"name": rec.stages[0]["optimizer"],
                     **{k: v for k, v in rec.stages[0].items() if k not in ("optimizer", "shrink")}}
    else:
        optimizer = {"name": "+".join(st["optimizer"] for st in rec.stages)}
    return _settings(
        common, bounds=np.sort(corners.T, axis=1), optimizer=optimizer,
        search=search, cost={**cost_record(first, smooth), "cell_scale": rec.cell_scale},
        scenarios=records, threads=None if threads is None else first.threads,
    )


def tune_staged(rec: Recipe, records: list, rob: Robot, template: Any, common: dict, threads: Any, show: bool,
                callback: Any, checkpoints: Checkpoints, t_start: float, tunable: Any = None,
                seeds: Sequence[int] | None = None) -> TuneResult:
    """The recipe's stages on its parametrisation, one cost per scenario record, with checkpoints and resume
    (the :class:`Ledger` of the stages); with ``tunable``, the fuzzy system's coordinates are searched after
    the gains' (linearly, in its bounds; ``x`` holds both).

    ``seeds``: one per stage (None: :func:`stage_seeds` of the run's seed), recorded in
    ``settings["search"]["seeds"]`` when given. The result's ``settings["search"]["best"]`` is the best point in
    the searched coordinates (one per name), its ``stages`` what each stage did."""
    kind = record_kind(common["controller"])
    box = search_box(rec, kind, rob)
    n_fis = 0
    if tunable is not None:
        n_fis = len(tunable.names)
        box = SearchBox([*box.flat, *zip(tunable.names, tunable.bounds().tolist())])
    smooth = staged_smoothness(rec, records, rob)
    total = staged_cost(rec, records, rob, template, threads, smooth, tunable)
    seed = common["seed"]
    if seeds is not None:
        seeds = [int(v) for v in seeds]
        if len(seeds) != len(rec.stages):
            raise ValueError(f"seeds must give one seed per stage ({len(rec.stages)}), got {len(seeds)}")
    settings_json = _staged_settings(rec, records, common, box, n_fis, total, smooth, threads, seeds)
    stored = None if checkpoints.path is None else checkpoint_settings(settings_json)
    ledger, elapsed_before = Ledger(), 0.0
    if checkpoints.resume is not None:
        finished, state, elapsed_before = load_staged_checkpoint(checkpoints.resume, settings_json)
        ledger = Ledger(finished, state)
    history, best, count = _standing(ledger)
    bar = Progress(sum(int(st["generations"]) for st in rec.stages), show, count["nit"])

    def elapsed() -> float:
        return elapsed_before + time.perf_counter() - t_start

    def hook(intermediate: optimize.OptimizeResult) -> bool:
        if intermediate.nit == 1:  # a new stage started: carry the previous stage's evaluations
            count["nfev_before"] += count["nfev_stage"]
        count["nfev_stage"] = int(intermediate.nfev)
        count["nit"] += 1
        nfev = count["nfev_before"] + count["nfev_stage"]
        if not best or intermediate.fun < best["fun"]:
            best.update(z=np.array(intermediate.x), fun=float(intermediate.fun))
        best.update(nit=count["nit"], nfev=nfev)
        history.append(best["fun"])
        bar.update(count["nit"], nfev, best["fun"])
        if stored is not None and intermediate.nit % checkpoints.every == 0:
            st = intermediate.state
            if st is not None:
                checkpoints.write(stored, {"finished": ledger.finished, "running": st}, elapsed(), seed)
        return _answer(callback, intermediate)

    try:
        try:
            run = search_stages(total, kind, rec.parametrization, box, rec.stages,
                                stage_seeds(seed, len(rec.stages)) if seeds is None else seeds, hook, n_fis, ledger)
        except ValueError as e:
            raise _resume_error(e, checkpoints) from None
        result = _result(
            {**settings_json, "search": {**settings_json["search"], "best": [float(v) for v in run["params"]]}},
            stages=tuple(run["stages"]),
            x=run["gains"],
            fun=run["best_f"],
            history=run["best_history"],
            nfev=run["nfev"],
            nit=run["nit"],
            elapsed=elapsed(),
            message=run["message"],
            success=run["message"] in (MESSAGES["generations"], MESSAGES["max_evals"]),
            nan_count=run["nan_count"],
        )
    except KeyboardInterrupt:
        if not best:
            raise
        best["x"] = gains_of(kind, rec.parametrization, box, best["z"], n_fis)
        result = _interrupted(best, history, elapsed(), settings_json)
    bar.close(result.nit, result.nfev, result.fun, result.message)
    if stored is not None and ledger.current:
        try:
            checkpoints.write(stored, ledger.record(), result.elapsed, seed)
        except KeyboardInterrupt:  # a second Ctrl-C: the last periodic checkpoint stays valid
            pass
    return result
