#!/usr/bin/env bash
# Regenerate python/fpid_core/_core.pyi from the installed compiled module (tests/test_stubs.py checks it is
# complete). Needs: pip install pybind11-stubgen
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
pybind11-stubgen fpid_core._core -o "$out" --ignore-unresolved-names "typing_extensions.CapsuleType" >/dev/null
# The optimizer capsule is an opaque object to Python.
sed 's/typing_extensions\.CapsuleType/typing.Any/g' "$out/fpid_core/_core.pyi" > python/fpid_core/_core.pyi
rm -rf "$out"
echo "wrote python/fpid_core/_core.pyi"
