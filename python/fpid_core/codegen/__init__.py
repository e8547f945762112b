"""C code from fpid's fuzzy systems and tracking controllers, to run them without Python (issue 13).

:func:`export_fis` turns a :class:`fpid_core.FIS` into ``NAME.h`` / ``NAME.c`` with
``int NAME_eval(const double in[N_IN], double out[N_OUT])``; :func:`export_controller` (and
:func:`export_result`, from a tuning result file) turns a FuzzyPID, PID or Kanayama controller into a state struct
with ``NAME_init``, ``NAME_reset`` and ``NAME_step``. The code is C99, allocates nothing, has no mutable globals
and needs only ``<math.h>``; in double precision it computes what fpid's core computes, to the bit on the same
machine (docs/codegen.md). :func:`compile_and_load` compiles it with the system's C compiler and loads it, so the
generated controller can run in :func:`fpid_core.simulate`.
"""

from __future__ import annotations

import os
from typing import Any

from ..control.base import Controller
from ..fuzzy import FIS, FISTree
from ..plant.robot import Robot
from ..tuning.result import TuneResult, load_result
from .build import (DEFAULT_FLAGS, STRICT_FLAGS, CSource, GeneratedController, GeneratedFIS, compile_and_load,
                    find_compiler)
from .controller import export_controller_sources
from .fis import export_fis_sources
from .tree import export_tree_sources

__all__ = ["CSource", "GeneratedController", "GeneratedFIS", "closed_loop_check", "compile_and_load",
           "export_controller", "export_fis", "export_result", "find_compiler", "DEFAULT_FLAGS", "STRICT_FLAGS"]


def export_fis(fis: FIS | FISTree, name: str, precision: str = "double", samples: int = 101, sampling: str = "linspace",
               form: str = "exact", grid: int | tuple[int, int] | None = None) -> CSource:
    """C code of one fuzzy inference system.

    Parameters
    ----------
    fis : FIS or FISTree
        Any system the engine evaluates: every membership function, operator, implication, aggregation and
        defuzzifier, NOT, rule weights, several inputs and outputs, clamped inputs, the no-fire value. A tree
        (form "exact" only): one static function per member and the wiring in ``NAME_eval``; a member the
        exact form does not generate is refused, naming it.
    name : str
        Prefix of every public C symbol (``NAME_eval``, ``NAME_N_IN``): a C identifier.
    precision : {"double", "single"}, optional
        ``double``: the engine's numbers, to the bit with the same libm; ``single``: float throughout.
    samples, sampling : optional
        The output sampling of :meth:`FIS.evaluate` (101 linspace samples, MATLAB's).
    form : {"exact", "table"}, optional
        ``table`` (a system with 2 inputs and 1 output): the outputs at a grid of nodes over the input ranges,
        interpolated bilinearly, the inputs clipped to the ranges; ``.deviation`` is its measured largest
        deviation from the exact system.
    grid : int or (int, int), optional
        Nodes per input of the table (default 33 x 33).

    Returns
    -------
    CSource
        ``.files`` holds ``NAME.h`` and ``NAME.c``; ``.write(folder)`` writes them.
    """
    if isinstance(fis, FISTree):
        if form != "exact" or grid is not None:
            raise ValueError(f"a FIS tree is exported in form 'exact' only (got form={form!r}, grid={grid!r})")
        files = export_tree_sources(fis, name, precision, samples, sampling)
        return CSource(name, "fis", precision, files, fis.n_inputs, fis.n_outputs, None)
    files, deviation = export_fis_sources(fis, name, precision, samples, sampling, form, grid)
    return CSource(name, "fis", precision, files, fis.n_inputs, fis.n_outputs, deviation)


def export_controller(controller: Controller, name: str, precision: str = "double", form: str = "exact",
                      grid: int | tuple[int, int] | None = None, robot: Robot | None = None) -> CSource:
    """C code of a tracking controller: ``NAME_state``, ``NAME_init``, ``NAME_reset``, ``NAME_step``.

    Parameters
    ----------
    controller : FuzzyPID, PID or Kanayama
        With its gains, error frame, feed-forward and (FuzzyPID) its FLCs and output sampling.
    name : str
        Prefix of every public C symbol: a C identifier.
    precision : {"double", "single"}, optional
    form, grid : optional
        ``form="table"`` replaces each FLC of a FuzzyPID by a lookup table (see :func:`export_fis`).
    robot : Robot, optional
        The robot whose wheel speed and acceleration limits the controller's anti-windup holds against: they
        are compiled in. Required when the controller has ``anti_windup`` other than "none" (ValueError).

    Returns
    -------
    CSource
    """
    files, deviation = export_controller_sources(controller, name, precision, form=form, grid=grid, robot=robot)
    return CSource(name, "controller", precision, files, deviation=deviation)


def export_result(result: TuneResult | str | os.PathLike, name: str, precision: str = "double", form: str = "exact",
                  grid: int | tuple[int, int] | None = None) -> CSource:
    """:func:`export_controller` of a tuning result's controller (a :class:`TuneResult` or a saved result.json).

    The header also names the robot the gains were tuned on (its dt, half track and wheel sign are what
    ``NAME_init`` should be given) and the result's seed and cost; an anti-windup holds against that robot's
    wheel limits.
    """
    res = result if isinstance(result, TuneResult) else load_result(result)
    rob = res.robot()
    sign = "+1" if rob.wheel_sign == "left_minus_right" else "-1"
    about = [f"Tuned by fpid {res.version} (seed {res.seed}, cost {res.fun!r}) on a robot with dt = {rob.dt!r} s, "
             f"half track L = {rob.half_track!r} m, wheel sign {rob.wheel_sign} ({sign} for {name}_init)."]
    files, deviation = export_controller_sources(res.controller(), name, precision, about=about, form=form, grid=grid,
                                                 robot=rob)
    return CSource(name, "controller", precision, files, deviation=deviation)


def closed_loop_check(result: TuneResult | str | os.PathLike, src: CSource, window: str = "after_first_update",
                      compiler: str | None = None) -> list[dict[str, Any]]:
    """The generated controller against the tuned one on the result's own scenarios and robot.

    Compiles and loads ``src`` (see :func:`compile_and_load`) and runs both in :func:`fpid_core.simulate` on every
    tuning scenario. Returns one dict per scenario: ``mse_x``, ``mse_y``, ``mse_theta`` of the tuned controller,
    the same of the generated one (``generated_mse_x``, ...), and ``max_pose_difference`` (largest
    ``|x - x'|, |y - y'|, |theta - theta'|`` over the run).
    """
    from ..rollout import simulate

    res = result if isinstance(result, TuneResult) else load_result(result)
    gen = compile_and_load(src, compiler)
    rows = []
    for s in res.scenarios():
        rob = res.robot() if s.robot is None else s.robot
        a = simulate(s.reference, res.controller(), rob, s.initial_pose, s.disturbance)
        b = simulate(s.reference, gen, rob, s.initial_pose, s.disturbance)
        n = min(len(a.pose), len(b.pose))
        row: dict[str, Any] = {c: a.metrics[window][c] for c in ("mse_x", "mse_y", "mse_theta")}
        row.update({f"generated_{c}": b.metrics[window][c] for c in ("mse_x", "mse_y", "mse_theta")})
        row["max_pose_difference"] = float(abs(a.pose[:n] - b.pose[:n]).max()) if len(a.pose) == len(b.pose) else float("inf")
        rows.append(row)
    return rows


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
