"""Checkpoints of a single-stage run: the optimizer's complete state with the settings, seed and fpid
version it belongs to, written atomically; resuming checks all three and continues bit for bit."""

from __future__ import annotations

import hashlib
import os
from typing import Any

from .. import _version
from .container import CHECKPOINT_FORMAT, canonical, normalized, read_container, real_of, reals_of, write_container

# A scenario whose reference has more samples than this is stored in a checkpoint by the SHA-256 of its
# samples (and disturbance), not the samples: the run resuming has them anyway, and a 2M-sample path made
# every checkpoint 237 MB and most of a generation's time. The result file still holds the whole path.
INLINE_SAMPLES = 10_000
from .recipes import Recipe


def refuse_staged(rec: Recipe, checkpoint: Any, resume: Any) -> None:
    """ValueError if a checkpoint or resume is asked of a run that cannot write one (a staged recipe)."""
    for name, value in (("checkpoint", checkpoint), ("resume", resume)):
        if value is not None:
            raise ValueError(
                f"{name} needs a single-stage recipe on the full gains (e.g. recipe='paper'); recipe "
                f"{rec.name!r} has {len(rec.stages)} stage(s) on {rec.parametrization} gains"
            )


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


def load_checkpoint(path: Any, settings: dict) -> tuple[dict, float]:
    """The optimizer state and elapsed time a checkpoint holds; ValueError if it belongs to another run
    (other settings, seed or fpid version; the thread count may differ) or is corrupt."""
    where = f"checkpoint {os.fspath(path)!r}"
    c = read_container(path, CHECKPOINT_FORMAT, "checkpoint")
    version = c.get("version")
    if version != _version.__version__:
        raise ValueError(
            f"{where} was written by fpid {version}; this is fpid {_version.__version__} (resume with the version that wrote it)"
        )
    saved = c.get("settings")
    if not isinstance(saved, dict):
        raise ValueError(f"{where} is corrupt: no settings")
    ours = {k: v for k, v in checkpoint_settings(normalized(settings)).items() if k != "threads"}
    theirs = {k: v for k, v in saved.items() if k != "threads"}
    diff = _differences(theirs, ours)
    if diff:
        shown = "; ".join(diff[:5]) + (f"; and {len(diff) - 5} more" if len(diff) > 5 else "")
        raise ValueError(f"{where} belongs to a run with other settings: {shown}")
    elapsed = c.get("elapsed", 0.0)
    return _state_from_json(c.get("state"), where), float(elapsed) if isinstance(elapsed, (int, float)) else 0.0


def write_checkpoint(path: Any, settings_json: dict, state: dict, elapsed: float, seed: int) -> None:
    """Write the optimizer's complete state with the run's settings (as :func:`checkpoint_settings` gives
    them: compute those once per run), atomically."""
    content = {"version": _version.__version__, "seed": seed, "elapsed": elapsed, "settings": settings_json, "state": state}
    write_container(path, CHECKPOINT_FORMAT, content)
