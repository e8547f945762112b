"""Regenerate the .fis fuzz corpus from the valid files in ``tests/data``.

Run from anywhere: ``python tests/fuzz_corpus/make_corpus.py``. The output is deterministic (fixed seed), so
re-running it leaves ``git status`` clean unless the seed files or this script changed. Each mutant is a
small, plausible damage a hand edit or another tool could do to a file:

- ``flip``: one byte XOR-ed with one random bit (may give invalid UTF-8);
- ``drop`` / ``dup``: one line removed / repeated;
- ``num``: one number replaced by NaN, inf, 1e308, -0, a huge integer, an empty string, ...;
- ``empty``: one ``Key=value`` line with its value removed;
- ``cut``: the file truncated at a random byte;
- ``swap``: two adjacent lines exchanged;
- ``range``: one ``Range=`` line set to an extreme pair (``[-1e308 1e308]``, an empty or subnormal width, ...).

Files are named ``<seed>__<kind>_<k>.fis`` and hold exactly what a parser would be given; ``MANIFEST.tsv``
records for each the mutation, the 1-based line it touched (in the mutant) and what changed.
"""

from __future__ import annotations

import random
import re
from pathlib import Path

HERE = Path(__file__).resolve().parent
DATA = HERE.parent / "data"
SEED = 20260101

# Replacements for a number token: non-finite spellings, overflow, extremes, signed zero, garbage.
NUMBERS = (
    "NaN", "nan", "inf", "-inf", "Inf", "1e308", "-1e308", "1e309", "-0", "-0.0", "0",
    "99999999999999999999999999999", "-99999999999999999999999999999", "1e-320", "4.9e-324", "",
    "1e", "--1", "0x10", "1,5", "1.2.3", "7.5", "-1", "1e-300", "2147483648", "-2147483649",
)  # fmt: skip
# Replacements for a whole Range: overflowing width, extreme magnitudes, subnormal and zero widths, reversed.
RANGES = (
    "[-1e308 1e308]", "[0 1.7976931348623157e308]", "[-1.7976931348623157e308 0]", "[1e300 1.0000000000000002e300]",
    "[5e-324 1e-323]", "[0 5e-324]", "[1 1]", "[2 1]", "[-0 0]", "[-1e200 1e200]",
)  # fmt: skip
NUMBER = re.compile(rb"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
# Mutations per seed file and kind; a few hundred files in all.
MANIFEST = "MANIFEST.tsv"  # file, mutation kind, 1-based line of the change, what changed
COUNTS = {"flip": 14, "drop": 6, "dup": 4, "num": 18, "empty": 4, "cut": 3, "swap": 3, "range": 4}


def mutate(data: bytes, kind: str, rng: random.Random) -> tuple[bytes, int, str]:
    """One mutant of ``data``: (bytes, 1-based line of the change in the mutant, what was done)."""
    lines = data.split(b"\n")

    def line_of(pos: int) -> int:
        return data.count(b"\n", 0, pos) + 1

    if kind == "flip":
        pos, bit = rng.randrange(len(data)), rng.randrange(8)
        b = bytearray(data)
        b[pos] ^= 1 << bit
        return bytes(b), line_of(pos), f"byte {pos} bit {bit}"
    if kind == "drop":
        k = rng.randrange(len(lines))
        return b"\n".join(lines[:k] + lines[k + 1 :]), k + 1, f"dropped {lines[k].decode('latin-1')!r}"
    if kind == "dup":
        k = rng.randrange(len(lines))
        return b"\n".join(lines[: k + 1] + lines[k:]), k + 2, f"repeated {lines[k].decode('latin-1')!r}"
    if kind == "swap":
        k = rng.randrange(len(lines) - 1)
        lines[k], lines[k + 1] = lines[k + 1], lines[k]
        return b"\n".join(lines), k + 1, f"swapped lines {k + 1} and {k + 2}"
    if kind == "num":
        spans = [m.span() for m in NUMBER.finditer(data)]
        a, b = rng.choice(spans)
        new = rng.choice(NUMBERS)
        return data[:a] + new.encode() + data[b:], line_of(a), f"{data[a:b].decode()!r} -> {new!r}"
    if kind == "empty":
        keyed = [k for k, line in enumerate(lines) if b"=" in line]
        k = rng.choice(keyed)
        key = lines[k].split(b"=", 1)[0]
        lines[k] = key + b"="
        return b"\n".join(lines), k + 1, f"emptied {key.decode().strip()}"
    if kind == "range":
        ranged = [k for k, line in enumerate(lines) if line.lower().startswith(b"range")]
        k = rng.choice(ranged)
        new = rng.choice(RANGES)
        lines[k] = b"Range=" + new.encode()
        return b"\n".join(lines), k + 1, f"Range -> {new}"
    if kind == "cut":
        pos = rng.randrange(1, len(data))
        return data[:pos], line_of(pos), f"cut at byte {pos}"
    raise ValueError(kind)


def generate(out_dir: Path) -> list[tuple[str, str, int, str]]:
    """Write the corpus and its manifest into ``out_dir``; returns the manifest rows."""
    rng = random.Random(SEED)
    for old in out_dir.glob("*.fis"):
        old.unlink()
    rows = []
    for src in sorted(DATA.glob("*.fis")):
        data = src.read_bytes()
        seen = {data}
        for kind, count in COUNTS.items():
            k = 0
            for _ in range(20 * count):
                if k == count:
                    break
                out, line, what = mutate(data, kind, rng)
                if out in seen:  # e.g. a dropped blank line that another mutant already dropped
                    continue
                seen.add(out)
                name = f"{src.stem}__{kind}_{k}.fis"
                (out_dir / name).write_bytes(out)
                rows.append((name, kind, line, what))
                k += 1
    with open(out_dir / MANIFEST, "w", encoding="utf-8", newline="\n") as f:
        f.write("file\tkind\tline\tchange\n")
        for row in rows:
            f.write("\t".join(str(c) for c in row) + "\n")
    return rows


def main() -> None:
    rows = generate(HERE)
    print(f"wrote {len(rows)} files and {MANIFEST} to {HERE}")


if __name__ == "__main__":
    main()
