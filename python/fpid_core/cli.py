"""The ``fpid`` command line (also ``python -m fpid_core``).

Exit codes: 0 success, 1 an error the message explains (bad configuration, unreadable file, ...), 2 a usage
error, 130 interrupted by Ctrl-C (whatever was finished is still written).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from . import __version__

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class CommandError(Exception):
    """An error to report in one line, without a traceback."""


def default_config_text() -> str:
    """The embedded starting-point configuration (TOML)."""
    return resources.files("fpid_core").joinpath("default.toml").read_text(encoding="utf-8")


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
    """The paper's experiments end to end: tuning, Table 2 / Table 3 beside the paper, figures."""
    from . import experiments, plotting, report
    from .fuzzy import paper_flc

    config = experiments.DEFAULT if args.setting == "best" else experiments.PAPER
    out = Path(args.out)
    t0 = time.perf_counter()
    print(f"fpid {__version__}: reproducing Mohamed & Abbas, setting '{args.setting}', seed {args.seed}"
          + (" (quick)" if args.quick else ""), file=sys.stderr)
    res = experiments.run_paper_experiments(
        config, seed=args.seed, threads=args.threads, quick=args.quick,
        progress=lambda msg: print(f"  tuned {msg}", file=sys.stderr),
    )
    tuned_at = time.perf_counter() - t0
    gains = {path: {c: t["gains"] for c, t in per.items()} for path, per in res["tuning"].items()}
    metadata = {
        "version": __version__,
        "seed": args.seed,
        "quick": args.quick,
        "setting": res["setting"],
        "gains": gains,
        "timings": {**res["timings"], "tuning_s": tuned_at},
        "conventions": "docs/conventions.md: dt 0.1 s, chord headings, Eq. 19-21 as printed, paper wheel sign, "
        "centroid on 101 linspace samples",
    }
    # A diverged run's MSEs are already +inf; the flag itself is kept in the metadata.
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
            plotting.figure_set(runs, figures, case=case, histories=histories,
                                gif_frames=args.gif_frames if args.gif else None)
        plotting.plot_surface(paper_flc(), path=figures / "flc_surface.png")
        plt = sys.modules.get("matplotlib.pyplot")
        if plt is not None:
            plt.close("all")
    elapsed = time.perf_counter() - t0
    results["metadata"]["timings"]["total_s"] = elapsed
    report.write_results(results, out)
    print(report.summary_text(results))
    print(f"wrote {written['json']}, {written.get('markdown', '')}" + ("" if args.no_plots else f", {out / 'figures'}")
          + f" in {elapsed:.1f} s")
    return EXIT_OK


def cmd_tune(args: argparse.Namespace) -> int:
    """Tune the controller of a configuration file; Ctrl-C keeps the best so far."""
    from . import config as cfgmod
    from .simulate import Scenario
    from .tuning import tune

    cfg = cfgmod.load(args.config)
    ref = cfg.reference()
    robot = cfg.robot(ref)
    path = cfg.section("reference").get("path", "infinity")
    extra = []
    for k, sc in enumerate(cfg.data.get("scenario", [])):
        where = f"scenario[{k}]"
        unknown = set(sc) - {"start", "disturbance", "weight"}
        if unknown:
            raise cfg.error(where, sorted(unknown)[0], "unknown key", ["start", "disturbance", "weight"])
        pose = cfg.pose(where, "start", sc.get("start", "paper"), path) if "start" in sc else ref.initial_pose
        extra.append(cfg.call(where, Scenario, {"initial_pose": pose, "weight": sc.get("weight", 1.0),
                                                "disturbance": cfg.disturbance(where, sc.get("disturbance", "none"))},
                              ref))
    nominal = Scenario(ref, disturbance=cfg.disturbance())
    optimizer = cfg.section("optimizer")
    name = optimizer.pop("name", "firefly")
    kwargs = {**cfg.section("cost"), **optimizer, **cfg.controller_options(), "robot": robot, "seed": cfg.seed,
              "threads": cfg.threads}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    kwargs["checkpoint"] = out / "checkpoint.json"
    if args.resume:
        kwargs["resume"] = out / "checkpoint.json"
    try:
        result = tune([nominal, *extra], cfg.controller_kind(), name, **kwargs)
    except (TypeError, ValueError) as exc:
        raise cfg.error(None, None, str(exc)) from None
    result.save(out / "result.json")
    print(f"{result.message}: cost {result.fun:.6g} after {result.nfev} evaluations; wrote {out / 'result.json'}")
    return EXIT_INTERRUPTED if result.message == "interrupted" else EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    """The figure set of a saved tuning result, re-simulated on its scenarios."""
    from . import plotting
    from .simulate import simulate
    from .tuning import load_result

    result = load_result(args.result)
    robot = result.robot()
    out = Path(args.out) if args.out else Path(args.result).with_suffix("")
    for k, sc in enumerate(result.scenarios()):
        run = simulate(sc.reference, result.controller(), robot, initial_pose=sc.initial_pose,
                       disturbance=sc.disturbance)
        case = getattr(sc.reference, "name", None) or f"scenario{k}"
        plotting.figure_set({"tuned": run}, out, case=f"{case}_{k}" if k else case,
                            histories={"tuned": result.history} if k == 0 else None)
    print(f"wrote {out}")
    return EXIT_OK


