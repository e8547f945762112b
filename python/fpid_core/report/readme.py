"""The README's results region, from a held-out protocol run."""

from __future__ import annotations

from collections.abc import Mapping

from .formatting import md_table
from .labels import variant_label
from .protocol import CELLS, PATH_CASES, differences, headline_line, primary_keys, protocol_cell_row, seed_text


def readme_results(results: Mapping) -> str:
    """The README's results region: the headline and the primary robot's fpid cells beside the paper's."""
    proto = results["protocol"]
    primary = proto["robot"][0]["name"]
    meta = results.get("metadata", {})
    out = [f"From {seed_text(results)}: `{meta.get('command', 'fpid reproduce')}` took "
           f"{results['timings']['total_s']:.0f} s on {meta.get('machine', '?')} (fpid {meta.get('version', '?')}, "
           f"numpy {meta.get('numpy', '?')}); full tables, the other robots' and the commands in "
           "[docs/results.md](docs/results.md).", ""]
    out += [f"- {headline_line(results, r)}" for r in proto["robot"]]
    out += [""]
    head = ["case", "cell", "paper", "open-loop bound"]
    rows = []
    training = proto["training"]["primary"]
    baselines = [f"{b}/{training}" for b in proto["controllers"].get("baselines", [])]
    for path, cases in PATH_CASES:
        # fpid's controller, then the baselines tuned with the same training, cost and budget.
        keys = primary_keys(results, path, primary)[:1] + [k for k in baselines if k in primary_keys(results, path, primary)]
        for case in cases:
            for cell in CELLS:
                rows.append(protocol_cell_row(case, cell, results, primary, keys))
    head.append(f"fpid, {proto['robot'][0].get('label', primary)}")
    head += [variant_label(k) for k in baselines]
    out += md_table(head, rows) + ["", differences(proto)]
    return "\n".join(out)


__all__ = ["readme_results"]
