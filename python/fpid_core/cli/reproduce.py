"""`fpid reproduce`: the paper's experiments under the held-out protocol (or the paper-literal setting)."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

from .._version import __version__
from ._common import EXIT_INTERRUPTED, EXIT_OK, CommandError, current_option, run_metadata


def add_parser(sub: Any) -> None:
    p = sub.add_parser("reproduce", help="the paper's experiments under the held-out protocol (tables, figures)")
    p.add_argument("--out", default="fpid-results", help="output folder (default: fpid-results)")
    p.add_argument("--seeds", help="seeds to run, e.g. 100-119 (held-out) or 0-4 (design); default: the first "
                                   "held-out seed")
    p.add_argument("--seed", type=int, default=None, help="one seed (default: the first held-out seed, 100)")
    p.add_argument("--workers", type=int, default=None, help="seeds run in parallel processes (default: cores)")
    p.add_argument("--setting", choices=("protocol", "literal", "paper"), default="protocol",
                   help="'protocol' (default): the held-out protocol; 'literal': the paper-literal setting "
                        "('paper' is its deprecated 0.1 name)")
    p.add_argument("--quick", action="store_true", help="a reduced budget: a smoke check in seconds, not a result")
    p.add_argument("--threads", type=int, default=None, help="worker threads per process (default: all cores)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--gif", action="store_true", help="also write an animation of the robot per case")
    p.add_argument("--gif-frames", type=int, default=80, help="frames per animation (default 80)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The paper's experiments under the held-out protocol: tuning, tables beside the paper, figures."""
    if current_option("reproduce", "--setting", "setting", args.setting) == "literal":
        return _reproduce_literal_setting(args)
    from ..paper import protocol
    from .. import report

    proto = protocol.load_protocol()
    if args.seeds is not None and args.seed is not None:
        raise CommandError("give --seeds or --seed, not both")
    if args.seeds is not None:
        seeds = protocol.parse_seeds(args.seeds)
    elif args.seed is not None:
        if args.seed < 0:
            raise CommandError(f"--seed must be >= 0, got {args.seed}")
        seeds = [args.seed]
    else:
        seeds = [proto["seeds"]["heldout_start"]]
    if args.workers is not None and args.workers < 1:
        raise CommandError(f"--workers must be >= 1, got {args.workers}")
    workers = min(len(seeds), args.workers or (os.cpu_count() or 1))
    roles = sorted({protocol.seed_role(proto, s) for s in seeds})
    out = Path(args.out)
    t0 = time.perf_counter()
    print(f"fpid {__version__}: Mohamed & Abbas under the held-out protocol, {len(seeds)} seed(s) "
          f"({', '.join(roles)}), {workers} process(es)" + (" (quick)" if args.quick else ""), file=sys.stderr)
    results = protocol.run(proto, seeds, quick=args.quick, workers=workers, threads=args.threads,
                           progress=lambda msg: print(f"  {msg}", file=sys.stderr))
    results["metadata"] = run_metadata(
        "fpid reproduce" + (f" --seeds {args.seeds}" if args.seeds else f" --seed {args.seed}" if args.seed is not None
                            else "") + (" --quick" if args.quick else ""))
    interrupted = results["partial"]
    figures_done = False
    if not args.no_plots and not interrupted and results["runs"]:
        try:
            _protocol_figures(proto, results, out / "figures", gif_frames=args.gif_frames if args.gif else None)
            figures_done = True
        except KeyboardInterrupt:
            interrupted = results["partial"] = True
            results["metadata"]["figures"] = "interrupted"
    if not figures_done:
        removed = _remove_earlier_figures(out / "figures", protocol.tuner_config(proto)["cases"])
        if removed:
            print(f"removed {removed} figure(s) of an earlier run from {out / 'figures'}: they showed other results",
                  file=sys.stderr)
    results["timings"]["total_s"] = time.perf_counter() - t0
    written = _write_protocol_results(results, out)
    text = report.protocol_markdown(results)
    print(text.split("## Headline", 1)[1].split("> **How", 1)[0].strip() if "## Headline" in text
          else text.rsplit("\n\n", 1)[-1])
    print(f"wrote {written[0]}, {written[1]}" + (f", {out / 'figures'}" if figures_done else "")
          + f" in {results['timings']['total_s']:.1f} s" + (" (PARTIAL: interrupted)" if interrupted else ""))
    return EXIT_INTERRUPTED if interrupted else EXIT_OK


def _write_protocol_results(results: dict[str, Any], out: Path) -> tuple[Path, Path]:
    from .. import report
    from .._io import atomic_write_text, dumps_envelope

    out.mkdir(parents=True, exist_ok=True)
    js = atomic_write_text(out / "results.json", dumps_envelope(results["schema"], results, indent=1))
    md = atomic_write_text(out / "results.md", report.protocol_markdown(results) + "\n")
    return js, md


