"""fpid's own Sphinx glue: the API pages' problems as build warnings, links to included repository files,
and the gallery's hooks.

The gallery hooks are named in ``sphinx_gallery_conf`` by their dotted names (docs/conf.py):

- :func:`gallery_argv` gives an example its command line on the site (a smaller budget for long tunings);
- :func:`png_files_scraper` puts the PNGs a code block wrote into the example's folder on the page. The
  examples save their figures with fpid's plotting functions, which close them, so matplotlib's own scraper
  would see nothing.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from sphinx import addnodes
from sphinx.application import Sphinx
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util import logging

logger = logging.getLogger(__name__)

# The long tunings run with a smaller budget on the site (each example's page says so); run by hand, an example
# keeps its own defaults. tests/test_examples.py runs them smaller still. 03 keeps the paper's budget (20,000
# rollouts, about 20 s on 2 cores): smaller, the paper-literal search loses the path, which is not what it shows.
GALLERY_ARGS = {
    "07_tune_fis.py": ["--generations", "20"],
}


def gallery_argv(gallery_conf: dict[str, Any], script_vars: dict[str, Any]) -> list[str]:
    """The command-line arguments an example gets on the site (:data:`GALLERY_ARGS`, else none)."""
    return list(GALLERY_ARGS.get(Path(script_vars["src_file"]).name, []))


# Per example folder, the PNGs (and their modification times) the scraper saw last.
_seen: dict[str, dict[Path, float]] = {}


def _pngs(folder: Path) -> dict[Path, float]:
    return {p: p.stat().st_mtime for p in folder.glob("*.png")}


def png_files_scraper(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any]) -> str:
    """The PNG files the last code block wrote into the example's folder, as images of the page."""
    import matplotlib.pyplot as plt
    from sphinx_gallery.scrapers import figure_rst

    folder = Path(block_vars["src_file"]).parent
    # The folder is a fresh copy of examples/ per build (docs/conf.py), so what is new was written by this block.
    before = _seen.setdefault(str(folder), {})
    now = _pngs(folder)
    new = sorted(p for p, t in now.items() if before.get(p) != t)
    _seen[str(folder)] = now
    if plt.get_fignums():  # the figure is still open: matplotlib's scraper shows it, once
        return ""
    paths = []
    for png, target in zip(new, block_vars["image_path_iterator"]):
        shutil.copyfile(png, target)
        paths.append(target)
    return figure_rst(paths, gallery_conf["src_dir"]) if paths else ""


class RepositoryPageLinks(SphinxPostTransform):
    """Links from a page to a repository file the site includes as a page of its own go to that page.

    The Markdown pages link to files beside docs/ as they sit in the repository (``../cpp/README.md``), which
    reads right on a forge; here such a link would point outside the site. ``fpid_repository_pages`` maps
    the file (relative to the repository, without suffix) to the page that includes it; any other link out
    of docs/ is left alone, and MyST reports it.
    """

    default_priority = 5  # before MyST resolves its references (priority 9)

    def run(self, **kwargs: Any) -> None:
        root = Path(self.env.srcdir).parent
        pages = self.config.fpid_repository_pages
        for node in self.document.findall(addnodes.pending_xref):
            if node.get("reftype") != "myst" or node.get("refdomain") != "doc":
                continue
            target = Path(node["reftarget"])
            if target.is_absolute() and target.is_relative_to(root):
                page = pages.get(target.relative_to(root).as_posix())
                if page is not None:
                    node["reftarget"] = page


def _report_api_problems(app: Sphinx) -> None:
    for problem in app.config.fpid_api_problems:
        logger.warning("API reference: %s", problem, type="fpid", subtype="api")


def setup(app: Sphinx) -> dict[str, Any]:
    app.add_config_value("fpid_api_problems", [], "env")
    app.add_config_value("fpid_repository_pages", {}, "env")
    app.add_post_transform(RepositoryPageLinks)
    app.connect("builder-inited", _report_api_problems)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
