"""Closed-loop tuning of a controller's gains: recipes, the staged tuner, checkpoints and results.

Stage 5 of the data flow: a rollout cost (:mod:`fpid_core.rollout`) searched by an optimizer
(:mod:`fpid_core.optimize`) as a recipe says. One module per job:

- :mod:`.tuner`: :func:`tune`, which runs the steps below in order.
- :mod:`.settings`: checks of ``tune``'s arguments, the optimizers' option kinds, the effective recipe.
- :mod:`.records`: controller, robot and scenario records (what a result stores) and the controller builder.
- :mod:`.bounds`: the default boxes, ``tune``'s ``bounds`` argument, the box a recipe searches.
- :mod:`.cost`: the cost of a run (one part per scenario), and the same cost rebuilt from saved settings.
- :mod:`.run`: :class:`~.run.Tuning`, one run fully specified, what ``tune`` and the paper's runner both run.
- :mod:`.staged`: the search: the recipe's stages one after the other (checkpoints, resume).
- :mod:`.checkpoint`, :mod:`.container`: checkpoints; the checksummed JSON files results and checkpoints are.
- :mod:`.progress`: the progress bar (tqdm).
- :mod:`.result`: :class:`TuneResult` and :func:`load_result`.
- :mod:`.fit`: a fuzzy system fitted to input-output data.
- :mod:`.quality`: the check after tuning against a Kanayama baseline.
- :mod:`.recipes`: the recipes and the staged optimizer run they share with the paper's experiments.
"""

from . import recipes
from .bounds import default_bounds
from .fit import FitResult, fit
from .recipes import RECIPES, Recipe
from .result import TuneResult, load_result
from .options import OPTIMIZERS
from .settings import CONTROLLERS
from .tuner import tune

__all__ = [
    "CONTROLLERS", "OPTIMIZERS", "RECIPES", "FitResult", "Recipe", "TuneResult", "default_bounds", "fit", "load_result",
    "recipes", "tune",
]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
