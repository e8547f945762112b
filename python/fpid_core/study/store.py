"""A study's results folder: the manifest, one Parquet file of rows per finished task, the tuned gains.

Layout of ``DIR``::

    manifest.json        the spec (canonical), its digest, fpid's version, the task count
    rows/<task>.parquet  the rows of one task, written atomically (temporary file, then rename)
    tuned/<task>.json    the gains and controller record of one tuning

``pandas.read_parquet(DIR / "rows")`` reads the whole dataset. A task is done exactly when its rows file
exists, so a study killed at any point resumes without losing or duplicating a row. Only the study's client
process writes here (workers return their rows), so there is one writer.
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


def _pyarrow() -> Any:
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError as e:
        # pyarrow >= 23 imports only under numpy 2: say what failed, not just that it did.
        raise ImportError(f"fpid study needs pyarrow (and dask[distributed]): `pip install fpid[study]` "
                          f"({e}; with numpy < 2 use pyarrow < 23)") from None
    return pyarrow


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
            try:
                old = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, ValueError) as e:
                raise ValueError(f"{manifest}: not a study manifest ({e})") from None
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
            record = {"schema": MANIFEST, "name": spec.name, "digest": spec.digest(), "fpid_version": __version__,
                      "tasks": n_tasks, "spec": json.loads(spec.canonical())}
            _io.atomic_write_text(manifest, json.dumps(record, indent=1, sort_keys=True) + "\n")
        return store

    def done(self, key: str) -> bool:
        return (self.rows_dir / f"{key}.parquet").is_file()

    def tuned(self, key: str) -> dict[str, Any] | None:
        """The stored gains of a finished tuning (None: it failed)."""
        return _io.decode_nonfinite(json.loads((self.tuned_dir / f"{key}.json").read_text(encoding="utf-8")))

    def commit(self, key: str, rows: list[dict[str, Any]], tuned: Any = False) -> None:
        """Write a task's rows (and a tuning's gains first: a rows file means everything of it is there)."""
        pa = _pyarrow()
        if tuned is not False:
            _io.atomic_write_text(self.tuned_dir / f"{key}.json", json.dumps(_io.jsonable(tuned)) + "\n")
        buf = io.BytesIO()
        schema = pa.schema([(name, pa.type_for_alias(kind)) for name, kind in COLUMNS.items()])
        pa.parquet.write_table(pa.Table.from_pylist(rows, schema=schema), buf)
        _io.atomic_write(self.rows_dir / f"{key}.parquet", buf.getvalue())
