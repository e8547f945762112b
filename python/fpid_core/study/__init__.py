"""Studies: campaigns of tunings crossed over paths, controllers, optimizers and seeds, each tuned controller
judged on Monte Carlo perturbations, run serially or on a Dask cluster (``fpid study``).

:func:`run` runs a study into a results folder (a Parquet dataset, one row per task and evaluation);
:func:`load` reads and checks a study file. Dask and pyarrow come with ``pip install fpid[study]``.
"""

from __future__ import annotations

from .runner import run
from .spec import SpecError, StudySpec, load, loads, parse
from .tasks import COLUMNS

__all__ = ["COLUMNS", "SpecError", "StudySpec", "load", "loads", "parse", "run"]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
