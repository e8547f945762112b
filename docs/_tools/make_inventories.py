#!/usr/bin/env python3
"""Write the intersphinx inventories the documentation build reads (docs/_intersphinx/*.inv), offline.

The build machine has no internet, so ``intersphinx_mapping`` in docs/conf.py points at files committed here.
Where a real inventory is on disk it is copied; where none is, a minimal one is generated from the installed
package's names:

``python.inv``
    Copied from Debian's ``python3-doc`` (``/usr/share/doc/python3.X/html/objects.inv``): the real inventory.
``scipy.inv``
    Copied from Debian's ``python-scipy-doc`` (``/usr/share/doc/python-scipy-doc/html/objects.inv``, SciPy
    1.10): the real inventory of that release; its pages keep their paths across releases.
``numpy.inv``, ``matplotlib.inv``
    Debian ships neither inventory, so these are generated: every public class and function of ``numpy``,
    ``numpy.random.Generator``'s methods, ``numpy.typing.ArrayLike`` and the glossary's ``array_like``; and
    ``matplotlib.pyplot``'s functions, ``Figure``, ``Axes`` and its methods, ``FuncAnimation``. Each name is
    linked to the page that project's own Sphinx build gives it (numpy 2, matplotlib 3.8 and later); names
    that are not public objects are not listed, so a reference to them stays plain text rather than a
    broken link.

Run ``python docs/_tools/make_inventories.py`` (after ``apt-get install python3-doc python-scipy-doc``, with
numpy and matplotlib installed) and commit the files it writes. A machine with internet can instead save each
project's published ``objects.inv`` over these files; docs/conf.py reads whatever is there.
"""

from __future__ import annotations

import argparse
import glob
import inspect
import shutil
import sys
import zlib
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "_intersphinx"
DEBIAN = {
    "python.inv": "/usr/share/doc/python3.*/html/objects.inv",
    "scipy.inv": "/usr/share/doc/python-scipy-doc/html/objects.inv",
}


def _inventory(project: str, version: str, rows: list[tuple[str, ...]]) -> bytes:
    """An inventory in Sphinx's version-2 format: ``name domain:role priority uri dispname`` rows, compressed.

    A row is ``(name, domain:role, uri)`` or, for a label, ``(name, "std:label", uri, title)``.
    """
    head = (
        "# Sphinx inventory version 2\n"
        f"# Project: {project}\n"
        f"# Version: {version}\n"
        "# The remainder of this file is compressed using zlib.\n"
    ).encode()
    # "$" in the rows below stands for the name; "-" as the display name means "the name".
    body = "".join(f"{row[0]} {row[1]} {-1 if row[1] == 'std:label' else 1} {row[2].replace('$', row[0])} "
                   f"{row[3] if len(row) > 3 else '-'}\n" for row in sorted(set(rows)))
    return head + zlib.compress(body.encode())


def _role(obj: object) -> str | None:
    if inspect.isclass(obj):
        return "py:class"
    if callable(obj):
        return "py:function"
    return None


def numpy_rows() -> tuple[str, list[tuple[str, ...]]]:
    import numpy as np

    rows = []
    for name in sorted(getattr(np, "__all__", dir(np))):
        if name.startswith("_") or not hasattr(np, name):
            continue
        role = _role(getattr(np, name))
        if role is not None:
            rows.append((f"numpy.{name}", role, "reference/generated/$.html#$"))
    rows.append(("numpy.random.Generator", "py:class", "reference/random/generator.html#$"))
    rows.append(("numpy.random.default_rng", "py:function", "reference/random/generator.html#$"))
    for name, member in inspect.getmembers(np.random.Generator):
        if not name.startswith("_") and callable(member):
            rows.append((f"numpy.random.Generator.{name}", "py:method", "reference/random/generated/$.html#$"))
    rows.append(("numpy.typing.ArrayLike", "py:data", "reference/typing.html#$"))
    rows.append(("numpy.random.RandomState", "py:class", "reference/random/legacy.html#$"))
    rows += [(f"numpy.{c}", "py:data", "reference/constants.html#$") for c in ("inf", "nan", "pi", "e")]
    rows.append(("numpy", "py:module", "index.html#module-numpy"))
    # The terms and labels numpydoc's default type aliases point at ("array_like", "scalar").
    rows.append(("array_like", "std:term", "glossary.html#term-array_like"))
    rows.append(("arrays.scalars", "std:label", "reference/arrays.scalars.html#arrays-scalars", "Scalars"))
    return np.__version__, rows


def matplotlib_rows() -> tuple[str, list[tuple[str, ...]]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.axes import Axes

    rows = [
        ("matplotlib.figure.Figure", "py:class", "api/_as_gen/matplotlib.figure.Figure.html#$"),
        ("matplotlib.axes.Axes", "py:class", "api/axes_api.html#$"),
        ("matplotlib.animation.FuncAnimation", "py:class", "api/_as_gen/matplotlib.animation.FuncAnimation.html#$"),
    ]
    for name in plt.__all__ if hasattr(plt, "__all__") else dir(plt):
        obj = getattr(plt, name, None)
        if not name.startswith("_") and inspect.isfunction(obj) and obj.__module__ == "matplotlib.pyplot":
            rows.append((f"matplotlib.pyplot.{name}", "py:function", "api/_as_gen/$.html#$"))
    for name, member in vars(Axes).items():
        if not name.startswith("_") and inspect.isfunction(member):
            rows.append((f"matplotlib.axes.Axes.{name}", "py:method", "api/_as_gen/$.html#$"))
    return matplotlib.__version__, rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name, pattern in DEBIAN.items():
        found = sorted(glob.glob(pattern))
        if not found:
            print(f"{name}: {pattern} not found (apt-get install python3-doc python-scipy-doc); kept as it was")
            continue
        shutil.copyfile(found[-1], args.out / name)
        print(f"{name}: copied from {found[-1]}")
    generated = {"numpy.inv": ("NumPy", numpy_rows), "matplotlib.inv": ("Matplotlib", matplotlib_rows)}
    for name, (project, rows_of) in generated.items():
        version, rows = rows_of()
        (args.out / name).write_bytes(_inventory(project, version, rows))
        print(f"{name}: generated, {len(rows)} names from {project} {version}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