def cmd_config(args: argparse.Namespace) -> int:
    print(default_config_text(), end="")
    return EXIT_OK


def cmd_simulate(args: argparse.Namespace) -> int:
    from . import config as cfgmod
    from .simulate import simulate

    cfg = cfgmod.load(args.config)
    ref = cfg.reference()
    robot = cfg.robot(ref)
    controller = cfg.controller()
    result = simulate(ref, controller, robot, disturbance=cfg.disturbance())
    _print_metrics(f"{cfg.section('reference').get('path', 'infinity')}: {type(controller).__name__}", result)
    if args.out:
        from ._io import atomic_write_text

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        payload = {"version": __version__, "config": str(args.config), "metrics": result.metrics}
        atomic_write_text(out / "simulation.json", json.dumps(payload, indent=2, default=float))
        if not args.no_plots:
            from . import plotting

            plotting.plot_path([result], path=out / "path.png")
        print(f"wrote {out}")
    return EXIT_OK


def cmd_surface(args: argparse.Namespace) -> int:
    from . import plotting
    from .fuzzy import read_fis

    fis = read_fis(args.fis)
    out = Path(args.out) if args.out else Path(args.fis).with_suffix(".png")
    plotting.plot_surface(fis, path=out, samples=args.samples)
    print(f"wrote {out}")
    return EXIT_OK


def cmd_bound(args: argparse.Namespace) -> int:
    """The open-loop bound of the paper's cases: the lowest MSE per cell any wheel-command sequence reaches."""
    import math

    from . import experiments
    from ._io import atomic_write_text, jsonable
    from .bound import open_loop_bound, robot_with_limits

    for option, value, lo in (("--starts", args.starts, 1), ("--seed", args.seed, 0), ("--max-nfev", args.max_nfev, 1)):
        if value is not None and value < lo:
            raise CommandError(f"{option} must be >= {lo}, got {value}")
    limits = (("--wheel-speed-limit", args.wheel_speed_limit), ("--wheel-accel-limit", args.wheel_accel_limit))
    for option, value in limits:
        if value is not None and not (math.isfinite(value) and value > 0):
            raise CommandError(f"{option} must be finite and > 0 (omit it for no limit), got {value}")
    config = experiments.DEFAULT
    names = list(config["cases"]) if args.case == "all" else [args.case]
    robot = robot_with_limits(args.wheel_accel_limit, dt=config["dt"], integration=args.integration,
                              wheel_speed_limit=args.wheel_speed_limit)
    described = f"vmax {args.wheel_speed_limit or 'none'} m/s, a {args.wheel_accel_limit or 'none'} m/s^2"
    print(f"fpid {__version__}: open-loop bound, integration '{args.integration}', {described}, window "
          f"'{args.window}', {args.starts} starts, seed {args.seed}", file=sys.stderr)
    results: dict[str, Any] = {}
    print(f"{'case':16s} {'cell':9s} {'bound':>11s} {'paper':>11s} {'bound/paper':>11s}  converged")
    for name in names:
        case = config["cases"][name]
        res = open_loop_bound(
            experiments._reference(config, case["path"]), initial_pose=case["initial_pose"],
            disturbance=experiments._disturbance(case["disturbance"]), robot=robot, window=args.window,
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

    r = sub.add_parser("reproduce", help="re-run the paper's experiments (Table 2, Table 3, figures)")
    r.add_argument("--out", default="fpid-results", help="output folder (default: fpid-results)")
    r.add_argument("--seed", type=int, default=0, help="seed of every tuning run (default 0)")
    r.add_argument("--setting", choices=("best", "paper"), default="best",
                   help="'best' (default): fpid's tuned setting; 'paper': the paper's firefly settings, nominal cost")
    r.add_argument("--quick", action="store_true", help="a reduced budget: a smoke check in seconds")
    r.add_argument("--threads", type=int, default=None, help="worker threads (default: all cores)")
    r.add_argument("--no-plots", action="store_true", help="skip the figures")
    r.add_argument("--gif", action="store_true", help="also write an animation of the robot per case")
    r.add_argument("--gif-frames", type=int, default=80, help="frames per animation (default 80)")
    r.set_defaults(func=cmd_reproduce)

    c = sub.add_parser("config", help="print the embedded configuration as a starting point")
    c.add_argument("--default", action="store_true", help="the embedded default (the only one for now)")
    c.set_defaults(func=cmd_config)

    s = sub.add_parser("simulate", help="run one closed-loop simulation from a configuration file")
    s.add_argument("config", help="TOML configuration (see `fpid config --default`)")
    s.add_argument("--out", help="folder for simulation.json and the path figure")
    s.add_argument("--no-plots", action="store_true")
    s.set_defaults(func=cmd_simulate)

    t = sub.add_parser("tune", help="tune a controller from a configuration file")
    t.add_argument("config", help="TOML configuration (see `fpid config --default`)")
    t.add_argument("--out", default="fpid-tune", help="folder for result.json and the checkpoint")
    t.add_argument("--resume", action="store_true", help="continue from the folder's checkpoint")
    t.set_defaults(func=cmd_tune)

    pl = sub.add_parser("plot", help="figures of a saved tuning result (fpid tune's result.json)")
    pl.add_argument("result", help="result.json written by `fpid tune` or TuneResult.save")
    pl.add_argument("--out", help="folder (default: next to the result)")
    pl.set_defaults(func=cmd_plot)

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
