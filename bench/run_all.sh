#!/bin/sh
# Every number of bench/results.md in one session: C++ microbenchmarks, the engine vs the fuzzy peers, the
# optimizers vs NiaPy and pyswarms, the paper-scale tuning vs fuzzylite C++, then the key numbers again, then
# the report. Run from the repository root after building fpid_bench (see bench/README.md):
#   PY=.venv-bench/bin/python sh bench/run_all.sh
# About 10 minutes on 2 cores. Raw outputs go to bench/raw/.
set -eu
PY=${PY:-.venv-bench/bin/python}
BENCH=${BENCH:-build/bench/bench/fpid_bench}
RAW=bench/raw
# Only this session's own outputs are cleared: raw/ also holds what compare_study.py, compare_codegen.py and
# compare_engine.py wrote, which other pages quote.
mkdir -p "$RAW"
rm -rf "$RAW/machine.json" "$RAW/cpp_start.json" "$RAW/cpp_end.json" "$RAW/peers" "$RAW/peers_end" \
  "$RAW/optimizers.json" "$RAW/optimizers_end.json" "$RAW/tuning.json"

"$PY" bench/report.py --record-load load_average_start
"$PY" bench/report.py --record-load load_average_cpp_start
"$BENCH" --benchmark_format=json --benchmark_display_aggregates_only=false > "$RAW/cpp_start.json"
"$PY" bench/compare_peers.py --out "$RAW/peers" --bench-binary "$BENCH"
"$PY" bench/compare_optimizers.py --out "$RAW"
"$PY" bench/compare_tuning.py --out "$RAW"

# The key numbers once more, to show how much the load moved them.
"$PY" bench/report.py --record-load load_average_cpp_end
"$BENCH" --benchmark_format=json --benchmark_display_aggregates_only=false \
  --benchmark_filter='BM_paper_flc_single|BM_rollout/star:0/fuzzy:1|BM_population' > "$RAW/cpp_end.json"
"$PY" bench/compare_peers.py --quick --no-plot --out "$RAW/peers_end" --bench-binary "$BENCH"
"$PY" bench/compare_optimizers.py --overhead-only --out "$RAW"

"$PY" bench/report.py
# The README's benchmark table is rendered from results.json, never typed.
"$PY" tools/render_readme.py
