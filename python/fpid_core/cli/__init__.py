"""The ``fpid`` command line (also ``python -m fpid_core``).

Exit codes: 0 success, 1 an error the message explains (bad configuration, unreadable file, ...), 2 a usage
error, 130 interrupted by Ctrl-C (whatever was finished is still written).
"""

from ._common import EXIT_ERROR, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, CommandError, default_config_text
from .main import build_parser, main

__all__ = ["EXIT_ERROR", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_USAGE", "CommandError", "build_parser", "default_config_text", "main"]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
