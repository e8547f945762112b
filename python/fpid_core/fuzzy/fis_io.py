"""MATLAB ``.fis`` files: read and write."""

from __future__ import annotations

from .fis import FIS


class FisParseError(ValueError):
    """A malformed ``.fis`` file; the message names the line."""


def read_fis(path) -> FIS:  # placeholder until the reader lands
    raise NotImplementedError


def write_fis(fis: FIS, path) -> None:  # placeholder until the writer lands
    raise NotImplementedError
