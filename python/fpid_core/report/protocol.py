"""``results.md`` of a held-out protocol run (:func:`fpid_core.paper.protocol.run`), and the pieces the README shares."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..rollout.simulate import LOST_COMMAND_FACTOR, LOST_COMMAND_SHARE, LOST_DISTANCE
from .formatting import md_table, num, published, ratio
from .labels import case_name, variant_label

#: The lost-path rule in one sentence, with the thresholds the results were judged by.
LOST_RULE = (f"A run is lost when it diverges, when its position error grows more than {LOST_DISTANCE:g} m above the "
             f"start's, or when more than {LOST_COMMAND_SHARE:.0%} of its commands exceed {LOST_COMMAND_FACTOR:g}x "
             "the wheel-speed limit (docs/protocol.md, \"Lost runs\")")

_CELL_HEADS = {"mse_x": "MSE x", "mse_y": "MSE y", "mse_theta": "MSE θ"}
#: The paper's two paths and the cases run on each: (nominal, robustness).
PATH_CASES = (("infinity", ("infinity", "infinity_robust")), ("star", ("star", "star_robust")))
CELLS = ("mse_x", "mse_y", "mse_theta")


def differences(proto: Mapping) -> str:
    """The box "how fpid's tuned controller differs from the paper's", from the protocol it ran under."""
    stages = proto["tuning"]["stages"]
    budget = sum(st["n"] * st["generations"] for st in stages)
    plan = " then ".join(f"{st['optimizer']} {st['n']} x {st['generations']}" for st in stages)
    scale = "the sum of the log ratios of the MSE cells to the paper's" if proto["cost"].get("cell_scale") == "log" \
        else "the sum of the MSE cells in units of the paper's"
    from ..paper import experiments as _exp  # the controllers' structure: experiments.toml

    spec = _exp.DEFAULT["controllers"].get(proto["controllers"]["infinity"], {})
    structure = ""
    if spec.get("anti_windup", "none") != "none":
        structure += f"anti-windup ({spec['anti_windup']}) against the robot's wheel limits; "
    if spec.get("lateral_gain"):
        structure += f"a heading reference theta_r + atan({spec['lateral_gain']:g} e2) that steers a lateral error out; "
    if spec.get("integral_band"):
        structure += (f"integrators that hold while the robot is more than {spec['integral_band']:g} m from its "
                      "reference point; ")
    feed = "feed-forward of the reference wheel speeds"
    if spec.get("kanayama_base") is not None:
        feed = ("the six blocks as a correction on Kanayama's law (fed forward in place of the reference speeds, its "
                "3 gains tuned first by the same training and budget; the correction dropped when the law alone "
                "costs less)")
    conditions = proto.get("conditions") or {}
    training = ""
    if proto["training"]["primary"] == "randomised" and conditions.get("n"):
        training = (f", over the nominal case and {conditions['n']} scenarios drawn per seed (offset starts, wheel "
                    f"disturbances, delay, mismatch, slip; weight {conditions.get('weight', 1.0):g} each), a lost "
                    "run paying a penalty on top of its cost")
    return f"""\
> **How fpid's tuned controller differs from the paper's.** Same FLC (Table 1, 7 Gaussian sets, min/max/
> centroid on 101 points) and the same six PI+PD blocks, but: errors in the robot frame (the paper's global
> ex, ey cannot steer once the heading sweeps all directions); {feed};
> {structure}the gains of the L and R blocks of each loop mirrored (12 searched instead of 24) in log-scaled bounds
> from the linearised gains; {plan} ({budget:,} evaluations, firefly on bound-normalised distances, PSO in a
> box shrunk around the firefly's best) instead of the paper's firefly 20 x 1000; a cost of {scale} plus
> {proto['cost']['smoothness']:g} x the commands' total variation over the reference's{training}. The paper-literal setting
> (`fpid reproduce --setting literal`) keeps the paper's choices."""


def seed_text(results: Mapping) -> str:
    """``"5 held-out seeds (10-14)"``: how many seeds of which roles the run used."""
    roles = list(results["seeds"].values())
    seeds = sorted(int(s) for s in results["seeds"])
    if not seeds:
        return "no finished seed"
    kinds = sorted(set(roles))
    span = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}-{seeds[-1]}" if seeds == list(
        range(seeds[0], seeds[-1] + 1)) else ", ".join(map(str, seeds))
    what = " and ".join({"design": "design", "heldout": "held-out", "other": "unplanned"}[k] for k in kinds)
    return f"{len(seeds)} {what} seed{'s' if len(seeds) > 1 else ''} ({span})"


def protocol_cell_row(case: str, cell: str, results: Mapping, robot: str, keys: Sequence[str]) -> list[str]:
    """One table row: the case and cell, the paper's value, the open-loop bound, then each variant's median."""
    s = results["summary"]["cells"][robot][case]
    paper = results["paper"][case][cell]
    row = [case_name(case), _CELL_HEADS[cell], published(paper), bound_text(results, robot, case, cell)]
    for k in keys:
        c = s[k][cell]
        text = f"{num(c['median'])} ({ratio(c['median_ratio'])})"
        # Lost seeds are named next to the median they are part of, never left to the median to hide.
        lost = c.get("lost")
        if c["seeds"] > 1:
            text += f", {lost}/{c['seeds']} lost" if lost else ""
            text += f", {c['share_beat']:.0%} beat, worst {ratio(c['worst_ratio'])}"
        else:
            text += " ✓" if c["share_beat"] == 1.0 else " ✗"
            text += ", lost" if lost else ""
        row.append(text)
    return row


