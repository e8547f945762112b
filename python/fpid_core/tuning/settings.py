"""What :func:`~fpid_core.tuning.tune` is asked to do, checked: names, optimizer options and the recipe they make.

Every check names the parameter it refuses. :func:`effective_recipe` turns ``tune``'s search and cost
arguments into the one :class:`~fpid_core.recipes.Recipe` the run follows (stored with the result), and
:func:`run_options` checks the arguments that steer the run without changing its result (progress,
callback, checkpoints).
"""

from __future__ import annotations

import os
import sys
from typing import Any

import numpy as np

from .. import _checks
from . import recipes as _recipes
from .options import CONTROLLERS, OPTIMIZERS, OPTION_KINDS, choice, optimizer_options  # noqa: F401 (CONTROLLERS)
from .recipes import Recipe

def effective_recipe(recipe: Any, optimizer: Any, options: dict, cost: dict) -> Recipe:
    """The recipe a run follows: ``recipe`` (None: ``"default"``) with every override.

    Nothing but ``recipe`` chooses the recipe: ``optimizer`` replaces its stages by one run, an optimizer option
    goes to every stage whose optimizer takes it, a cost option replaces the recipe's. (:func:`tune` sets the
    box of ``bounds`` itself, once it knows the controller and the robot.)
    """
    rec = _recipes.get_recipe("default" if recipe is None else recipe)
    if optimizer is not None:
        stages: list[dict] = [{"optimizer": choice("optimizer", optimizer, OPTIMIZERS), **options}]
    else:
        # An option goes to every stage whose optimizer takes it (``normalized_distance`` to the firefly
        # only); one that no stage takes is reported by the first stage's check.
        takes = [{k: v for k, v in options.items() if k in OPTION_KINDS[st["optimizer"]]} for st in rec.stages]
        unused = {k: v for k, v in options.items() if not any(k in t for t in takes)}
        stages = [{**st, **t, **(unused if i == 0 else {})} for i, (st, t) in enumerate(zip(rec.stages, takes))]
    full = []
    for st in stages:
        st = dict(st)
        name = st.pop("optimizer")
        shrink = st.pop("shrink", None)
        full.append({"optimizer": name, **({} if shrink is None else {"shrink": shrink}),
                     **optimizer_options(name, st)})
    given = {k: v for k, v in cost.items() if v is not None}
    if given.get("smoothness"):
        given["smoothness_units"] = "raw"  # an explicit weight keeps its old meaning (zero means the same in any)
    if "weights" in given:
        given["weights"] = tuple(given["weights"])
    return rec.replace(stages=tuple(full), **given)


def run_options(progress: Any, callback: Any, checkpoint_every: Any, checkpoint: Any, resume: Any) -> tuple[bool, int]:
    """Check the arguments that steer a run; return whether the progress bar shows and ``checkpoint_every``.

    ``progress=None`` shows the bar when stderr is a terminal.
    """
    if progress is not None and not isinstance(progress, (bool, np.bool_)):
        raise TypeError(f"progress must be True, False or None, got {progress!r}")
    if callback is not None and not callable(callback):
        raise TypeError(f"callback must be callable or None, got {type(callback).__name__}")
    checkpoint_every = _checks.integer("checkpoint_every", checkpoint_every, 1)
    for name, value in (("checkpoint", checkpoint), ("resume", resume)):
        if value is not None and not isinstance(value, (str, os.PathLike)):
            raise TypeError(f"{name} must be a path or None, got {type(value).__name__}")
    if progress is None:
        isatty = getattr(sys.stderr, "isatty", None)
        return (bool(isatty()) if callable(isatty) else False), checkpoint_every
    return bool(progress), checkpoint_every
