#!/usr/bin/env bash
# Regenerate python/fpid_core/_core.pyi from the installed compiled module (tests/test_stubs.py checks it is
# complete). Needs: pip install pybind11-stubgen
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
pybind11-stubgen fpid_core._core -o "$out" --ignore-unresolved-names "typing_extensions.CapsuleType" >/dev/null
# The optimizer capsule is an opaque object to Python. A pointer argument defaulting to nullptr is written
# `name: Class = None`, which PEP 484 calls an implicit Optional (mypy rejects it): spell it `Class | None`.
# The generator writes an `__all__` the compiled module does not have (stubtest flags it): dropped.
sed -E -e 's/typing_extensions\.CapsuleType/typing.Any/g' -e 's/: ([A-Z][A-Za-z0-9_]*) = None/: \1 | None = None/g' \
  -e '/^__all__: /d' \
  "$out/fpid_core/_core.pyi" > python/fpid_core/_core.pyi
rm -rf "$out"
echo "wrote python/fpid_core/_core.pyi"
