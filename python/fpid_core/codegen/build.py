"""Generated C as an object: written to a folder, or compiled with the system's C compiler and loaded (ctypes)."""

from __future__ import annotations

import ctypes
import os
import shlex
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from .._io import atomic_write_text
from ..control.base import Controller

#: What compile_and_load passes to the compiler besides -shared -fPIC: ISO C99 (so GCC does not contract a * b + c
#: into a fused multiply-add, which would change the last bits) and optimised.
DEFAULT_FLAGS = ("-std=c99", "-O2", "-ffp-contract=off")
#: The warning flags the generated code is kept clean under (tests compile with them and -Werror).
STRICT_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wconversion")


@dataclass(frozen=True)
class CSource:
    """A generated ``NAME.h`` and ``NAME.c``.

    Attributes
    ----------
    name : str
        The C prefix of every public symbol.
    kind : {"fis", "controller"}
        ``NAME_eval`` (a fuzzy system) or ``NAME_init`` / ``NAME_reset`` / ``NAME_step`` (a tracking controller).
    precision : {"double", "single"}
    files : dict of str to str
        File name -> text.
    n_inputs, n_outputs : int
        Of a fuzzy system (0 for a controller).
    deviation : float or None
        Form "table": the largest deviation of the lookup table(s) from the exact FLC, measured over a dense
        grid of the input ranges at export time; None for the exact form.
    """

    name: str
    kind: str
    precision: str
    files: dict[str, str] = field(repr=False)
    n_inputs: int = 0
    n_outputs: int = 0
    deviation: float | None = None

    @property
    def header(self) -> str:
        return self.files[f"{self.name}.h"]

    @property
    def source(self) -> str:
        return self.files[f"{self.name}.c"]

    def write(self, out: str | os.PathLike, force: bool = False) -> list[Path]:
        """Write the files into folder ``out`` (created if missing), each atomically.

        Raises
        ------
        FileExistsError
            If a file exists and ``force`` is false (nothing is written then).
        OSError
            If ``out`` is not a writable folder.
        """
        folder = Path(out)
        if folder.exists() and not folder.is_dir():
            raise NotADirectoryError(f"--out {os.fspath(out)!r} exists and is not a folder")
        targets = [folder / n for n in self.files]
        existing = [os.fspath(t) for t in targets if t.exists()]
        if existing and not force:
            raise FileExistsError(f"{', '.join(existing)} already exist{'s' if len(existing) == 1 else ''}; "
                                  "pass force=True (--force) to overwrite")
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise OSError(e.errno, f"cannot create the output folder {os.fspath(out)!r}: {e.strerror}") from None
        if not os.access(folder, os.W_OK):
            raise PermissionError(f"the output folder {os.fspath(out)!r} is not writable")
        return [atomic_write_text(t, self.files[t.name]) for t in targets]


def find_compiler(compiler: str | None = None) -> str | None:
    """The C compiler to use: ``compiler``, else ``$CC``, else the first of cc, gcc, clang on the PATH; None if none."""
    for c in ([compiler] if compiler else []) + ([os.environ["CC"]] if os.environ.get("CC") else []) + ["cc", "gcc", "clang"]:
        exe = shlex.split(c)[0] if c else ""
        if exe and shutil.which(exe):
            return c
    return None


def compile_source(src: CSource, out: Path, compiler: str | None = None, flags: Sequence[str] = DEFAULT_FLAGS,
                   shared: bool = True) -> Path:
    """Compile ``src`` into ``out`` (a shared library, or an object file with ``shared=False``); returns ``out``.

    Raises
    ------
    RuntimeError
        If no C compiler is found, or it fails (the message holds its output).
    """
    cc = find_compiler(compiler)
    if cc is None:
        raise RuntimeError("no C compiler found: install cc, gcc or clang, or set $CC")
    with tempfile.TemporaryDirectory(prefix="fpid-codegen-") as tmp:
        src.write(tmp)
        cmd = shlex.split(cc) + list(flags) + (["-shared", "-fPIC"] if shared else ["-c"]) + \
            [str(Path(tmp) / f"{src.name}.c"), "-o", str(out)] + (["-lm"] if shared else [])
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{shlex.join(cmd)} failed ({proc.returncode}):\n{proc.stderr}")
    return out


