"""Module paths of fpid 0.1 that moved when the package was arranged by data-flow stage.

``import fpid_core.controllers`` (and every other path in :data:`MOVED`) still works for one release: it
returns the module at its new path and issues a :class:`DeprecationWarning` naming that path.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from types import ModuleType

from ._schema import deprecated

#: The release that removes the old paths.
REMOVED_IN = "0.3"

MOVED = {
    "fpid_core.robot": "fpid_core.plant.robot",
    "fpid_core.controllers": "fpid_core.control",
    "fpid_core.simulate": "fpid_core.rollout.simulate",
    "fpid_core.bound": "fpid_core.rollout.bound",
    "fpid_core.experiments": "fpid_core.paper.experiments",
    "fpid_core.protocol": "fpid_core.paper.protocol",
    "fpid_core.config": "fpid_core.cli.config",
}


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname: str, path: object = None, target: object = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = MOVED[spec.name]
        deprecated(f"{spec.name} moved to {new}; the old path will be removed in fpid {{removed_in}}", REMOVED_IN)
        # The module at its new path is returned as it is: one module object under two names.
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:
        pass


def install() -> None:
    if not any(isinstance(f, _MovedModules) for f in sys.meta_path):
        sys.meta_path.append(_MovedModules())
