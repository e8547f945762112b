"""The engine's speed targets of issues 14 and 15, measured in one run: ratios between benchmarks of one session.

- applying a parameter vector to the paper FLC in place (``BM_set_parameters``), against its 1 us target;
- a population of 20 rollouts whose rows carry their own FLC sets (``BM_population_flc``) against the same
  population on a fixed FLC (``BM_population``), 1 thread: target 1.3x;
- the paper FLC's single inference with this build against an older build (``--baseline BINARY``, e.g. one
  from before the operator families and hedges): target unchanged;
- a type-2 inference of the paper FLC against the type-1 one (``BM_type2_*``), when the binary has them:
  target 10x.

Every benchmark runs with ``--repetitions`` repetitions in random interleaving, and the fastest repetition of each
is compared: on a shared machine the others carry other people's load, which changes from one benchmark to the
next within the run (medians are kept in the file too). The two ratios that must not ride on the machine's drift
(the populations, and this build against the baseline) are measured in ``--rounds`` paired rounds instead, and
the median of the rounds' ratios is reported. Writes bench/raw/engine.json
(``tools/render_readme.py`` renders it into docs/fis_tuning.md) and prints the table. Run from the repository
root, with no other work on the machine:

    python bench/compare_engine.py --bench build/bench/bench/fpid_bench --baseline OLD_fpid_bench
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from report import machine_info, md_table  # noqa: E402

FILTER = "BM_set_parameters|BM_type2"
#: BM_type2_paper_flc's arguments (bench_fuzzy.cpp): 1 is the type-1 engine on the same inputs.
TYPE2_VARIANTS = {2: "lower = upper, Karnik-Mendel", 3: "footprint 0.9 / 0.2, Karnik-Mendel", 4: "footprint, EKM",
                  5: "footprint, IASC", 6: "footprint, EIASC"}


def run(binary: str, pattern: str, repetitions: int) -> dict[str, dict[str, Any]]:
    """The fastest and the median real and CPU time [s] per benchmark name, and the binary's context."""
    out = subprocess.run(
        [binary, f"--benchmark_filter={pattern}", f"--benchmark_repetitions={repetitions}",
         "--benchmark_enable_random_interleaving=true", "--benchmark_report_aggregates_only=true",
         "--benchmark_format=json"],
        check=True, capture_output=True, text=True).stdout
    data = json.loads(out)
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    stats: dict[str, dict[str, dict[str, float]]] = {"min": {}, "median": {}}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") in stats:
            stats[b["aggregate_name"]][b["run_name"]] = {"real_s": b["real_time"] * scale[b["time_unit"]],
                                                          "cpu_s": b["cpu_time"] * scale[b["time_unit"]]}
    return {"context": data["context"], "fastest": stats["min"], "medians": stats["median"]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", default="build/bench/bench/fpid_bench")
    ap.add_argument("--baseline", default=None, help="an older fpid_bench to time the paper FLC's inference against")
    ap.add_argument("--repetitions", type=int, default=10)
    ap.add_argument("--rounds", type=int, default=7, help="paired rounds of the ratios measured in pairs")
    ap.add_argument("--baseline-label", default="an older build", help="what the baseline build is, for the table")
    ap.add_argument("--out", default="bench/raw")
    args = ap.parse_args()
    machine = machine_info()
    new = run(args.bench, FILTER, args.repetitions)
    # Ratios that must not ride on the machine's drift are measured in pairs, round after round (each round the two
    # benchmarks back to back, three repetitions each, the fastest of each), and the median of the rounds' ratios
    # is reported.
    pairs = {"population": paired([(args.bench, "^BM_population/threads:1/"), (args.bench, "^BM_population_flc/threads:1/")],
                                  args.rounds)}
    if args.baseline:
        pairs["baseline"] = paired([(args.bench, "BM_paper_flc_single/samples:101/"),
                                    (args.baseline, "BM_paper_flc_single/samples:101/")], args.rounds)
    machine["load_average_end"] = machine_info()["load_average_start"]
    record = {"machine": machine, "bench": new, "pairs": pairs, "baseline_label": args.baseline_label,
              "build_type": build_type(Path(args.bench))}
    out = Path(args.out) / "engine.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    tmp.replace(out)
    rows = targets(record)
    print(md_table(["target", "measured", "verdict"], rows))
    print(f"wrote {out}")
    return 0


def paired(benchmarks: list[tuple[str, str]], rounds: int) -> dict[str, Any]:
    """Round after round, each (binary, filter) run back to back; per round each one's fastest CPU time [s]
    (a population's wall time is its CPU time on one thread) and the ratio second / first."""
    times: list[list[float]] = []
    for _ in range(rounds):
        row = []
        for binary, pattern in benchmarks:
            fastest = run(binary, pattern, 3)["fastest"]
            (only,) = fastest.values()
            row.append(only["cpu_s"])
        times.append(row)
    ratios = sorted(r[1] / r[0] for r in times)
    return {"benchmarks": [p for _, p in benchmarks], "times_s": times, "ratios": ratios,
            "median_ratio": ratios[len(ratios) // 2]}


def build_type(binary: Path) -> str | None:
    """CMAKE_BUILD_TYPE of the build tree the binary sits in (Google Benchmark's own context reports the
    benchmark library's build, not fpid's)."""
    for folder in binary.resolve().parents:
        cache = folder / "CMakeCache.txt"
        if cache.is_file():
            for line in cache.read_text().splitlines():
                if line.startswith("CMAKE_BUILD_TYPE:"):
                    # Empty in the cache: the top-level CMakeLists.txt builds Release then.
                    return line.split("=", 1)[1] or "Release"
            return None
    return None


def _t(s: float) -> str:
    return f"{s * 1e9:.0f} ns" if s < 1e-6 else f"{s * 1e6:.2f} us" if s < 1e-3 else f"{s * 1e3:.2f} ms"


def targets(record: dict[str, Any]) -> list[list[str]]:
    """(target, measured, verdict) rows from an engine.json record; shared with tools/render_readme.py."""
    m = record["bench"]["fastest"]
    rows = []

    def verdict(value: float, limit: float) -> str:
        return "met" if value <= limit else f"missed: {value / limit:.2g}x the limit"

    for what, label in (("0", "the input sets"), ("1", "every set"), ("2", "every set and the 49 consequents")):
        b = m.get(f"BM_set_parameters/what:{what}")
        if b:
            rows.append([f"apply a vector to the paper FLC, {label}: <= 1 us", _t(b["cpu_s"]), verdict(b["cpu_s"], 1e-6)])
    pop = record.get("pairs", {}).get("population")
    if pop:
        r, (fixed, own) = pop["median_ratio"], map(min, zip(*pop["times_s"]))
        rows.append(["20 rollouts with per-row FLC sets vs a fixed FLC, 1 thread: <= 1.3x",
                     f"x{r:.3f}, median of {len(pop['ratios'])} paired rounds (fastest {_t(own)} vs {_t(fixed)})",
                     verdict(r, 1.3)])
    base = record.get("pairs", {}).get("baseline")
    if base:
        r, (ours, theirs) = 1 / base["median_ratio"], map(min, zip(*base["times_s"]))
        rows.append([f"paper FLC inference, this build vs {record.get('baseline_label', 'the baseline build')}: "
                     "unchanged", f"x{r:.3f}, median of {len(base['ratios'])} paired rounds (fastest {_t(ours)} vs "
                     f"{_t(theirs)})", "met" if r <= 1.05 else f"slower by {r - 1:.0%}"])
    t1 = m.get("BM_type2_paper_flc/type:1")
    for arg, label in TYPE2_VARIANTS.items():
        b = m.get(f"BM_type2_paper_flc/type:{arg}")
        if b and t1:
            r = b["cpu_s"] / t1["cpu_s"]
            rows.append([f"type-2 paper FLC ({label}) vs its type-1 self: <= 10x",
                         f"x{r:.2f} ({_t(b['cpu_s'])} vs {_t(t1['cpu_s'])})", verdict(r, 10.0)])
    return rows


if __name__ == "__main__":
    sys.exit(main())
