"""Running a study: serially in this process, or as tasks on a Dask cluster.

Without a client the tasks run one after the other here (the reference a distributed run must equal, row
for row). With a ``distributed.Client`` each tuning is one task and each Monte Carlo batch another that
depends on it; results come back to this process, which commits each task's rows as it arrives
(:class:`~.store.Store`). A task that fails inside is a row with its error; a worker that dies has its tasks
re-run elsewhere by Dask. Ctrl-C stops the study: what was committed stays, ``resume=True`` continues.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

from .. import _io
from .spec import StudySpec, load
from .store import Store
from .tasks import plan, run_monte_carlo, run_tuning


def run(
    spec: StudySpec | str | os.PathLike,
    out: str | os.PathLike,
    *,
    client: Any = None,
    resume: bool = False,
    progress: Callable[[int, int, str], Any] | None = None,
) -> dict[str, Any]:
    """Run a study and write its results folder.

    Parameters
    ----------
    spec : StudySpec or path
        A checked spec or a study TOML file (:func:`~.spec.load`).
    out : path
        The results folder (see :mod:`.store`); refused when it holds another study, or this one without
        ``resume``.
    client : distributed.Client, optional
        Where the tasks run; None runs them serially in this process.
    resume : bool
        Continue a study in ``out``: finished tasks are skipped, once their rows files are checked
        (:meth:`.store.Store.verify`).
    progress : callable, optional
        ``progress(done, total, message)`` after each committed task.

    Returns
    -------
    dict
        ``{"out", "tasks", "ran", "skipped", "failed_rows", "damaged", "elapsed_s"}``; ``damaged`` says, for each
        rows file a resume found damaged, what was wrong and where it was moved (its task ran again).
    """
    if not isinstance(spec, StudySpec):
        spec = load(spec)
    work = plan(spec)
    total = sum(1 + len(batches) for _, batches in work)
    store = Store.open(out, spec, resume, total)
    # One writer per results folder: two clients resuming the same study would both run (and write) its tasks.
    with _io.folder_lock(store.root, "fpid study"):
        for folder in (store.root, store.rows_dir, store.tuned_dir):
            _io.clean_temporaries(folder, "*")  # a killed client's half-written files
        return _run(spec, work, total, store, client, progress)


def _run(spec: StudySpec, work: list, total: int, store: Store, client: Any,
         progress: Callable[[int, int, str], Any] | None) -> dict[str, Any]:
    t0 = time.perf_counter()
    finished, damaged = store.verify(work)
    done = len(finished)
    state = {"done": done, "failed": 0}

    def committed(key: str, rows: list[dict[str, Any]], tuned: Any = False) -> None:
        store.commit(key, rows, tuned)
        state["done"] += 1
        state["failed"] += sum(r["error"] is not None for r in rows)
        if progress is not None:
            progress(state["done"], total, key)

    if client is None:
        for t, batches in work:
            if t.key in finished:
                tuned = store.tuned(t.key)
            else:
                result = run_tuning(spec, t)
                tuned = result["tuned"]
                committed(t.key, result["rows"], tuned)
            for m in batches:
                if m.key not in finished:
                    committed(m.key, run_monte_carlo(spec, m, tuned)["rows"])
    else:
        _run_distributed(client, spec, store, work, finished, committed)
    return {"out": str(store.root), "tasks": total, "ran": state["done"] - done, "skipped": done,
            "failed_rows": state["failed"], "damaged": damaged, "elapsed_s": time.perf_counter() - t0}


def _tuned_of(result: dict[str, Any]) -> Any:
    return result["tuned"]


def _run_distributed(client: Any, spec: StudySpec, store: Store, work: list, finished: set[str],
                     committed: Callable) -> None:
    from distributed import as_completed

    futures = {}
    # pure=False: a task's key is ours (its spec's digest); Dask must not deduplicate or cache across studies.
    for t, batches in work:
        if t.key in finished:
            tuned: Any = store.tuned(t.key)
        else:
            ft = client.submit(run_tuning, spec, t, key=f"{spec.name}-{t.key}", pure=False)
            futures[ft] = ("tune", t)
            tuned = client.submit(_tuned_of, ft, key=f"{spec.name}-{t.key}-gains", pure=False)
        for m in (m for m in batches if m.key not in finished):
            fm = client.submit(run_monte_carlo, spec, m, tuned, key=f"{spec.name}-{m.key}", pure=False)
            futures[fm] = ("mc", m)
    try:
        for fut in as_completed(list(futures)):
            kind, task = futures.pop(fut)
            result = fut.result()
            if kind == "tune":
                committed(task.key, result["rows"], result["tuned"])
            else:
                committed(task.key, result["rows"])
    finally:
        for fut in futures:
            fut.cancel()
