"""Closed-loop tuning of a controller's gains: recipes, the staged tuner, checkpoints and results.

Stage 5 of the data flow: a rollout cost (:mod:`fpid_core.rollout`) searched by an optimizer
(:mod:`fpid_core.optimize`) as a recipe says.
"""

from . import recipes
from .recipes import RECIPES, Recipe
from .tuner import CONTROLLERS, OPTIMIZERS, TuneResult, default_bounds, load_result, tune

__all__ = ["CONTROLLERS", "OPTIMIZERS", "RECIPES", "Recipe", "TuneResult", "default_bounds", "load_result", "recipes", "tune"]