def _remove_earlier_figures(folder: Path, cases: Any) -> int:
    """Deletes the figures an earlier run of this command wrote into ``folder`` (``<case>_<figure>.png`` /
    ``.gif`` of the protocol's cases, :data:`fpid_core.plotting.figures.FIGURES`), which results written
    without figures would otherwise sit beside; any other file is left alone. Returns how many were removed."""
    from ..plotting.figures import FIGURES

    names = {f"{case}_{fig}{ext}" for case in cases for fig in FIGURES for ext in (".png", ".gif")}
    removed = 0
    for name in sorted(names):
        f = folder / name
        if f.is_file() and not f.is_symlink():
            f.unlink()
            removed += 1
    return removed


def _protocol_figures(proto: dict[str, Any], results: dict[str, Any], folder: Path, gif_frames: int | None) -> None:
    """The primary robot's figures of the first seed: every variant of a path overlaid, per case."""
    from ..paper import experiments
    from .. import plotting
    from ..paper import protocol
    from .. import report
    from ..fuzzy import paper_flc

    config = protocol.tuner_config(proto)
    rspec = proto["robot"][0]
    robot = protocol.robot_of(rspec, config["dt"])
    seed = next(iter(results["runs"]))
    for path, roles in config["paths"].items():
        per_variant = results["runs"][seed][rspec["name"]][path]
        labels = {k: report.variant_label(k) for k in per_variant}
        for role in ("nominal", "robust"):
            case = roles[role]
            print(f"  figures: {case}", file=sys.stderr)
            runs = {labels[k]: experiments.simulate_case(config, protocol.variant_spec(config, r), r["gains"],
                                                         case, robot) for k, r in per_variant.items()}
            # The tuning history belongs to the path, not the case: drawn once, with the nominal case.
            histories = {labels[k]: r["tuning"]["history"] for k, r in per_variant.items()} if role == "nominal" \
                else None
            stages = {labels[k]: _stage_switches(r["tuning"]["stages"]) for k, r in per_variant.items()}
            plotting.figure_set(runs, folder, case=case, histories=histories, gif_frames=gif_frames, stages=stages,
                                limits=(robot.wheel_speed_limit, robot.wheel_accel_limit), xaxis="generation",
                                robot_name=rspec.get("label", rspec["name"]),
                                cost="tuning cost (log cells + smoothness)"
                                if proto["cost"].get("cell_scale") == "log" else None)
    plotting.plot_surface(paper_flc(), path=folder / "flc_surface.png")
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")


def _stage_switches(stages: list[dict[str, Any]]) -> list[tuple[int, str]]:
    """(generation, "firefly → pso") where one optimizer stage hands over to the next."""
    out, at = [], 0
    for a, b in zip(stages, stages[1:]):
        at += int(a.get("generations", 0))
        out.append((at, f"{a['optimizer']} → {b['optimizer']}"))
    return out


def _reproduce_literal_setting(args: argparse.Namespace) -> int:
    """The paper-literal setting on the ideal robot (Yang's firefly 20 x 1000, 24 free gains): for reference."""
    from ..paper import experiments
    from .. import plotting
    from .. import report
    from ..fuzzy import paper_flc

    if args.seeds is not None:
        raise CommandError("--seeds belongs to the held-out protocol; the literal setting takes --seed")
    seed = 0 if args.seed is None else args.seed
    config = experiments.LITERAL
    out = Path(args.out)
    t0 = time.perf_counter()
    print(f"fpid {__version__}: the paper-literal setting, seed {seed}" + (" (quick)" if args.quick else ""),
          file=sys.stderr)
    res = experiments.run_paper_experiments(
        config, seed=seed, threads=args.threads, quick=args.quick,
        progress=lambda msg: print(f"  tuned {msg}", file=sys.stderr),
    )
    gains = {path: {c: t["gains"] for c, t in per.items()} for path, per in res["tuning"].items()}
    # What `fpid verify` needs to re-simulate every cell: the controllers as run and each tuned Kanayama base.
    bases = {path: {c: t["kanayama_base"] for c, t in per.items() if "kanayama_base" in t}
             for path, per in res["tuning"].items()}
    metadata = {**run_metadata(f"fpid reproduce --setting literal --seed {seed}"), "seed": seed, "quick": args.quick,
                "setting": res["setting"], "controllers": config["controllers"], "gains": gains,
                "kanayama_base": bases, "timings": res["timings"]}
    cases = {case: {c: {w: r[w] for w in report.WINDOWS} for c, r in per.items()} for case, per in res["cases"].items()}
    metadata["diverged"] = {case: [c for c, r in per.items() if r["diverged"]] for case, per in res["cases"].items()}
    results = report.make_results(cases, metadata=metadata)
    written = report.write_results(results, out)
    if not args.no_plots:
        figures = out / "figures"
        for case, spec in config["cases"].items():
            path = spec["path"]
            runs = {c: experiments.simulate_case(config, experiments.with_base(spec, res["tuning"][path][c]),
                                                 gains[path][c], case)
                    for c, spec in config["controllers"].items()}
            histories = {c: res["tuning"][path][c]["history"] for c in config["controllers"]}
            plotting.figure_set(runs, figures, case=case, histories=histories if "robust" not in case else None,
                                gif_frames=args.gif_frames if args.gif else None)
        plotting.plot_surface(paper_flc(), path=figures / "flc_surface.png")
    print(report.summary_text(results))
    print(f"wrote {written['json']}, {written.get('markdown', '')} in {time.perf_counter() - t0:.1f} s")
    return EXIT_OK
