"""The design runs behind protocol.toml: candidate settings compared on the design seeds only.

Each variant is the shipped protocol with a few keys replaced; the results go to docs/design/<variant>.json
(the full results, re-simulatable with fpid_core.protocol.verify) and one summary line per variant is printed.
Run: python tools/design_runs.py [VARIANT ...] [--seeds 0-2] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from fpid_core import protocol as P
from fpid_core._io import atomic_write_text, jsonable

# Each variant: (section, key) -> value, applied to the shipped protocol.
VARIANTS = {
    "linear": {("cost", "cell_scale"): "linear", ("cost", "smoothness"): 0.1},
    "log": {("cost", "cell_scale"): "log", ("cost", "smoothness"): 0.01},
}


def variant(name: str) -> dict:
    proto = P.load_protocol()
    for (section, key), value in VARIANTS[name].items():
        proto[section][key] = value
    return proto


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("variants", nargs="*", default=list(VARIANTS))
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    out = Path(__file__).resolve().parents[1] / "docs" / "design"
    out.mkdir(parents=True, exist_ok=True)
    for name in args.variants:
        proto = variant(name)
        seeds = P.parse_seeds(args.seeds)
        bad = [s for s in seeds if P.seed_role(proto, s) != "design"]
        if bad:
            sys.exit(f"seeds {bad} are not design seeds: settings are never chosen on held-out seeds")
        res = P.run(proto, seeds, workers=args.workers, progress=lambda m: print(" ", m, flush=True))
        res["metadata"] = {"command": f"python tools/design_runs.py {name} --seeds {args.seeds}", "variant": name}
        atomic_write_text(out / f"{name}.json", json.dumps(jsonable(res)) + "\n")
        print(name, json.dumps(res["summary"]["headline"]), f"{res['timings']['total_s']:.0f} s", flush=True)


if __name__ == "__main__":
    main()
