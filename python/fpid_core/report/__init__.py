"""The results of the paper's experiments beside the paper's numbers: ``results.json``, ``results.md`` and verdicts.

One module a job:

- :mod:`~fpid_core.report.labels`: the display names of cases, controllers, variants and windows (figures
  use them too);
- :mod:`~fpid_core.report.results`: the results dict (schema, :func:`make_results`, :func:`cases_from_runs`);
- :mod:`~fpid_core.report.verdicts`: :func:`summarize`, the best fpid controller against the paper, cell by cell;
- :mod:`~fpid_core.report.formatting`: how numbers, ratios and markdown tables are written;
- :mod:`~fpid_core.report.markdown`: :func:`results_markdown` (``results.md``);
- :mod:`~fpid_core.report.summary`: :func:`summary_text`, the plain-text summary at the end of a run;
- :mod:`~fpid_core.report.files`: :func:`write_results`, :func:`read_results`, :func:`results_json`;
- :mod:`~fpid_core.report.protocol`: :func:`protocol_markdown`, ``results.md`` of a held-out protocol run;
- :mod:`~fpid_core.report.readme`: :func:`readme_results`, the README's results region.
"""

from __future__ import annotations

from .files import atomic_write_text, read_results, results_json, write_results
from .labels import CASE_NAMES, CONTROLLER_NAMES, WINDOW_TEXT, variant_label
from .markdown import METRIC_HEADS, results_markdown
from .protocol import differences, protocol_markdown
from .readme import readme_results
from .results import CONTROLLER_ORDER, METRICS, SCHEMA, WINDOWS, cases_from_runs, default_paper, make_results
from .summary import summary_text
from .verdicts import CONTENDERS, summarize

__all__ = [
    "CASE_NAMES",
    "CONTENDERS",
    "CONTROLLER_NAMES",
    "CONTROLLER_ORDER",
    "METRICS",
    "METRIC_HEADS",
    "SCHEMA",
    "WINDOWS",
    "WINDOW_TEXT",
    "atomic_write_text",
    "cases_from_runs",
    "default_paper",
    "differences",
    "make_results",
    "protocol_markdown",
    "read_results",
    "readme_results",
    "results_json",
    "results_markdown",
    "summarize",
    "summary_text",
    "variant_label",
    "write_results",
]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
