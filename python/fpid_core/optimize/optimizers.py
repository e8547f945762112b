"""Population optimizers: the firefly algorithm of the paper and a constriction PSO, both in C++.

Both minimise ``fun`` over a box, with an exact evaluation budget and a private seed. ``fun`` may be

- a Python callable ``f(x) -> float`` for ``x`` of shape ``(d,)``;
- with ``vectorized=True``, a callable ``f(X) -> costs`` for ``X`` of shape ``(m, d)`` returning shape
  ``(m,)`` (one call per generation, ``m <= n``);
- the name of a builtin test function, ``"sphere"``, ``"rosenbrock"``, ``"rastrigin"`` or ``"ackley"``,
  evaluated in C++ without the GIL;
- a C++-backed cost object of this package (one with a ``_batch_objective()`` method), also evaluated in
  C++ without the GIL.

A NaN cost ranks as ``+inf`` (with a ``RuntimeWarning`` at the end of the run). Ctrl-C stops a run within a
generation and returns the best point so far with ``message == "interrupted"``.

Checkpoints: ``result.state`` (and ``intermediate.state`` inside a callback) is the optimizer's complete state
at the end of a generation (positions, costs, alpha, the random stream's counter, evaluation count, best so
far, history) as a dict of numbers and arrays. Passing it as ``resume`` to a call with the same ``fun``,
``bounds``, options and seed continues the run to a result identical bit for bit (``x``, ``fun``, ``history``,
``population``) to the uninterrupted run's. The state records those settings; a mismatch raises ValueError.
"""

from __future__ import annotations

import warnings
from typing import Any, Callable, Optional, Union

import numpy as np

from .. import _checks, _core, _limits

__all__ = ["BUILTIN_FUNCTIONS", "OptimizeResult", "benchmark_function", "firefly", "pso"]

BUILTIN_FUNCTIONS = ("sphere", "rosenbrock", "rastrigin", "ackley")

MESSAGES = {
    "generations": "maximum number of generations reached",
    "max_evals": "maximum number of evaluations reached",
    "callback": "stopped by callback",
    "interrupted": "interrupted",
}


class OptimizeResult(dict):
    """Result of an optimizer run: a dict whose keys are also attributes (as SciPy's).

    Attributes
    ----------
    x : ndarray, shape (d,)
        Best point evaluated.
    fun : float
        Its cost.
    nfev : int
        Objective evaluations made; never more than ``max_evals``.
    nit : int
        Generations evaluated (a partial last one included).
    history : ndarray, shape (nit,)
        Best cost so far after each generation (non-increasing).
    population, population_costs : ndarray, shapes (m, d) and (m,)
        Each member's most recently evaluated position and its cost, sorted by cost.
    message : str
        Why the run ended: ``"maximum number of generations reached"``, ``"maximum number of evaluations
        reached"``, ``"stopped by callback"`` or ``"interrupted"``.
    success : bool
        True if the run used its whole budget (generations or ``max_evals``).
    seed : int
        The 64-bit seed used; pass it back as ``seed`` to repeat the run.
    nan_count : int
        Evaluations whose NaN cost was replaced by ``+inf``.
    """

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError as e:
            raise AttributeError(name) from e

    def __setattr__(self, name: str, value: Any) -> None:
        self[name] = value

    def __delattr__(self, name: str) -> None:
        del self[name]

    def __dir__(self) -> list:
        return list(self.keys())

    def __repr__(self) -> str:
        if not self:
            return f"{type(self).__name__}()"
        width = max(map(len, self.keys())) + 1
        lines = []
        for k, v in self.items():
            text = np.array2string(v, threshold=8, edgeitems=2) if isinstance(v, np.ndarray) else repr(v)
            lines.append(f"{k.rjust(width)}: {text}".replace("\n", "\n" + " " * (width + 2)))
        return "\n".join(lines)


def _bounds(bounds: Any) -> tuple:
    try:
        b = np.asarray(bounds, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"bounds must be an array of numbers of shape (d, 2), got {bounds!r}") from None
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 1:
        raise ValueError(f"bounds must have shape (d, 2) with d >= 1, got shape {b.shape}")
    if not np.all(np.isfinite(b)):
        k = int(np.flatnonzero(~np.all(np.isfinite(b), axis=1))[0])
        raise ValueError(f"bounds must be finite; bounds[{k}] = {tuple(b[k].tolist())}")
    bad = np.flatnonzero(~(b[:, 0] < b[:, 1]))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"bounds[{k}] = {tuple(b[k].tolist())} must satisfy lower < upper")
    with np.errstate(over="ignore"):
        wide = np.flatnonzero(~np.isfinite(b[:, 1] - b[:, 0]))
    if wide.size:
        # The moves scale by the width: one beyond the double range sends every point to +-inf.
        k = int(wide[0])
        raise ValueError(f"bounds[{k}] = {tuple(b[k].tolist())}: the width upper - lower overflows the double range; "
                         "scale the parameter")
    return np.ascontiguousarray(b[:, 0]), np.ascontiguousarray(b[:, 1])


