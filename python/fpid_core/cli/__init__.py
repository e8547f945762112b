"""The ``fpid`` command line (also ``python -m fpid_core``).

Exit codes: 0 success, 1 an error the message explains (bad configuration, unreadable file, ...), 2 a usage
error, 130 interrupted by Ctrl-C (whatever was finished is still written).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from .._version import __version__

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class CommandError(Exception):
    """An error to report in one line, without a traceback."""


def default_config_text() -> str:
    """The embedded starting-point configuration (TOML)."""
    return resources.files("fpid_core.cli").joinpath("default.toml").read_text(encoding="utf-8")


def _print_metrics(title: str, result: Any) -> None:
    print(title)
    if result.diverged:
        print(f"  diverged at sample {result.diverged_at}")
    for window in ("paper", "strict"):
        m = result.metrics[window]
        print(
            f"  {window:6s} MSE x {m['mse_x']:.4e}  y {m['mse_y']:.4e}  theta {m['mse_theta']:.4e}"
            f"  path {m['mse_path']:.4e}"
        )


def cmd_reproduce(args: argparse.Namespace) -> int:
    """The paper's experiments under the held-out protocol: tuning, tables beside the paper, figures."""
    if args.setting == "paper":
        return _reproduce_paper_setting(args)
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
    results["metadata"] = _run_metadata(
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
    results["timings"]["total_s"] = time.perf_counter() - t0
    written = _write_protocol_results(results, out)
    print(report.protocol_markdown(results).split("## Headline", 1)[1].split("> **How", 1)[0].strip())
    print(f"wrote {written[0]}, {written[1]}" + (f", {out / 'figures'}" if figures_done else "")
          + f" in {results['timings']['total_s']:.1f} s" + (" (PARTIAL: interrupted)" if interrupted else ""))
    return EXIT_INTERRUPTED if interrupted else EXIT_OK


def _run_metadata(command: str) -> dict[str, Any]:
    import platform

    import numpy as np

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), cpu)
    except OSError:
        pass
    machine = f"{cpu}, {os.cpu_count()} logical cores" + (f", load {load:.1f} at start" if load is not None else "")
    return {"version": __version__, "numpy": np.__version__, "python": platform.python_version(), "machine": machine,
            "command": command}


