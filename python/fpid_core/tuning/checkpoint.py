"""Checkpoints of a tuning run: where its search stands, with the settings, seed and fpid version it belongs
to, written atomically; resuming checks all three and continues bit for bit.

A checkpoint's ``state`` (:mod:`.staged`) is ``{"finished": [...], "running": ...}``: the record of every stage
that ended (its best point, cost, history, evaluations) and the optimizer's complete state in the stage running
(None: it starts afresh), so that a run stopped in any stage resumes there, the stages before it read back
instead of searched again. A single optimizer run is a one-stage recipe.

A ``kanayama_base="tuned"`` run is two searches in one file: the law's, whose checkpoints are those of a
Kanayama run, then the correction's, whose checkpoints also carry the law's result (``kanayama_base``), which a
resume takes from there (:func:`carried_base`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
from collections.abc import Mapping
from typing import Any

from .. import _version
from .container import CHECKPOINT_FORMAT, canonical, normalized, read_container, real_of, reals_of, write_container

# A scenario whose reference has more samples than this is stored in a checkpoint by the SHA-256 of its
# samples (and disturbance), not the samples: the run resuming has them anyway, and a 2M-sample path made
# every checkpoint 237 MB and most of a generation's time. The result file still holds the whole path.
INLINE_SAMPLES = 10_000


@dataclasses.dataclass(frozen=True)
class Checkpoints:
    """How a run checkpoints: to ``path`` (None: nowhere) every ``every`` generations, continuing ``resume``
    (a checkpoint's path; None: from the start), its checkpoints carrying ``carried`` besides its own state
    (a correction's: the result of the Kanayama law tuned before it)."""

    path: Any = None
    every: int = 10
    resume: Any = None
    carried: Mapping[str, Any] | None = None

    def write(self, settings_json: dict, state: dict, elapsed: float, seed: int) -> None:
        """Write ``state`` with the run's settings (as :func:`checkpoint_settings` gives them: compute those
        once per run) and what the checkpoints carry, atomically."""
        content = {"version": _version.__version__, "seed": seed, "elapsed": elapsed, "settings": settings_json,
                   "state": state, **(self.carried or {})}
        write_container(self.path, CHECKPOINT_FORMAT, content)


def checkpoint_settings(settings_json: dict) -> dict:
    """The run's settings as a checkpoint stores and compares them: large references by content hash."""
    scenarios = settings_json.get("scenarios")
    if not isinstance(scenarios, list):
        return settings_json
    out = []
    for rec in scenarios:
        ref = rec.get("reference") if isinstance(rec, dict) else None
        t = ref.get("t") if isinstance(ref, dict) else None
        if isinstance(t, list) and len(t) > INLINE_SAMPLES:
            rec = dict(rec)
            for key in ("reference", "disturbance"):
                if rec.get(key) is not None:
                    digest = hashlib.sha256(canonical(rec[key]).encode()).hexdigest()
                    rec[key] = {"sha256": digest, "samples": len(t)}
        out.append(rec)
    return {**settings_json, "scenarios": out}


def _differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            out += _differences(a.get(k, "<missing>"), b.get(k, "<missing>"), f"{prefix}{k}.")
        return out
    if a == b:
        return []
    where = prefix[:-1]
    if isinstance(a, (list, dict)) or isinstance(b, (list, dict)):
        return [f"{where} differs"]
    return [f"{where}: checkpoint {a!r}, now {b!r}"]


def _state_from_json(state: Any, where: str) -> dict:
    if not isinstance(state, dict):
        raise ValueError(f"{where}: the optimizer state is missing")
    out = dict(state)
    try:
        for key in ("x", "f", "v", "p", "pf", "best_x", "history"):
            if key in out:
                out[key] = reals_of(out[key], key)
        for key in ("alpha", "best_f"):
            if key in out:
                out[key] = real_of(out[key], key)
        if isinstance(out.get("settings"), dict):
            st = dict(out["settings"])
            st["lower"] = reals_of(st["lower"], "lower").tolist()
            st["upper"] = reals_of(st["upper"], "upper").tolist()
            out["settings"] = st
    except (KeyError, ValueError) as e:
        raise ValueError(f"{where} is corrupt: {e}") from None
    return out


def _read(path: Any, settings: dict | None) -> tuple[dict, str]:
    # The content of a checkpoint of this fpid version and, given `settings`, of a run with those settings.
    where = f"checkpoint {os.fspath(path)!r}"
    c = read_container(path, CHECKPOINT_FORMAT, "checkpoint")
    version = c.get("version")
    if version != _version.__version__:
        raise ValueError(
            f"{where} was written by fpid {version}; this is fpid {_version.__version__} (resume with the version that wrote it)"
        )
    if settings is None:
        return c, where
    saved = c.get("settings")
    if not isinstance(saved, dict):
        raise ValueError(f"{where} is corrupt: no settings")
    ours = {k: v for k, v in checkpoint_settings(normalized(settings)).items() if k != "threads"}
    theirs = {k: v for k, v in saved.items() if k != "threads"}
    diff = _differences(theirs, ours)
    if diff:
        shown = "; ".join(diff[:5]) + (f"; and {len(diff) - 5} more" if len(diff) > 5 else "")
        raise ValueError(f"{where} belongs to a run with other settings: {shown}")
    return c, where


def _elapsed(c: dict) -> float:
    elapsed = c.get("elapsed", 0.0)
    return float(elapsed) if isinstance(elapsed, (int, float)) else 0.0


def load_staged_checkpoint(path: Any, settings: dict) -> tuple[list[dict], dict | None, float]:
    """The finished stages' records, the running stage's optimizer state (None: it starts afresh) and the
    elapsed time a run's checkpoint holds; ValueError if it belongs to another run (other settings, seed or fpid
    version; the thread count may differ) or is corrupt."""
    c, where = _read(path, settings)
    state = c.get("state")
    if not isinstance(state, dict) or not isinstance(state.get("finished"), list):
        raise ValueError(f"{where} is corrupt: it holds no stages")
    try:
        finished = []
        for k, stage in enumerate(state["finished"]):
            if not isinstance(stage, dict):
                raise ValueError(f"stage {k + 1} is not a record")
            finished.append({**stage, "x": reals_of(stage["x"], "x"), "fun": real_of(stage["fun"], "fun"),
                             "history": reals_of(stage["history"], "history").tolist()})
    except (KeyError, ValueError) as e:
        raise ValueError(f"{where} is corrupt: {e}") from None
    running = state.get("running")
    return finished, None if running is None else _state_from_json(running, where), _elapsed(c)


def carried_base(path: Any) -> dict | None:
    """The Kanayama law's result a correction's checkpoint carries (``x``, ``fun``, ``nfev``, ``elapsed``), or
    None when ``path`` is a checkpoint of the law's own search; ValueError for a checkpoint of another fpid
    version or a corrupt one."""
    c, where = _read(path, None)
    base = c.get("kanayama_base")
    if base is None:
        return None
    try:
        return {"x": reals_of(base["x"], "x").tolist(), "fun": real_of(base["fun"], "fun"),
                "nfev": int(base["nfev"]), "elapsed": real_of(base["elapsed"], "elapsed")}
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{where} is corrupt: kanayama_base: {e}") from None