def _fun(fun: Any) -> Any:
    if isinstance(fun, str):
        if fun not in BUILTIN_FUNCTIONS:
            raise ValueError(f"fun must be a callable or one of {', '.join(BUILTIN_FUNCTIONS)}; got {fun!r}")
        return fun
    if not callable(fun) and not hasattr(fun, "_batch_objective"):
        raise TypeError(f"fun must be a callable or a builtin name, got {type(fun).__name__}")
    return fun


class _Intermediate(OptimizeResult):
    """What a callback receives: ``x``, ``fun``, ``nit``, ``nfev``, and ``state`` built on first access
    (the optimizer state to resume from, with its settings; only readable during the callback)."""

    def __missing__(self, key: str) -> Any:
        if key != "state":
            raise KeyError(key)
        state = self.__dict__["_get_state"]()
        if state is not None:
            state["settings"] = dict(self.__dict__["_settings"])
        self["state"] = state
        return state


def _progress(callback: Optional[Callable], settings: dict) -> Optional[Callable]:
    if callback is None:
        return None
    if not callable(callback):
        raise TypeError(f"callback must be callable or None, got {type(callback).__name__}")

    def progress(x: np.ndarray, fun: float, nit: int, nfev: int, get_state: Callable) -> bool:
        intermediate = _Intermediate(x=x, fun=fun, nit=nit, nfev=nfev)
        intermediate.__dict__["_get_state"] = get_state
        intermediate.__dict__["_settings"] = settings
        try:
            return bool(callback(intermediate))
        except StopIteration:
            return True

    return progress


def _settings(algorithm: str, lo: np.ndarray, hi: np.ndarray, seed: int, **options: Any) -> dict:
    return {"algorithm": algorithm, "seed": seed, "lower": lo.tolist(), "upper": hi.tolist(), **options}


def _resume_seed(seed: Any, resume: Any) -> Any:
    """With a resume state and ``seed=None``, the seed the state was made with."""
    if seed is None and isinstance(resume, dict) and isinstance(resume.get("settings"), dict):
        return resume["settings"].get("seed")
    return seed


def _check_resume(resume: Any, settings: dict) -> Any:
    if resume is None:
        return None
    if not isinstance(resume, dict):
        raise TypeError(f"resume must be a state dict (result.state) or None, got {type(resume).__name__}")
    saved = resume.get("settings")
    if saved is None:
        return resume  # a bare state: only its internal consistency can be checked (in C++)
    if not isinstance(saved, dict):
        raise ValueError("resume state: 'settings' must be a dict")
    diff = [k for k in sorted(set(saved) | set(settings)) if saved.get(k, "<missing>") != settings.get(k, "<missing>")]
    if diff:
        details = "; ".join(
            f"{k}: state {saved.get(k, '<missing>')!r}, now {settings.get(k, '<missing>')!r}" for k in diff[:4]
        )
        raise ValueError(f"resume state was made with other settings ({details})")
    return resume


def _result(raw: dict, seed: int, settings: dict) -> OptimizeResult:
    status = raw.pop("status")
    nan_count = raw["nan_count"]
    if nan_count:
        warnings.warn(
            f"fun returned NaN for {nan_count} of {raw['nfev']} evaluations; they were ranked as +inf",
            RuntimeWarning,
            stacklevel=3,
        )
    if raw["state"] is not None:
        raw["state"]["settings"] = settings
    message, success = MESSAGES[status], status in ("generations", "max_evals")
    if nan_count and nan_count == raw["nfev"]:
        # Nothing was ever compared: the "best" point is just the first one drawn, not a result.
        message, success = f"fun returned NaN for every one of the {nan_count} evaluations: no point was ranked", False
    return OptimizeResult(**raw, message=message, success=success, seed=seed)