def compile_and_load(src: CSource, compiler: str | None = None, flags: Sequence[str] = DEFAULT_FLAGS) -> Any:
    """Compile generated C with the system's C compiler into a temporary folder and load it.

    Parameters
    ----------
    src : CSource
        From :func:`export_fis`, :func:`export_controller` or :func:`export_result`.
    compiler : str, optional
        The compiler command (default: ``$CC``, else cc, gcc or clang).
    flags : sequence of str, optional
        Compiler flags (default :data:`DEFAULT_FLAGS`); -shared -fPIC are added.

    Returns
    -------
    GeneratedFIS or GeneratedController
        A callable fuzzy system, or a controller :func:`fpid_core.simulate` runs in the C++ loop.

    Raises
    ------
    RuntimeError
        If no C compiler is found or compilation fails.
    """
    if not isinstance(src, CSource):
        raise TypeError(f"src must be a CSource (from fpid_core.codegen.export_*), got {type(src).__name__}")
    tmp = tempfile.mkdtemp(prefix="fpid-codegen-")
    try:
        lib_path = compile_source(src, Path(tmp) / f"lib{src.name}.so", compiler, flags)
        lib = ctypes.CDLL(str(lib_path))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)  # a loaded library stays mapped
    return GeneratedFIS(src, lib) if src.kind == "fis" else GeneratedController(src, lib)


class GeneratedFIS:
    """A generated ``NAME_eval`` loaded with ctypes: ``evaluate(X)`` like :meth:`fpid_core.FIS.evaluate`."""

    def __init__(self, src: CSource, lib: ctypes.CDLL) -> None:
        self.source, self._lib = src, lib
        self._dtype = np.float64 if src.precision == "double" else np.float32
        self._fn = getattr(lib, f"{src.name}_eval")
        self._fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p]  # addresses into numpy arrays
        self._fn.restype = ctypes.c_int

    def evaluate(self, X: Any) -> Any:
        """Outputs for one input vector (shape (n_inputs,)) or a batch (n, n_inputs), as FIS.evaluate shapes them."""
        x = np.asarray(X, dtype=float)
        one = x.ndim == 1
        x2 = np.ascontiguousarray(np.atleast_2d(x), dtype=self._dtype)
        if x2.ndim != 2 or x2.shape[1] != self.source.n_inputs:
            raise ValueError(f"X must have shape ({self.source.n_inputs},) or (n, {self.source.n_inputs}); got {x.shape}")
        y = np.empty((x2.shape[0], self.source.n_outputs), dtype=self._dtype)
        xp, yp, xs, ys, fn = x2.ctypes.data, y.ctypes.data, x2.strides[0], y.strides[0], self._fn
        for i in range(x2.shape[0]):
            fn(xp + i * xs, yp + i * ys)
        y = y.astype(float)
        if one:
            return float(y[0, 0]) if y.shape[1] == 1 else y[0]
        return y[:, 0] if y.shape[1] == 1 else y

    __call__ = evaluate


def _address(lib: ctypes.CDLL, symbol: str) -> int:
    """The address of the function ``symbol`` in ``lib`` (AttributeError if it has none)."""
    address = ctypes.cast(getattr(lib, symbol), ctypes.c_void_p).value
    if address is None:
        raise OSError(f"{symbol} is at address 0 in the loaded library")
    return address


class GeneratedController(Controller):
    """A generated controller loaded with ctypes, stepped by the C++ rollout through function pointers.

    :func:`fpid_core.simulate` (and a :class:`fpid_core.PopulationCost`) run it like a core controller, with
    Python out of the loop: every rollout copies the C state block, binds the robot through ``NAME_init`` and
    calls ``NAME_step`` once per sample. Its gains are compiled in (``n_gains`` is 0).
    """

    def __init__(self, src: CSource, lib: ctypes.CDLL) -> None:
        self.source, self._lib = src, lib  # the library must stay loaded while the core holds its addresses
        size = getattr(lib, f"{src.name}_state_size")
        size.restype, size.argtypes = ctypes.c_ulong, []
        init, step = (_address(lib, f"{src.name}_{fn}") for fn in ("init", "step"))
        self._core = _core.CController(init, step, int(size()), src.precision == "single")

    def with_gains(self, gains: Any) -> Controller:
        raise TypeError("a generated controller's gains are compiled in: export the controller with other gains")

    def _describe(self) -> str:
        return f"{self.source.name} ({self.source.precision})"
