"""The one writer of Markdown tables (private): every table fpid writes (results.md, a study's summary, the
README's generated tables) comes from here, so they align alike."""

from __future__ import annotations


def md_table(head: list[str], rows: list[list[str]], left: int | None = None) -> list[str]:
    """A markdown table, the one writer of them: the first ``left`` columns text, aligned left, the others numbers,
    aligned right (default: the first, or the first two after a "controller" head)."""
    if left is None:
        left = 2 if len(head) > 2 and head[1] == "controller" else 1
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] * left + ["---:"] * (len(head) - left)) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return lines
