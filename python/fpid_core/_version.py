"""The installed distribution's version, in a module of its own so that any module can import it without a cycle."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("fpid")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without metadata
    __version__ = "0+unknown"
