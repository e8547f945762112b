"""Example 10: one fuzzy system in three file formats - MATLAB .fis, fuzzylite .fll, IEC 61131-7 .fcl
=====================================================================================================

Writes the paper's FLC in each format, shows the start of each file, reads each back and checks that the
systems read compute what the original does, on a grid of inputs. ``fpid convert IN OUT`` does the same on
the command line; docs/formats.md says how the semantics of the three formats line up.

Run: ``python examples/10_formats.py`` (writes ``paper_flc.fis``, ``.fll`` and ``.fcl`` in the working folder).
"""

import numpy as np

import fpid_core

flc = fpid_core.paper_flc()
grid = np.linspace(-1.0, 1.0, 41)
X = np.array([(e, ce) for e in grid for ce in grid])
reference = flc.evaluate(X)

# %%
# ``write_system`` and ``read_system`` choose the format by the extension.
for extension in ("fis", "fll", "fcl"):
    path = f"paper_flc.{extension}"
    fpid_core.write_system(flc, path)
    text = open(path, encoding="utf-8").read()
    print(f"--- {path}: {len(text.splitlines())} lines, the first 8:")
    print("\n".join(text.splitlines()[:8]))
    back = fpid_core.read_system(path)
    deviation = np.max(np.abs(back.evaluate(X) - reference))
    print(f"read back: {back.n_inputs} inputs, {len(back.rules)} rules, max |difference| on the grid {deviation:.1e}\n")

# %%
# The same system as text, without files: ``dumps_*`` and ``loads_*`` (here fuzzylite's language to FCL).
from fpid_core import fuzzy

fcl_text = fuzzy.dumps_fcl(fuzzy.loads_fll(fuzzy.dumps_fll(flc)))
print("FCL from FLL, rules block:")
print("\n".join(line for line in fcl_text.splitlines() if line.strip().startswith("RULE"))[:400], "...")