def firefly(
    fun: Union[Callable, str],
    bounds: Any,
    *,
    n: int = 20,
    generations: int = 1000,
    alpha: float = 0.5,
    beta_min: float = 0.2,
    beta0: float = 1.0,
    gamma: float = 1.0,
    alpha_decay: float = 1e-4 / 0.9,
    normalized_distance: bool = False,
    seed: Union[int, np.random.Generator, None] = None,
    vectorized: bool = False,
    callback: Optional[Callable] = None,
    max_evals: Optional[int] = None,
    resume: Optional[dict] = None,
) -> OptimizeResult:
    """Minimise ``fun`` over a box with the firefly algorithm of Yang's reference code ``fa_ndim.m``.

    Each generation: ``alpha *= alpha_decay ** (1 / generations)``; evaluate the ``n`` fireflies; sort them
    by cost; then every firefly moves toward every strictly better one ``j`` of the (frozen) ranking,
    ``x_i = x_i (1 - beta) + x_j beta + alpha (u - 1/2) (hi - lo)`` with
    ``beta = (beta0 - beta_min) exp(-gamma r**2) + beta_min``, ``r = |x_i - x_j|`` and ``u`` uniform;
    positions are clipped to the box. The best firefly never moves. The defaults are the paper's
    (which are Yang's): 20 fireflies, 1000 generations, 20,000 evaluations.

    Parameters
    ----------
    fun : callable or str
        ``fun(x) -> float`` for ``x`` of shape ``(d,)``; with ``vectorized=True``, ``fun(X) -> costs`` for
        ``X`` of shape ``(m, d)``, returning shape ``(m,)``; or a builtin name (``"sphere"``,
        ``"rosenbrock"``, ``"rastrigin"``, ``"ackley"``) or a C++-backed cost object, evaluated in C++.
    bounds : array_like, shape (d, 2)
        ``(lower, upper)`` per dimension, finite with ``lower < upper``.
    n : int, optional
        Number of fireflies, at least 2.
    generations : int, optional
        Generations (Yang's ``MaxGeneration``); ``n`` evaluations each.
    alpha : float, optional
        Initial randomness as a fraction of each bound's width.
    beta_min : float, optional
        Attractiveness floor (the paper's "beta = 0.2").
    beta0 : float, optional
        Attractiveness at zero distance (Yang fixes it to 1).
    gamma : float, optional
        Light absorption coefficient, in units of 1 / (units of x)**2 unless ``normalized_distance``.
    alpha_decay : float, optional
        Ratio of the final to the initial ``alpha`` over ``generations`` (Yang's ``1e-4 / 0.9``; 1 keeps
        ``alpha`` constant).
    normalized_distance : bool, optional
        Measure ``r`` on coordinates scaled to the unit box, so that ``gamma`` does not depend on the units
        of each parameter. False (Yang's raw distances) by default.
    seed : int, numpy.random.Generator or None, optional
        An int in ``[0, 2**64)`` (0 is a seed like any other); a Generator, from which one 64-bit integer
        is drawn; or None for fresh OS entropy. The seed used is returned as ``result.seed``. Global
        random state is never used or changed. The same seed gives the same result bit for bit.
    vectorized : bool, optional
        Call ``fun`` once per generation with the whole population.
    callback : callable, optional
        ``callback(intermediate_result)`` after each generation, with ``x``, ``fun``, ``nit``, ``nfev`` and
        ``state`` (the state to resume from, built on first access; only readable during the call);
        returning True (or raising StopIteration) stops the run.
    max_evals : int, optional
        Hard limit on evaluations. If it is not a multiple of ``n`` the last generation evaluates only
        its first (best-ranked) fireflies. ``alpha`` still follows the schedule of ``generations``.
    resume : dict, optional
        A ``state`` of an earlier run with the same ``fun``, bounds, options and seed (``seed=None`` takes
        the state's): the run continues from there and ends exactly as the uninterrupted run.

    Returns
    -------
    OptimizeResult
        ``x``, ``fun``, ``nfev``, ``nit``, ``history``, ``population``, ``population_costs``, ``message``,
        ``success``, ``seed``, ``nan_count`` and ``state`` (the state at the end of the last complete
        generation, None if there was none).

    Raises
    ------
    ValueError, TypeError
        For invalid arguments, or when ``fun`` returns the wrong shape or something that is not a number.

    Warns
    -----
    RuntimeWarning
        If ``fun`` returned NaN (those points rank as ``+inf``).

    Notes
    -----
    Yang's code moves the fireflies once more after the last evaluation; those positions are never
    evaluated, so that move is skipped. The best point returned is the best ever evaluated.

    Examples
    --------
    >>> import numpy as np
    >>> from fpid_core.optimize import firefly
    >>> res = firefly("sphere", [(-5, 5)] * 3, n=10, generations=200, seed=0)
    >>> res.nfev, bool(res.fun < 1e-3)
    (2000, True)
    """
    fun = _fun(fun)
    lo, hi = _bounds(bounds)
    s = _checks.seed(_resume_seed(seed, resume))
    options = dict(
        n=_checks.integer("n", n, 2),
        generations=_checks.integer("generations", generations, 1),
        alpha=_checks.real("alpha", alpha, minimum=0.0),
        beta_min=_checks.real("beta_min", beta_min, minimum=0.0),
        beta0=_checks.real("beta0", beta0),
        gamma=_checks.real("gamma", gamma, minimum=0.0),
        alpha_decay=_checks.real("alpha_decay", alpha_decay, positive=True),
        normalized_distance=bool(normalized_distance),
        max_evals=0 if max_evals is None else _checks.integer("max_evals", max_evals, 1),
    )
    return _run("firefly", fun, lo, hi, s, vectorized, callback, resume, options)