BOUND_RULE = (" The open-loop bound brackets the lowest MSE any wheel-command sequence reaches on the robot: a "
              "certified lower end (no sequence goes below it) and the best sequence found (achieved); a cell is out "
              "of reach when the lower end is above the paper's value (docs/protocol.md, \"The open-loop bound\").")


def bound_text(results: Mapping, robot: str, case: str, cell: str) -> str:
    """The open-loop bound of a cell as shown: ``lower – upper`` (certified, achieved), out of reach if proved."""
    from ..paper.protocol import judged_bound

    upper = results.get("bounds", {}).get(robot, {}).get(case, {}).get(cell)
    judged = judged_bound(results, robot, case, cell)
    # A file of fpid before lower ends shows the search's result alone (and is judged on it).
    shown = num(upper) if "lower_bounds" not in results or judged is None else f"{num(judged)} – {num(upper)}"
    return shown + (" (out of reach)" if judged is not None and judged >= results["paper"][case][cell] else "")


def primary_keys(results: Mapping, path: str, robot: str) -> list[str]:
    """The variants run for one path and robot, the primary fpid controller first."""
    per_variant = next(iter(results["runs"].values()))[robot][path]
    return list(per_variant)


def headline_line(results: Mapping, robot: Mapping) -> str:
    """One robot's headline: cells beaten at the median and at every seed, and those out of reach."""
    h = results["summary"]["headline"][robot["name"]]
    n = results["summary"]["seeds"]
    text = (f"**{robot.get('label', robot['name'])}**: {h['median_beats']} of the paper's {h['cells']} cells beaten "
            f"at the median over {n} seed{'s' if n > 1 else ''}, {h['all_seeds_beat']} at every seed")
    if h["out_of_reach"]:
        proved = "certified lower end of the open-loop bound" if "lower_bounds" in results else "open-loop bound"
        text += (f"; {h['out_of_reach']} cells are out of reach of any command sequence on this robot ({proved} "
                 f"above the paper's value), and in {h['within_2x_bound']} of those fpid comes within 2x of "
                 "the bound")
    holding = bool(results.get("protocol", {}).get("conditions", {}).get("holding"))
    return (text + "; " + lost_text(h.get("lost"), n) + "." + kept_text(h.get("corrections_kept"), n, holding)
            + versus_text(h.get("versus"), h["cells"]))


def kept_text(kept: Mapping | None, seeds: int, holding: bool = False) -> str:
    """How often the fuzzy correction on a Kanayama base was kept, per path, in words; ``holding``: the gate
    also judged how it held the path after each kind of condition alone."""
    if not kept:
        return ""
    per = " and ".join(f"{n} of {seeds} seeds on the {path} path" for path, n in kept.items())
    held = ", or it held the path worse than the law after one kind of condition alone" if holding else ""
    return (f" The fuzzy correction on the Kanayama law was kept in {per}; in the other seeds it did not beat the "
            f"law alone in training and on fresh conditions of the family{held}, and the controller is that law.")


def versus_text(versus: Mapping | None, cells: int) -> str:
    """The primary controller next to each baseline, in words, naming every cell where it is worse."""
    if not versus:
        return ""
    parts = []
    for key, v in versus.items():
        worse = "; worse in " + ", ".join(
            f"{case_name(case)} {_CELL_HEADS[cell]} ({ratio(r)} the baseline's)" for case, cell, r in v["worse"]
        ) if v["worse"] else ""
        parts.append(f"at least as good as {variant_label(key)} at the median in {v['not_worse']} of {cells} "
                     f"cells{worse}")
    return " Next to its baselines (same robot, cost and budget): " + "; ".join(parts) + "."


def lost_text(lost: Mapping | None, seeds: int) -> str:
    """The lost runs of a robot's primary controller, in words: per case the seeds that lost the path."""
    if lost is None:
        return "lost runs not recorded (results written before fpid detected them)"
    if not lost:
        return "no run of fpid's controller lost the path"
    return "fpid's controller lost the path in " + " and ".join(
        f"{n} of {seeds} seed{'s' if seeds > 1 else ''} ({case_name(c)})" for c, n in lost.items())


