"""The paper: what Mohamed & Abbas publish (:mod:`.published`), their experiments as data and runner
(:mod:`.experiments`), and the held-out protocol that ``fpid reproduce`` runs (:mod:`.protocol`).

Only the published numbers are imported here; the runners are submodules, imported when used.
"""

from . import published
from .published import *  # noqa: F403 - the published numbers are this package's face

__all__ = list(published.__all__)


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