def pso(
    fun: Union[Callable, str],
    bounds: Any,
    *,
    n: int = 20,
    generations: int = 1000,
    chi: float = 0.7298,
    c1: float = 2.05,
    c2: float = 2.05,
    velocity_clamp: Optional[float] = None,
    seed: Union[int, np.random.Generator, None] = None,
    vectorized: bool = False,
    callback: Optional[Callable] = None,
    max_evals: Optional[int] = None,
    resume: Optional[dict] = None,
) -> OptimizeResult:
    """Minimise ``fun`` over a box with a global-best particle swarm (Clerc-Kennedy constriction).

    ``v = chi (v + c1 r1 (p_i - x) + c2 r2 (g - x))``, ``x = x + v`` with ``r1, r2`` uniform per coordinate,
    ``p_i`` the particle's best and ``g`` the swarm's best. A particle leaving the box is put back on the
    bound and that velocity component is zeroed. Initial velocities are ``(u - x0) / 2`` with ``u``
    uniform in the box.

    Parameters
    ----------
    fun, bounds, n, generations, seed, vectorized, callback, max_evals, resume
        As for :func:`firefly`.
    chi : float, optional
        Constriction factor (0.7298 for ``c1 + c2 = 4.1``).
    c1, c2 : float, optional
        Weights of the personal and the global best.
    velocity_clamp : float or None, optional
        Limit each velocity component to this fraction of the bound width; None for no limit.

    Returns
    -------
    OptimizeResult
        As for :func:`firefly`.

    Examples
    --------
    >>> from fpid_core.optimize import pso
    >>> res = pso("rosenbrock", [(-2, 2)] * 2, n=20, generations=300, seed=1)
    >>> bool(res.fun < 1e-6)
    True
    """
    fun = _fun(fun)
    lo, hi = _bounds(bounds)
    s = _checks.seed(_resume_seed(seed, resume))
    options = dict(
        n=_checks.integer("n", n, 2),
        generations=_checks.integer("generations", generations, 1),
        chi=_checks.real("chi", chi, positive=True),
        c1=_checks.real("c1", c1, minimum=0.0),
        c2=_checks.real("c2", c2, minimum=0.0),
        velocity_clamp=0.0 if velocity_clamp is None else _checks.real("velocity_clamp", velocity_clamp, positive=True),
        max_evals=0 if max_evals is None else _checks.integer("max_evals", max_evals, 1),
    )
    return _run("pso", fun, lo, hi, s, vectorized, callback, resume, options)


def _run(name: str, fun: Any, lo: Any, hi: Any, seed: int, vectorized: Any, callback: Any, resume: Any,
         options: dict) -> OptimizeResult:
    """The optimizer ``name`` of the core on checked arguments, its settings recorded for resume and results."""
    _limits.check("population", options["n"], f"n (the {name} population per generation)")
    settings = _settings(name, lo, hi, seed, **options)
    raw = getattr(_core, name)(
        fun,
        lo,
        hi,
        vectorized=bool(vectorized),
        **options,
        seed=seed,
        progress=_progress(callback, settings),
        resume=_check_resume(resume, settings),
    )
    return _result(raw, seed, settings)


def benchmark_function(name: str, X: Any) -> np.ndarray | float:
    """Evaluate a builtin test function (the C++ one the optimizers use) on the rows of ``X``.

    Parameters
    ----------
    name : {"sphere", "rosenbrock", "rastrigin", "ackley"}
    X : array_like, shape (m, d) or (d,)

    Returns
    -------
    ndarray, shape (m,) or scalar float for 1-d ``X``
    """
    if name not in BUILTIN_FUNCTIONS:
        raise ValueError(f"name must be one of {', '.join(BUILTIN_FUNCTIONS)}; got {name!r}")
    a = np.asarray(X, dtype=float)
    if a.ndim == 1:
        return float(_core.benchmark_function(name, a[None, :])[0])
    if a.ndim != 2:
        raise ValueError(f"X must have shape (m, d) or (d,), got shape {a.shape}")
    return _core.benchmark_function(name, a)