def sim2sim_text(sim2sim: Mapping, seeds: int) -> list[str]:
    """A section on the same controllers on the dynamic plant, from a ``tools/sim2sim.py`` record."""
    roles = list(sim2sim["controllers"])
    cells = sim2sim["cells"]
    per = []
    for role in roles:
        worse = sum(c[role]["dynamic"] > c[role]["kinematic"] for c in cells)
        # Lost runs are per (seed, case): counted once per case, on its first cell.
        lost = sum(c[role]["lost_dynamic"] for c in cells if c["cell"] == "mse_x")
        per.append(f"{variant_label(sim2sim['controllers'][role])}: worse at the median in {worse} of {len(cells)} "
                   f"cells, {lost} lost run{'s' if lost != 1 else ''}")
    labels = {"mse_x": "MSE x", "mse_y": "MSE y", "mse_theta": "MSE θ"}
    head = ["case", "cell"] + [f"{variant_label(sim2sim['controllers'][r])}: {w}" for r in roles
                               for w in ("kinematic", "dynamic", "dynamic / kinematic")]
    rows = [[case_name(c["case"]), labels.get(c["cell"], c["cell"])]
            + [x for r in roles for x in (num(c[r]["kinematic"]), num(c[r]["dynamic"]), f"{c[r]['ratio']:.3g}")]
            for c in cells]
    return ["## On a physical robot model", "",
            f"The same controllers of the {sim2sim['robot']['name']} robot, re-simulated on the MuJoCo robot standing "
            f"for it over the same {seeds} seeds (`tools/sim2sim.py`; the plant, the mapping of the limits, lost runs "
            "and torque saturation: docs/physics.md): " + "; ".join(per) + ". Medians over the seeds, lost runs "
            "included:", "", *md_table(head, rows), ""]


def protocol_markdown(results: Mapping, sim2sim: Mapping | None = None) -> str:
    """``results.md`` of a :func:`fpid_core.paper.protocol.run` result: headline, per-robot tables, commands;
    with ``sim2sim`` (a ``tools/sim2sim.py`` record of these results), the same controllers on the dynamic plant."""
    proto = results["protocol"]
    meta = results.get("metadata", {})
    out = ["# fpid: the experiments of Mohamed & Abbas under a held-out protocol", ""]
    out.append(f"From {seed_text(results)}; written by `{meta.get('command', 'fpid reproduce')}` "
               f"(fpid {meta.get('version', '?')}, numpy {meta.get('numpy', '?')}, {meta.get('machine', '?')}, "
               f"{results['timings']['total_s']:.0f} s wall)." + (f" Lost runs {meta['lost']}." if "lost" in meta else ""))
    if results.get("partial"):
        out += ["", f"**PARTIAL**: interrupted; seeds not run: {results.get('missing_seeds')}."]
    if not results["seeds"]:  # Ctrl-C before the first seed ended: a report that says so, not a traceback
        return "\n".join(out + ["", "No seed finished, so there is nothing to report yet: run the command again."])
    if results.get("quick"):
        out += ["", "**QUICK**: a smoke run with a reduced budget; these numbers are not results."]
    out += ["", "Cells are MSEs over k = 1..N (the paper window); ratios are ours / paper; one fpid controller "
            "per path, fixed before evaluation; the robustness cases are out of sample for nominal-trained and "
            "randomised-trained controllers (gains not re-tuned: the randomised family does not contain them, "
            "docs/holds.md); robust-trained controllers saw the robustness case in their tuning cost and are "
            f"reported apart. {LOST_RULE}; each cell says how many seeds were lost, and the median is over every "
            "seed, lost ones included." + (BOUND_RULE if "lower_bounds" in results else ""), "", "## Headline", ""]
    out += [f"- {headline_line(results, r)}" for r in proto["robot"]]
    out += ["", differences(proto), ""]
    for robot in proto["robot"]:
        name = robot["name"]
        out += [f"## {robot.get('label', name)}", ""]
        for path, (nominal, robust) in PATH_CASES:
            keys = primary_keys(results, path, name)
            head = ["case", "cell", "paper", "open-loop bound"] + [variant_label(k) for k in keys]
            rows = [protocol_cell_row(case, cell, results, name, keys) for case in (nominal, robust) for cell in CELLS]
            out += md_table(head, rows) + [""]
            cmd_head = ["case", "commands of", "max abs wheel speed [m/s]", "max abs wheel accel [m/s²]",
                        "total variation [m/s]"]
            cmd_rows = []
            for case in (nominal, robust):
                ref = results["reference_commands"][name][case]
                cmd_rows.append([case_name(case), "reference"] + [
                    num(ref[m]) for m in ("max_wheel_speed", "max_wheel_accel", "total_variation")])
                for k in keys:
                    c = results["summary"]["commands"][name][case][k]
                    cmd_rows.append(["", variant_label(k)] + [
                        num(c[m]) for m in ("max_wheel_speed", "max_wheel_accel", "total_variation")])
            out += md_table(cmd_head, cmd_rows) + [""]
    ref3 = results["ref3"]
    out += ["## The paper's ref [3] (Table 3), shown apart", "",
            f"Neural PID tuned by PSO, star robustness case: MSE x {published(ref3['mse_x'])}, y "
            f"{published(ref3['mse_y'])}, θ {published(ref3['mse_theta'])} (the θ value is likely a 2π wrapping "
            "slip). Every controller above beats it; it is not counted.", ""]
    if sim2sim is not None:
        out += sim2sim_text(sim2sim, len(results["seeds"]))
    return "\n".join(out)


__all__ = ["differences", "protocol_markdown"]