def _write_protocol_results(results: dict[str, Any], out: Path) -> tuple[Path, Path]:
    from .. import report
    from .._io import atomic_write_text, jsonable

    out.mkdir(parents=True, exist_ok=True)
    js = atomic_write_text(out / "results.json", json.dumps(jsonable(results), indent=1) + "\n")
    md = atomic_write_text(out / "results.md", report.protocol_markdown(results) + "\n")
    return js, md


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
            runs = {labels[k]: experiments.simulate_case(config, config["controllers"][r["controller"]], r["gains"],
                                                         case, robot) for k, r in per_variant.items()}
            # The tuning history belongs to the path, not the case: drawn once, with the nominal case.
            histories = {labels[k]: r["tuning"]["history"] for k, r in per_variant.items()} if role == "nominal" \
                else None
            stages = {labels[k]: _stage_switches(r["tuning"]["stages"]) for k, r in per_variant.items()}
            plotting.figure_set(runs, folder, case=case, histories=histories, gif_frames=gif_frames, stages=stages,
                                limits=(robot.wheel_speed_limit, robot.wheel_accel_limit), xaxis="generation",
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


def _reproduce_paper_setting(args: argparse.Namespace) -> int:
    """The paper-literal setting on the ideal robot (Yang's firefly 20 x 1000, 24 free gains): for reference."""
    from ..paper import experiments
    from .. import plotting
    from .. import report
    from ..fuzzy import paper_flc

    if args.seeds is not None:
        raise CommandError("--seeds belongs to the held-out protocol; the paper setting takes --seed")
    seed = 0 if args.seed is None else args.seed
    config = experiments.PAPER
    out = Path(args.out)
    t0 = time.perf_counter()
    print(f"fpid {__version__}: the paper-literal setting, seed {seed}" + (" (quick)" if args.quick else ""),
          file=sys.stderr)
    res = experiments.run_paper_experiments(
        config, seed=seed, threads=args.threads, quick=args.quick,
        progress=lambda msg: print(f"  tuned {msg}", file=sys.stderr),
    )
    gains = {path: {c: t["gains"] for c, t in per.items()} for path, per in res["tuning"].items()}
    metadata = {**_run_metadata(f"fpid reproduce --setting paper --seed {seed}"), "seed": seed, "quick": args.quick,
                "setting": res["setting"], "gains": gains, "timings": res["timings"]}
    cases = {case: {c: {w: r[w] for w in report.WINDOWS} for c, r in per.items()} for case, per in res["cases"].items()}
    metadata["diverged"] = {case: [c for c, r in per.items() if r["diverged"]] for case, per in res["cases"].items()}
    results = report.make_results(cases, metadata=metadata)
    written = report.write_results(results, out)
    if not args.no_plots:
        figures = out / "figures"
        for case, spec in config["cases"].items():
            path = spec["path"]
            runs = {c: experiments.simulate_case(config, config["controllers"][c], gains[path][c], case)
                    for c in config["controllers"]}
            histories = {c: res["tuning"][path][c]["history"] for c in config["controllers"]}
            plotting.figure_set(runs, figures, case=case, histories=histories if "robust" not in case else None,
                                gif_frames=args.gif_frames if args.gif else None)
        plotting.plot_surface(paper_flc(), path=figures / "flc_surface.png")
    print(report.summary_text(results))
    print(f"wrote {written['json']}, {written.get('markdown', '')} in {time.perf_counter() - t0:.1f} s")
    return EXIT_OK


def cmd_tune(args: argparse.Namespace) -> int:
    """Tune the controller of a configuration file; Ctrl-C keeps the best so far."""
    from . import config as cfgmod
    from ..tuning import tune

    cfg = cfgmod.load(args.config)
    ref = cfg.reference()
    robot = cfg.robot(ref)
    scenarios = [sc for _, sc in cfg.scenarios(ref)]
    name, options = cfg.tune_options()
    kwargs = {**options, **cfg.controller_options(), "robot": robot, "seed": cfg.seed, "threads": cfg.threads}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    staged = name is None or options.get("recipe") not in (None, "paper")
    if staged and args.resume:
        raise CommandError("--resume needs a single-stage run: set [optimizer] name = \"firefly\" (or \"pso\") "
                           "to tune with one optimizer and checkpoints")
    if not staged:
        # Checkpoints hold one optimizer's state: only single-stage runs write them.
        kwargs["checkpoint"] = out / "checkpoint.json"
        if args.resume:
            kwargs["resume"] = out / "checkpoint.json"
    try:
        # The quality check's warnings (worse than Kanayama, saturating, chattering) are the user's to read,
        # in the result file and here, not an exception.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", UserWarning)
            result = tune(scenarios, cfg.controller_kind(), name, **kwargs)
    except (TypeError, ValueError) as exc:
        raise cfg.api_error(exc, ("optimizer", "cost", "controller")) from None
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    result.save(out / "result.json")
    print(f"{result.message}: cost {result.fun:.6g} after {result.nfev} evaluations; wrote {out / 'result.json'}")
    print(f"next: set [controller] gains_from = \"{(out / 'result.json').as_posix()}\" and run `fpid simulate`")
    return EXIT_INTERRUPTED if result.message == "interrupted" else EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    """The figure set of a saved tuning result, re-simulated on its scenarios."""
    from .. import plotting
    from ..rollout.simulate import simulate
    from ..tuning import load_result

    result = load_result(args.result)
    robot = result.robot()
    out = Path(args.out) if args.out else Path(args.result).with_suffix("")
    for k, sc in enumerate(result.scenarios()):
        run = simulate(sc.reference, result.controller(), robot, initial_pose=sc.initial_pose,
                       disturbance=sc.disturbance)
        case = getattr(sc.reference, "name", None) or f"scenario{k}"
        plotting.figure_set({"tuned": run}, out, case=f"{case}_{k}" if k else case,
                            histories={"tuned": result.history} if k == 0 else None)
    _close_figures()
    print(f"wrote {out}")
    return EXIT_OK


def _close_figures() -> None:
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")


def cmd_config(args: argparse.Namespace) -> int:
    """Print the embedded configuration, or (``--keys``) every key each section takes."""
    from . import config as cfgmod

    if args.default:
        print("fpid config: --default is deprecated: `fpid config` prints the default configuration",
              file=sys.stderr)
    print(cfgmod.keys_text() if args.keys else default_config_text(), end="")
    return EXIT_OK


def cmd_simulate(args: argparse.Namespace) -> int:
    """Simulate the nominal case and every [[scenario]] of a configuration; write simulation.json and figures."""
    from . import config as cfgmod
    from .._io import atomic_write_text, jsonable
    from ..rollout.simulate import simulate

    cfg = cfgmod.load(args.config)
    ref = cfg.reference()
    robot = cfg.robot(ref)
    controller = cfg.controller()
    runs = {}
    scenarios = cfg.scenarios(ref)
    for name, sc in scenarios:
        runs[name] = simulate(sc.reference, controller, robot, initial_pose=sc.initial_pose,
                              disturbance=sc.disturbance)
        _print_metrics(f"{name}: {type(controller).__name__}", runs[name])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    payload = {
        "version": __version__,
        "config": str(args.config),
        "controller": cfg.controller_kind(),
        "gains": cfg.gains(),
        "runs": {name: {"initial_pose": sc.reference.initial_pose if sc.initial_pose is None else sc.initial_pose,
                        "disturbance": sc.disturbance or "none", "weight": sc.weight,
                        "diverged": runs[name].diverged, "diverged_at": runs[name].diverged_at,
                        "metrics": runs[name].metrics}
                 for name, sc in scenarios},
    }
    atomic_write_text(out / "simulation.json", json.dumps(jsonable(payload), indent=2))
    if not args.no_plots:
        from .. import plotting

        for name, r in runs.items():
            plotting.plot_path(r, case=name, path=out / f"{name}_path.png")
        _close_figures()
    print(f"wrote {out}")
    return EXIT_OK


def cmd_verify(args: argparse.Namespace) -> int:
    """Re-simulate the gains stored in an ``fpid reproduce`` results.json and check every cell bit for bit."""
    from ..paper import protocol
    from .._io import decode_nonfinite

    path = Path(args.results)
    try:
        results = decode_nonfinite(json.loads(path.read_text(encoding="utf-8")))
    except json.JSONDecodeError as e:
        raise CommandError(f"{path}: not JSON ({e})") from None
    if not isinstance(results, dict):
        raise CommandError(f"{path}: not an fpid reproduce results file")
    protocol.verify(results)
    n = sum(len(variants) for robots in results["runs"].values() for paths in robots.values()
            for variants in paths.values())
    print(f"{path}: every stored cell re-simulates bit for bit ({len(results['runs'])} seed(s), {n} tunings)")
    return EXIT_OK


def cmd_surface(args: argparse.Namespace) -> int:
    from .. import plotting
    from ..fuzzy import read_fis

    fis = read_fis(args.fis)
    out = Path(args.out) if args.out else Path(args.fis).with_suffix(".png")
    plotting.plot_surface(fis, path=out, samples=args.samples)
    print(f"wrote {out}")
    return EXIT_OK


def cmd_bound(args: argparse.Namespace) -> int:
    """The open-loop bound of the paper's cases: the lowest MSE per cell any wheel-command sequence reaches."""
    import math

    from ..paper import experiments
    from .._io import atomic_write_text, jsonable
    from ..rollout.bound import open_loop_bound
    from ..plant.robot import Robot

    for option, value, lo in (("--starts", args.starts, 1), ("--seed", args.seed, 0), ("--max-nfev", args.max_nfev, 1)):
        if value is not None and value < lo:
            raise CommandError(f"{option} must be >= {lo}, got {value}")
    limits = (("--wheel-speed-limit", args.wheel_speed_limit), ("--wheel-accel-limit", args.wheel_accel_limit))
    for option, value in limits:
        if value is not None and not (math.isfinite(value) and value > 0):
            raise CommandError(f"{option} must be finite and > 0 (omit it for no limit), got {value}")
    config = experiments.DEFAULT
    names = list(config["cases"]) if args.case == "all" else [args.case]
    robot = Robot(dt=config["dt"], integration=args.integration, wheel_speed_limit=args.wheel_speed_limit,
                  wheel_accel_limit=args.wheel_accel_limit)
    described = f"vmax {args.wheel_speed_limit or 'none'} m/s, a {args.wheel_accel_limit or 'none'} m/s^2"
    print(f"fpid {__version__}: open-loop bound, integration '{args.integration}', {described}, window "
          f"'{args.window}', {args.starts} starts, seed {args.seed}", file=sys.stderr)
    results: dict[str, Any] = {}
    print(f"{'case':16s} {'cell':9s} {'bound':>11s} {'paper':>11s} {'bound/paper':>11s}  converged")
    for name in names:
        case = config["cases"][name]
        res = open_loop_bound(
            experiments.path_reference(config, case["path"]), initial_pose=case["initial_pose"],
            disturbance=experiments.case_disturbance(case["disturbance"]), robot=robot, window=args.window,
            starts=args.starts, seed=args.seed, max_nfev=args.max_nfev,
        )
        paper = dict(zip(("mse_x", "mse_y", "mse_theta"), experiments.PAPER_TABLES[name]))
        ratio = {c: v / paper[c] for c, v in res.cells.items()}
        results[name] = {**res.to_dict(), "paper": paper, "ratio": ratio}
        for note in res.settings["notes"]:
            print(f"  note: {note}", file=sys.stderr)
        for c, v in res.cells.items():
            mark = "yes" if res.converged[c] else "NO"
            print(f"{name:16s} {c:9s} {v:11.4e} {paper[c]:11.4e} {ratio[c]:11.4g}  {mark}")
        print(f"  {name}: {res.time_s:.1f} s, {sum(res.nfev.values())} evaluations", file=sys.stderr)
    if args.out:
        payload = {"version": __version__, "command": "fpid bound", "options": {
            k: getattr(args, k) for k in ("case", "integration", "wheel_speed_limit", "wheel_accel_limit", "window",
                                          "starts", "seed", "max_nfev")}, "cases": results}
        atomic_write_text(args.out, json.dumps(jsonable(payload), indent=2) + "\n")
        print(f"wrote {args.out}", file=sys.stderr)
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="fpid",
        description="Design, simulate and tune fuzzy PID trajectory-tracking controllers (Mohamed & Abbas).",
    )
    p.add_argument("--version", action="version", version=f"fpid {__version__}")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    r = sub.add_parser("reproduce", help="the paper's experiments under the held-out protocol (tables, figures)")
    r.add_argument("--out", default="fpid-results", help="output folder (default: fpid-results)")
    r.add_argument("--seeds", help="seeds to run, e.g. 100-119 (held-out) or 0-4 (design); default: the first "
                                   "held-out seed")
    r.add_argument("--seed", type=int, default=None, help="one seed (default: the first held-out seed, 100)")
    r.add_argument("--workers", type=int, default=None, help="seeds run in parallel processes (default: cores)")
    r.add_argument("--setting", choices=("protocol", "paper"), default="protocol",
                   help="'protocol' (default): the held-out protocol; 'paper': the paper-literal setting")
    r.add_argument("--quick", action="store_true", help="a reduced budget: a smoke check in seconds, not a result")
    r.add_argument("--threads", type=int, default=None, help="worker threads per process (default: all cores)")
    r.add_argument("--no-plots", action="store_true", help="skip the figures")
    r.add_argument("--gif", action="store_true", help="also write an animation of the robot per case")
    r.add_argument("--gif-frames", type=int, default=80, help="frames per animation (default 80)")
    r.set_defaults(func=cmd_reproduce)

    c = sub.add_parser(
        "config", help="print the default configuration, a starting point to edit",
        description="Print the default configuration (TOML) to edit: `fpid config > my.toml`. With --keys, list "
        "every key each section takes and the API function it reaches.",
    )
    c.add_argument("--keys", action="store_true", help="list every section's keys instead")
    c.add_argument("--default", action="store_true",
                   help="deprecated: the same as no option (`fpid config` prints the default)")
    c.set_defaults(func=cmd_config)

    s = sub.add_parser("simulate", help="simulate a configuration's controller on its path and every [[scenario]]")
    s.add_argument("config", help="TOML configuration with gains or gains_from (see `fpid config`)")
    s.add_argument("--out", default="fpid-simulate",
                   help="folder for simulation.json and the path figures (default: fpid-simulate)")
    s.add_argument("--no-plots", action="store_true", help="skip the figures")
    s.set_defaults(func=cmd_simulate)

    t = sub.add_parser("tune", help="tune a controller from a configuration file")
    t.add_argument("config", help="TOML configuration (see `fpid config`)")
    t.add_argument("--out", default="fpid-tune", help="folder for result.json and the checkpoint (default: fpid-tune)")
    t.add_argument("--resume", action="store_true", help="continue from the folder's checkpoint")
    t.set_defaults(func=cmd_tune)

    pl = sub.add_parser("plot", help="figures of a saved tuning result (fpid tune's result.json)")
    pl.add_argument("result", help="result.json written by `fpid tune` or TuneResult.save")
    pl.add_argument("--out", help="folder (default: next to the result, named after it)")
    pl.set_defaults(func=cmd_plot)

    v = sub.add_parser("verify", help="re-simulate the gains of an fpid reproduce results.json, bit for bit")
    v.add_argument("results", help="results.json written by fpid reproduce")
    v.set_defaults(func=cmd_verify)

    f = sub.add_parser("surface", help="plot the control surface of a MATLAB .fis file")
    f.add_argument("fis", help="a .fis file with two inputs")
    f.add_argument("--out", help="PNG path (default: next to the .fis file)")
    f.add_argument("--samples", type=int, default=101, help="output samples for defuzzification")
    f.set_defaults(func=cmd_surface)

    b = sub.add_parser("bound", help="open-loop bound of the paper's cases: lowest MSE any command sequence reaches")
    b.add_argument("--case", choices=("infinity", "star", "infinity_robust", "star_robust", "all"), default="all",
                   help="a case of fpid_core.experiments (start pose, disturbance), or all (default)")
    b.add_argument("--integration", choices=("paper", "euler"), default="paper",
                   help="'paper' (default): Eq. 19-21 as printed; 'euler': explicit Euler")
    b.add_argument("--wheel-speed-limit", type=float, default=None, metavar="V", help="wheel speed limit [m/s]")
    b.add_argument("--wheel-accel-limit", type=float, default=None, metavar="A",
                   help="wheel acceleration limit [m/s^2]")
    b.add_argument("--window", choices=("paper", "strict"), default="paper",
                   help="MSE over k = 1..N ('paper', default) or k = 0..N ('strict')")
    b.add_argument("--starts", type=int, default=4, help="starts per cell (default 4)")
    b.add_argument("--seed", type=int, default=0, help="seed of the random starts (default 0)")
    b.add_argument("--max-nfev", type=int, default=None, metavar="N",
                   help="evaluations per start and cell (default: fpid_core.bound.DEFAULT_MAX_NFEV)")
    b.add_argument("--out", metavar="FILE.json", help="write the results as JSON")
    b.set_defaults(func=cmd_bound)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (CommandError, ValueError, TypeError, OSError, ImportError) as exc:
        if args.debug:
            raise
        print(f"fpid {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
