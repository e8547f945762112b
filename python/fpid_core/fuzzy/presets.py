"""Fuzzy systems from the literature."""

from __future__ import annotations

from .. import _core
from .fis import FIS


def paper_flc(*, sigma: float = 0.1416, clamp_inputs: bool = True, no_fire_value: float | None = None) -> FIS:
    """The fuzzy logic controller of Mohamed & Abbas (Table 1, Fig. 5).

    Two inputs, ``E`` (scaled error) and ``CE`` (scaled change of error), one output ``u``, each on
    ``[-1, 1]`` with seven Gaussian sets NB, NM, NS, Z, PS, PM, PB centred at ``-1, -2/3, ..., 1``;
    the 49 rules of Table 1; AND = min, implication = min, aggregation = max, centroid.

    Parameters
    ----------
    sigma : float, optional
        Width of every Gaussian set. The default 0.1416 makes neighbouring sets cross at 0.5.
    clamp_inputs : bool, optional
        Clip the inputs to ``[-1, 1]`` before fuzzification (the saturation of the paper's input
        scaling). Default True.
    no_fire_value : float or None, optional
        Output when no rule fires; None gives the middle of the output range, as MATLAB.

    Returns
    -------
    FIS
    """
    if not isinstance(sigma, (int, float)) or not sigma > 0:
        raise ValueError(f"sigma must be a positive number, got {sigma!r}")
    return FIS._from_spec(_core.paper_flc_spec(float(sigma)), clamp_inputs=clamp_inputs, no_fire_value=no_fire_value)
