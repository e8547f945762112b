"""A study's results folder: the manifest, one Parquet file of rows per finished task, the tuned gains.

Layout of ``DIR``::

    manifest.json        the spec (canonical), its digest, fpid's version, the task count
    rows/<task>.parquet  the rows of one task, written atomically (temporary file, then rename)
    tuned/<task>.json    the gains and controller record of one tuning

``pandas.read_parquet(DIR / "rows")`` reads the whole dataset. A task is done exactly when its rows file
exists and holds that task's rows (:meth:`Store.verify`), so a study killed at any point resumes without losing or
duplicating a row. Only the study's client process writes here (workers return their rows), so there is one
writer.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path
from typing import Any

from .. import _io
from .._version import __version__
from .spec import StudySpec
from .tasks import COLUMNS

MANIFEST = "fpid-study/1"
TUNING = "fpid-study-tuning/1"  # a tuning's gains record, {"tuned": record or null}


def _pyarrow() -> Any:
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError as e:
        # pyarrow >= 23 imports only under numpy 2: say what failed, not just that it did.
        raise ImportError(f"fpid study needs pyarrow (and dask[distributed]): `pip install fpid[study]` "
                          f"({e}; with numpy < 2 use pyarrow < 23)") from None
    return pyarrow


def _schema(pa: Any) -> Any:
    return pa.schema([(name, pa.type_for_alias(kind)) for name, kind in COLUMNS.items()])


class Store:
    """The results folder of one study; :meth:`open` checks that it belongs to the spec."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.rows_dir = root / "rows"
        self.tuned_dir = root / "tuned"

    @classmethod
    def open(cls, root: str | os.PathLike, spec: StudySpec, resume: bool, n_tasks: int) -> Store:
        """The folder for ``spec``: created, or (``resume``) one holding the same study.

        Raises
        ------
        ValueError
            When the folder holds results of another study, or results at all without ``resume``.
        """
        root = Path(root)
        if root.exists() and not root.is_dir():
            raise ValueError(f"--out {str(root)!r} is a file, not a folder")
        store = cls(root)
        manifest = root / "manifest.json"
        if manifest.exists():
            old = _io.read_json(manifest, "study manifest")
            if not isinstance(old, dict):
                raise ValueError(f"study manifest {str(manifest)!r} is corrupt: not a JSON object")
            if old.get("digest") != spec.digest():
                raise ValueError(f"{root} holds the results of another study ({old.get('name')!r}, spec digest "
                                 f"{str(old.get('digest'))[:12]}); choose another --out")
            if not resume:
                raise ValueError(f"{root} already holds this study's results; pass --resume to continue it")
        elif root.exists() and any(root.iterdir()):
            raise ValueError(f"{root} is not empty and holds no study manifest; choose another --out")
        store.rows_dir.mkdir(parents=True, exist_ok=True)
        store.tuned_dir.mkdir(exist_ok=True)
        if not manifest.exists():
            record = {"name": spec.name, "digest": spec.digest(), "tasks": n_tasks,
                      "spec": json.loads(spec.canonical())}
            _io.atomic_write_text(manifest, _io.dumps_envelope(MANIFEST, record, indent=1))
        return store

    def verify(self, work: list) -> tuple[set[str], list[str]]:
        """The keys of the planned tasks (``work``, :func:`.tasks.plan`) whose rows are whole, and a note for each
        damaged rows file, which is moved to ``damaged/`` so that its task runs again.

        A rows file is whole when it is a readable Parquet file with this fpid's columns whose rows are exactly
        the task's (its key in every row, the evaluations it plans); a tuning's also needs its gains record. A
        file of ``rows/`` that is no planned task's is refused: readers of the folder would count its rows too.

        Raises
        ------
        ValueError
            Naming a file of ``rows/`` that belongs to no task of this study.
        """
        expected: dict[str, tuple[str, list[int]]] = {}
        tunings = set()
        for t, batches in work:
            expected[t.key] = ("nominal", [-1])
            tunings.add(t.key)
            for m in batches:
                expected[m.key] = (m.kind, list(m.evaluations))
        # Parquet readers skip names starting with "." or "_" (and so do the temporaries of atomic_write).
        listed = sorted(p for p in self.rows_dir.iterdir() if not p.name.startswith((".", "_")))
        foreign = [p for p in listed if p.suffix != ".parquet" or p.stem not in expected]
        if foreign:
            raise ValueError(
                f"{foreign[0]} is not the rows file of any task of this study"
                + (f" (nor are {len(foreign) - 1} other file(s) of rows/)" if len(foreign) > 1 else "")
                + "; pandas.read_parquet reads every file of rows/, so its rows would be counted as well: move it out "
                "of rows/ and resume"
            )
        done: set[str] = set()
        notes: list[str] = []
        for path in listed:
            kind, evaluations = expected[path.stem]
            problem = self._rows_problem(path, kind, evaluations)
            if problem is None and path.stem in tunings:
                problem = self._tuned_problem(path.stem)
            if problem is None:
                done.add(path.stem)
            else:
                notes.append(f"{path} {problem}: moved to {self._set_aside(path)}, its task runs again")
        return done, notes

    def _rows_problem(self, path: Path, kind: str, evaluations: list[int]) -> str | None:
        """Why ``path`` is not the whole rows file of its task, or None."""
        pa = _pyarrow()
        try:
            data = _io.read_regular(path, "study rows file")
            f = pa.parquet.ParquetFile(pa.BufferReader(data))
            if not f.schema_arrow.equals(_schema(pa)):
                return f"does not have the columns of fpid {__version__}'s rows"
            table = f.read(columns=["task", "kind", "evaluation"]).to_pydict()
        except (OSError, ValueError, pa.lib.ArrowException) as e:
            return f"is not a readable Parquet file ({e})"
        if set(table["task"]) != {path.stem} or set(table["kind"]) != {kind}:
            return "holds the rows of another task"
        if table["evaluation"] != evaluations:
            return f"holds {len(table['evaluation'])} row(s) where its task has {len(evaluations)}"
        return None

    def _tuned_problem(self, key: str) -> str | None:
        try:
            record = self.tuned(key)
        except (OSError, ValueError) as e:
            return f"has no readable gains record ({e})"
        if record is not None and not (isinstance(record, dict) and "x" in record and "controller" in record):
            return "has a gains record without gains"
        return None

    def _set_aside(self, path: Path) -> Path:
        folder = self.root / "damaged"
        folder.mkdir(exist_ok=True)
        target, n = folder / path.name, 1
        while os.path.lexists(target):
            target, n = folder / f"{path.stem}.{n}{path.suffix}", n + 1
        os.replace(path, target)
        return target

    def tuned(self, key: str) -> dict[str, Any] | None:
        """The stored gains of a finished tuning (None: it failed)."""
        doc = _io.read_json(self.tuned_dir / f"{key}.json", "study tuning record")
        if isinstance(doc, dict) and doc.get("schema") == TUNING:
            doc = doc.get("tuned")
        return _io.decode_nonfinite(doc)  # a bare record: fpid 0.2

    def commit(self, key: str, rows: list[dict[str, Any]], tuned: Any = False) -> None:
        """Write a task's rows (and a tuning's gains first: a rows file means everything of it is there)."""
        pa = _pyarrow()
        if tuned is not False:
            _io.atomic_write_text(self.tuned_dir / f"{key}.json", _io.dumps_envelope(TUNING, {"tuned": tuned}))
        buf = io.BytesIO()
        pa.parquet.write_table(pa.Table.from_pylist(rows, schema=_schema(pa)), buf)
        _io.atomic_write(self.rows_dir / f"{key}.parquet", buf.getvalue())
