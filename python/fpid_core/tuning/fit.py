"""Fitting a fuzzy system to input-output data: :func:`fit`.

The search runs over the coordinates a :class:`~fpid_core.fuzzy.Tunable` frees (MF parameters, and rule
consequents and weights when freed) and minimises the mean squared error of the system's outputs:

- ``method="least_squares"``: scipy's bounded trust-region least squares on the residuals, from the
  starting system (local, a few hundred evaluations; it cannot move rounded rule consequents);
- ``method="firefly"`` or ``"pso"``: the population search of :mod:`fpid_core.optimize` over the whole box
  (global, rule consequents too), then (``polish=True``) the least-squares search from its best point, which
  takes the last decades a population search does not.

Each candidate is one C++ engine changed in place (the core's parameter map of the Tunable; nothing is compiled per
evaluation), evaluated on the whole data set at once.

A :class:`~fpid_core.fuzzy.FISTree` is fitted the same way on all its members' coordinates at once: one vector,
the members' searched coordinates one member after the other in member order, each member its own engine changed
in place, the tree evaluated on the whole data set in one core call.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from .. import _checks, optimize
from ..fuzzy.compiled import engine_of, own_engine, parameter_map_of, tree_with_engines
from ..fuzzy.fis import FIS
from ..fuzzy.tree import FISTree
from ..fuzzy.tunable import Tunable
from ..fuzzy.tunable import tunable as _tunable
from ..fuzzy.type2 import refuse_type2

METHODS = ("least_squares", "firefly", "pso")


@dataclasses.dataclass(frozen=True)
class FitResult:
    """What :func:`fit` found: the fitted system, its coordinates and its errors."""

    fis: FIS | FISTree
    x: np.ndarray
    rmse: float
    rmse_validation: float | None
    nfev: int
    history: np.ndarray
    elapsed: float
    message: str


def _data(name: str, X: Any, y: Any, fis: FIS | FISTree) -> tuple[np.ndarray, np.ndarray]:
    X = _checks.float_array(f"{name} X", X)
    y = _checks.float_array(f"{name} y", y)
    if y.ndim == 1:
        y = y[:, None]
    if X.ndim != 2 or X.shape[1] != fis.n_inputs:
        raise ValueError(f"{name} X must have shape (n, {fis.n_inputs}), got {X.shape}")
    if y.shape != (X.shape[0], fis.n_outputs):
        raise ValueError(f"{name} y must have shape ({X.shape[0]}, {fis.n_outputs}), got {y.shape}")
    if X.shape[0] == 0:
        raise ValueError(f"{name} X must hold at least one sample")
    _checks.finite(f"{name} X", X)
    _checks.finite(f"{name} y", y)
    return X, y


def _residuals(engine: Any, X: np.ndarray, y: np.ndarray) -> np.ndarray:
    return (np.asarray(engine.evaluate_batch(X, 1)).reshape(y.shape) - y).ravel()


def _rmse(engine: Any, X: np.ndarray, y: np.ndarray) -> float:
    return float(np.sqrt(np.mean(_residuals(engine, X, y) ** 2)))


class _Search:
    """What a fit searches: the box, the start, and an engine the coordinates set in place.

    One system: its own engine and the Tunable's parameter map. A tree: one engine of its own per member with
    searched coordinates, the tree evaluated over them; the vector is those members' coordinates in member order.
    """

    def __init__(self, fis: FIS | FISTree, tunable: Any, samples: int, sampling: str) -> None:
        self.fis = fis
        self.engine: Any
        if isinstance(fis, FIS):
            tun = _tunable(fis) if tunable is None else tunable
            if not isinstance(tun, Tunable):
                raise TypeError(f"tunable must be a Tunable (fpid_core.fuzzy.tunable), got {type(tun).__name__}")
            self.parts = [(0, tun, own_engine(fis, samples, sampling), parameter_map_of(tun, fis))]
            self.box = tun.bounds()
            self.engine = self.parts[0][2]
        else:
            if tunable is not None and not isinstance(tunable, Mapping):
                raise TypeError("tunable of a FISTree must map member names to Tunables, got "
                                f"{type(tunable).__name__}")
            given = dict(tunable or {})
            unknown = sorted(set(given) - {m.name for m in fis.members})
            if unknown:
                raise ValueError(f"tunable names no member {', '.join(map(repr, unknown))} (members: "
                                 f"{', '.join(m.name for m in fis.members)})")
            self.parts, engines, boxes = [], [], []
            for k, m in enumerate(fis.members):
                refuse_type2(m, f"fitting FIS tree '{fis.name}' (member '{m.name}')")
                assert isinstance(m, FIS)
                tun = given.get(m.name)
                tun = _tunable(m) if tun is None else tun
                if not isinstance(tun, Tunable):
                    raise TypeError(f"tunable[{m.name!r}] must be a Tunable, got {type(tun).__name__}")
                engine = own_engine(m, samples, sampling)
                engines.append(engine)
                if tun.names:  # a member with nothing searched keeps its system
                    self.parts.append((k, tun, engine, parameter_map_of(tun, m)))
                    boxes.append(tun.bounds())
            if not boxes:
                raise ValueError("tunable frees nothing to fit in any member")
            self.box = np.vstack(boxes)
            self.engine = tree_with_engines(fis, engines)
        self.sizes = [len(t.names) for _, t, _, _ in self.parts]
        self.start = np.clip(np.concatenate([t.vector() for _, t, _, _ in self.parts]), self.box[:, 0],
                             self.box[:, 1])

    def _slices(self, z: np.ndarray) -> list[np.ndarray]:
        return np.split(np.asarray(z, dtype=float), np.cumsum(self.sizes)[:-1])

    def set(self, z: np.ndarray) -> None:
        for (_, _, engine, pmap), zk in zip(self.parts, self._slices(z)):
            engine.set_parameters(pmap, zk)

    def fitted(self, z: np.ndarray) -> FIS | FISTree:
        if isinstance(self.fis, FIS):
            return self.parts[0][1].apply(z, self.fis)
        members = list(self.fis.members)
        for (k, tun, _, _), zk in zip(self.parts, self._slices(z)):
            member = members[k]
            assert isinstance(member, FIS)  # __init__ refused the others
            members[k] = tun.apply(zk, member)
        return self.fis.with_members(members)


def fit(
    fis: FIS | FISTree,
    X: Any,
    y: Any,
    *,
    tunable: Tunable | Mapping[str, Tunable] | None = None,
    method: str = "least_squares",
    n: int = 20,
    generations: int = 100,
    seed: int = 0,
    polish: bool = True,
    max_polish_evals: int = 2000,
    tol: float = 0.0,
    X_validation: Any = None,
    y_validation: Any = None,
    samples: int = 101,
    sampling: str = "linspace",
    **options: Any,
) -> FitResult:
    """Fit ``fis`` to data: minimise the RMSE of its outputs on ``(X, y)`` over the free coordinates.

    Parameters
    ----------
    fis : FIS or FISTree
        The starting system (also the structure: variables, sets, rule antecedents), or a tree of them (its
        wiring stays; the columns of X and y are its inputs and outputs).
    X, y : array_like, shapes (n, n_inputs) and (n,) or (n, n_outputs)
    tunable : Tunable, or mapping of str to Tunable, optional
        What may change (:func:`fpid_core.fuzzy.tunable`); default every MF parameter, rules fixed. For a tree:
        a Tunable per member name; a member not named gets the default, and one with nothing searched is kept.
    method : {"least_squares", "firefly", "pso"}
        See the module notes.
    n, generations, seed, **options
        The population search's size, generations, seed and other options (:mod:`fpid_core.optimize`).
    polish : bool
        After a population search, the least-squares search from its best point (``max_polish_evals``).
    tol : float
        Stop the population search once the training RMSE is at most this (early stop). Default 0.
    X_validation, y_validation : array_like, optional
        Held-out data: its RMSE is reported, never searched on.
    samples, sampling
        The engine's output sampling (as :meth:`FIS.evaluate`).

    Returns
    -------
    FitResult
        ``.fis`` is the fitted system (a FISTree for a tree), ``.x`` the searched coordinates.
    """
    if not isinstance(fis, (FIS, FISTree)):
        raise TypeError(f"fis must be a fpid_core.fuzzy.FIS or FISTree, got {type(fis).__name__}")
    X, y = _data("training", X, y, fis)
    val = None
    if (X_validation is None) != (y_validation is None):
        raise ValueError("X_validation and y_validation go together")
    if X_validation is not None:
        val = _data("validation", X_validation, y_validation, fis)
    search = _Search(fis, tunable, samples, sampling)
    box = search.box
    if box.shape[0] == 0:
        raise ValueError("tunable_parameters frees nothing to fit")
    method = _checks.choice("method", method, METHODS)
    tol = _checks.real("tol", tol, minimum=0.0)
    if X.shape[0] * y.shape[1] < box.shape[0]:
        # Fewer equations than unknowns: any fit is one of infinitely many, whatever its RMSE says.
        raise ValueError(f"training data has {X.shape[0]} samples for {box.shape[0]} free parameters "
                         f"({X.shape[0] * y.shape[1]} output values); give at least as many values as parameters")
    t0 = time.perf_counter()
    obj = _Objective(search, X, y)
    if method == "least_squares":
        best_x, message = obj.least_squares(search.start, max_polish_evals)
        best_f, history = obj.rmse(best_x), np.zeros(0)
    else:
        best_x, best_f, message, history = _global_search(obj, method, n, generations, seed, tol, polish,
                                                          max_polish_evals, options)
    fitted = search.fitted(best_x)
    rmse_val = None if val is None else _rmse(engine_of(fitted, samples, sampling), *val)
    return FitResult(fitted, best_x, best_f, rmse_val, obj.nfev, history, time.perf_counter() - t0, message)


@dataclasses.dataclass
class _Objective:
    """The training RMSE and residuals of a coordinate vector, counting evaluations. The engines change in place
    per candidate: no system is built or compiled per evaluation."""

    search: _Search
    X: np.ndarray
    y: np.ndarray
    nfev: int = 0

    def rmse(self, z: np.ndarray) -> float:
        self.nfev += 1
        try:
            self.search.set(z)
        except ValueError:  # a candidate the engine refuses costs the most
            return math.inf
        return _rmse(self.search.engine, self.X, self.y)

    def residuals(self, z: np.ndarray) -> np.ndarray:
        self.nfev += 1
        self.search.set(z)
        return _residuals(self.search.engine, self.X, self.y)

    def least_squares(self, z0: np.ndarray, max_nfev: int) -> tuple[np.ndarray, str]:
        from scipy.optimize import least_squares

        box = self.search.box
        r = least_squares(self.residuals, z0, bounds=(box[:, 0], box[:, 1]), method="trf", x_scale="jac",
                          xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=int(max_nfev))
        return np.clip(r.x, box[:, 0], box[:, 1]), r.message


def _global_search(obj: _Objective, method: str, n: int, generations: int, seed: Any, tol: float, polish: bool,
                   max_polish_evals: int, options: Mapping[str, Any]) -> tuple[np.ndarray, float, str, np.ndarray]:
    """Firefly or PSO over the box, never worse than the start, then polished by least squares unless told not
    to: ``(x, rmse, message, history)``."""
    run = optimize.firefly if method == "firefly" else optimize.pso

    def stop(state: Any) -> bool:
        return bool(state.fun <= tol)

    res = run(lambda Z: np.array([obj.rmse(z) for z in np.atleast_2d(Z)]), obj.search.box, n=n,
              generations=generations, seed=seed, vectorized=True, callback=stop if tol > 0 else None, **options)
    best_x, best_f, message = np.asarray(res.x, dtype=float), float(res.fun), res.message
    history = np.asarray(res.history, dtype=float)
    start = obj.search.start
    f0 = obj.rmse(start)
    if f0 < best_f:  # never worse than where it started
        best_x, best_f = start, f0
    if polish and math.isfinite(best_f) and best_f > tol and res.message != "interrupted":
        z, how = obj.least_squares(best_x, max_polish_evals)
        fz = obj.rmse(z)
        if fz < best_f:
            best_x, best_f = z, fz
        message = f"{message}; polished by least squares ({how})"
    return best_x, best_f, message, history
