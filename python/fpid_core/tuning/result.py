"""The result of a tuning run: :class:`TuneResult`, saved as a checksummed JSON file and read back by
:func:`load_result`."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..control import Controller
from ..fuzzy import FIS, Type2FIS
from ..fuzzy.tunable import Tunable
from ..plant.robot import Robot
from ..rollout.simulate import PopulationCost, Scenario
from .container import RESULT_FORMAT, read_container, real_of, reals_of, write_container
from .cost import CostSum, cost_from_settings
from .recipes import Recipe
from .records import (
    build_controller, controller_options, fis_from_record, record_kind, robot_from_record, scenarios_from_records,
)

__all__ = ["TuneResult", "load_result"]


@dataclasses.dataclass(frozen=True, eq=False)
class TuneResult:
    """What :func:`tune` returns, and what :meth:`save` / :func:`load_result` store.

    Attributes
    ----------
    x : ndarray, shape (n_gains,)
        The best gains found (the best point evaluated), in the order of :attr:`gain_names`.
    fun : float
        Their cost.
    history : ndarray, shape (nit,)
        Best cost after each generation (non-increasing).
    nfev : int
        Closed-loop evaluations (one per candidate; each runs every scenario).
    nit : int
        Generations evaluated.
    elapsed : float
        Wall time [s], summed over the segments of a resumed run.
    message : str
        Why the run ended: the optimizer's message (e.g. "maximum number of generations reached",
        "stopped by callback", "interrupted").
    success : bool
        True if the whole budget was used.
    seed : int
        The optimizer's seed.
    settings : dict
        Everything the run depended on: controller (name and structure, FIS as .fis text), optimizer (name and
        every option), bounds, gain names, cost options, scenarios (reference arrays, start poses,
        disturbances, weights), robot, seed, threads. :meth:`rerun` repeats the run from it.
    version : str
        The fpid version that made the run.
    nan_count : int
        Evaluations whose cost was NaN (ranked as +inf).
    warnings : tuple of str or None
        What the quality check after tuning found (``compare_baseline=True``): divergence, saturation,
        chatter, or a result clearly worse than a Kanayama baseline; each was also issued as a
        ``UserWarning``. Empty when the check found nothing, None when it was off (``compare_baseline=False``)
        or the run was interrupted.
    stages : tuple of dict
        What each stage of a staged run did: ``optimizer``, ``fun``, ``nfev``, ``seed``, ``generations``,
        ``time_s`` (empty for an interrupted run and a result saved before fpid recorded them).
    """

    x: np.ndarray
    fun: float
    history: np.ndarray
    nfev: int
    nit: int
    elapsed: float
    message: str
    success: bool
    seed: int
    settings: dict
    version: str
    nan_count: int = 0
    warnings: tuple[str, ...] | None = None
    stages: tuple[dict, ...] = ()

    @property
    def gain_names(self) -> tuple[str, ...]:
        return tuple(self.settings["gain_names"])

    @property
    def gains(self) -> dict[str, float]:
        """The best gains by name."""
        return dict(zip(self.gain_names, map(float, self.x)))

    @property
    def bounds(self) -> np.ndarray:
        """The search box used, shape (n_gains, 2) (for a mirrored recipe: the gain ranges it covers)."""
        return np.array(self.settings["bounds"], dtype=float)

    @property
    def recipe(self) -> Recipe:
        """The recipe the run followed, with every override applied (stages complete with their options)."""
        return Recipe.from_record(self.settings["recipe"])

    @property
    def fis(self) -> FIS | Type2FIS | tuple[FIS | Type2FIS, ...] | None:
        """The fuzzy system of the tuned controller (the tuned one when the run tuned it; six when its blocks
        have their own), None for PID and Kanayama."""
        systems = [fis_from_record(r) for r in self.settings["controller"].get("fis") or ()]
        if not systems:
            return None
        return systems[0] if len(systems) == 1 else tuple(systems)

    def controller(self) -> Controller:
        """A new controller of the tuned structure (FIS, error frame, feed-forward) with the best gains."""
        return build_controller(self.settings["controller"], self.x)

    def robot(self) -> Robot:
        """The robot the gains were tuned on."""
        return robot_from_record(self.settings["robot"])

    def scenarios(self) -> list[Scenario]:
        """The tuning scenarios, rebuilt from the stored arrays."""
        return scenarios_from_records(self.settings["scenarios"])

    def cost(self, threads: int | None = None) -> PopulationCost | CostSum:
        """The tuning cost, rebuilt: ``result.cost()(result.x[None])[0] == result.fun`` (a staged run's is a
        :class:`~fpid_core.tuning.cost.CostSum`, one part per scenario)."""
        return cost_from_settings(self.settings, threads)

    def rerun(self, **overrides: Any) -> TuneResult:
        """Run :func:`tune` again with the stored settings (same seed: the same result).

        ``overrides`` are passed to :func:`tune` (e.g. ``progress=False``, ``threads=1``, ``seed=3``,
        ``generations=2000``).
        """
        from .tuner import tune

        s = self.settings
        own = sorted({k for r in s["scenarios"] for k in ("cell_weights", "smoothness") if r.get(k) is not None})
        if own or "seeds" in s.get("search", {}):
            # tune() weighs every scenario by the recipe and derives the stages' seeds from one seed.
            what = " and ".join([*own, *(["seeds per stage"] if "seeds" in s.get("search", {}) else [])])
            raise ValueError(f"this result's run gave its scenarios their own {what} (the paper's runner, "
                             "fpid reproduce): tune() cannot repeat it; run fpid reproduce again")
        args: dict[str, Any] = dict(
            reference=self.scenarios(),
            seed=s["seed"],
            robot=self.robot(),
            threads=s["threads"],
            compare_baseline=self.warnings is not None,
            **controller_options(s["controller"]),
        )
        if "fun" in s.get("kanayama_base_tuning", {}):  # the base was tuned by the run: tune it again
            args["kanayama_base"] = "tuned"
        if "recipe" in s:  # the effective recipe holds the stages, bounds and cost options
            args["recipe"] = self.recipe
        else:  # a result saved before recipes existed: the paper-literal run, with its stored box and options
            opt = dict(s["optimizer"])
            args.update(
                recipe="literal",
                optimizer=opt.pop("name"),
                bounds=self.bounds,
                **{
                    k: (tuple(v) if k == "weights" else real_of(v, k) if k == "divergence_cost" else v)
                    for k, v in s["cost"].items()
                },
                **opt,
            )
        if "fis_tuning" in s:  # start from the system the run started from, searching what it searched
            ft = s["fis_tuning"]
            start = fis_from_record(ft["start"])
            if not isinstance(start, FIS):
                raise ValueError("the result's fuzzy-system search starts from a type-2 system; fpid searches type-1 "
                                 "systems only")
            args.update(fis=start, tune=tuple(ft["what"]), tunable=Tunable.from_record(start, ft["tunable"]))
        args.update(overrides)
        return tune(**args)

    def save(self, path: str | os.PathLike) -> Path:
        """Write the result to a JSON file, atomically (temporary file in the same folder, fsync, rename).

        Returns
        -------
        pathlib.Path
            ``path``; :func:`load_result` reads it back.
        """
        content = {
            "x": self.x,
            "fun": self.fun,
            "history": self.history,
            "nfev": self.nfev,
            "nit": self.nit,
            "elapsed": self.elapsed,
            "message": self.message,
            "success": self.success,
            "seed": self.seed,
            "version": self.version,
            "nan_count": self.nan_count,
            "warnings": None if self.warnings is None else list(self.warnings),
            "stages": list(self.stages),
            "gains": self.gains,
            "settings": self.settings,
        }
        return write_container(path, RESULT_FORMAT, content)

    def __repr__(self) -> str:
        s = self.settings
        return (
            f"<TuneResult {record_kind(s['controller'])} by {s['optimizer']['name']}: fun={self.fun:.6g} "
            f"nit={self.nit} nfev={self.nfev} elapsed={self.elapsed:.3g}s message={self.message!r}>"
        )


#: What every consumer of a saved result reads from its settings (plotting, re-evaluation, export), by type.
_SETTINGS = {"controller": dict, "optimizer": dict, "gain_names": list, "bounds": list, "robot": dict,
             "scenarios": list, "cost": dict}


def _check_settings(settings: Any, corrupt: str) -> None:
    # A checksum only proves the file is what was written; a hand-edited (and re-summed) one may lack a field
    # that plot or export would then miss with a bare KeyError.
    if not isinstance(settings, dict):
        raise ValueError(f"{corrupt}: settings must be an object, got {type(settings).__name__}")
    for key, kind in _SETTINGS.items():
        if key not in settings:
            raise ValueError(f"{corrupt}: settings.{key} is missing")
        if not isinstance(settings[key], kind):
            raise ValueError(f"{corrupt}: settings.{key} must be {'a list' if kind is list else 'an object'}, "
                             f"got {type(settings[key]).__name__}")
    # A controller record names its kind (`name` in a result of fpid 0.2), an optimizer record its name.
    for key, field in (("controller", "kind" if "kind" in settings["controller"] else "name"), ("optimizer", "name")):
        if not isinstance(settings[key].get(field), str):
            raise ValueError(f"{corrupt}: settings.{key}.{field} is missing")


def load_result(path: str | os.PathLike) -> TuneResult:
    """Read a :class:`TuneResult` written by :meth:`TuneResult.save`.

    Raises
    ------
    ValueError
        If the file is not a saved result, or is corrupt (not JSON, or its content does not match its
        checksum).
    """
    c = read_container(path, RESULT_FORMAT, "result file")
    _check_settings(c.get("settings"), f"result file {os.fspath(path)!r} is corrupt")
    try:
        return TuneResult(
            x=reals_of(c["x"], "x"),
            fun=real_of(c["fun"], "fun"),
            history=reals_of(c["history"], "history"),
            nfev=int(c["nfev"]),
            nit=int(c["nit"]),
            elapsed=float(c["elapsed"]),
            message=str(c["message"]),
            success=bool(c["success"]),
            seed=int(c["seed"]),
            settings=c["settings"],
            version=str(c["version"]),
            nan_count=int(c["nan_count"]),
            warnings=None if c.get("warnings") is None else tuple(str(w) for w in c["warnings"]),
            stages=tuple(dict(st) for st in c.get("stages") or ()),
        )
    except (KeyError, TypeError) as e:
        raise ValueError(f"result file {os.fspath(path)!r} is corrupt: missing or bad field {e}") from None
