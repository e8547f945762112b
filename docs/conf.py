"""Sphinx configuration of fpid's documentation site.

Built by ``python -m sphinx -W --keep-going -b html docs docs/_build/html`` from the repository's root.

Read docs/building.md for what the build runs, what it needs and how long it takes.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE / "_ext"))

import fpid_core  # noqa: E402  (the installed package: its compiled core is what the gallery runs)
import fpid_apipages  # noqa: E402
import fpid_cpppage  # noqa: E402

project = "fpid"
author = "the fpid authors"
copyright = "the fpid authors, MIT licence"
release = fpid_core.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "fpid_sphinx",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_templates", "_ext", "_tools", "_intersphinx", "archive"]
templates_path = ["_templates"]

# -- The generated pages: the Python API from each public module's __all__, the C++ page from the headers ------
# Written before Sphinx collects the sources, into folders .gitignore keeps out of the repository.
API_DIR = HERE / "api" / "generated"
fpid_api_problems = fpid_apipages.write_pages(API_DIR)
(HERE / "api" / "cpp.md").write_text(fpid_cpppage.render_page(ROOT / "cpp" / "include"), encoding="utf-8")

# -- MyST: the existing Markdown pages as they are ----------------------------------------------------------
myst_enable_extensions = ["colon_fence", "deflist"]
# Repository files the site includes as pages (docs/_ext/fpid_sphinx.py: RepositoryPageLinks).
fpid_repository_pages = {"cpp/README": "cpp_library"}
# The pages link to each other's sections by GitHub's heading slugs (protocol.md#lost-runs).
myst_heading_anchors = 4

# -- autodoc, autosummary, numpydoc ---------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"  # the numpydoc sections give the types; signatures stay readable
autodoc_member_order = "bysource"
numpydoc_show_class_members = False  # the class template lists members through autodoc instead
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = True
numpydoc_xref_aliases = {
    "Generator": "numpy.random.Generator",
    "Figure": "matplotlib.figure.Figure",
    "Axes": "matplotlib.axes.Axes",
    "path-like": "os.PathLike",
    "path": "os.PathLike",
    "mapping": "collections.abc.Mapping",
    **fpid_apipages.class_aliases(),
}
# Words in type descriptions that are prose, not names ("float, optional", "tuple of str"): left as text.
numpydoc_xref_ignore = "all"

# -- intersphinx, offline: inventories committed in docs/_intersphinx (docs/_tools/make_inventories.py) --------
INV = HERE / "_intersphinx"
intersphinx_mapping = {
    "python": ("https://docs.python.org/3", str(INV / "python.inv")),
    "numpy": ("https://numpy.org/doc/stable", str(INV / "numpy.inv")),
    "scipy": ("https://docs.scipy.org/doc/scipy", str(INV / "scipy.inv")),
    "matplotlib": ("https://matplotlib.org/stable", str(INV / "matplotlib.inv")),
}
intersphinx_timeout = 1

# -- the gallery: examples/ executed at build time ---------------------------------------------------------
# The examples write their files (PNGs, exported C) into their working folder, which sphinx-gallery makes the
# script's own folder: run them from a copy under _build so the repository's examples/ stays clean.
GALLERY_SRC = HERE / "_build" / "gallery-src"
if GALLERY_SRC.exists():
    shutil.rmtree(GALLERY_SRC)
shutil.copytree(ROOT / "examples", GALLERY_SRC, ignore=shutil.ignore_patterns("__pycache__", "*.png", "fpid-export"))

# Examples with long tunings get a smaller budget on the site: fpid_sphinx.GALLERY_ARGS.
sphinx_gallery_conf = {
    "examples_dirs": str(GALLERY_SRC),
    "gallery_dirs": "gallery",
    "filename_pattern": r"/\d\d_[^/]+\.py$",
    "ignore_pattern": r"(__init__|make_measured)\.py$",
    "within_subsection_order": "FileNameSortKey",
    "reset_argv": "fpid_sphinx.gallery_argv",
    "image_scrapers": ("fpid_sphinx.png_files_scraper", "matplotlib"),
    "download_all_examples": False,
    "show_memory": False,
    "plot_gallery": "True",
    "remove_config_comments": True,
    "min_reported_time": 0,
    "default_thumb_file": str(HERE / "figures" / "flc_surface.png"),
}
os.environ.setdefault("MPLBACKEND", "Agg")

# -- HTML ------------------------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"fpid {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 6,
    "secondary_sidebar_items": ["page-toc"],
}
# The theme's colour mode on a first visit (left empty, its script logs an error in the console).
html_context = {"default_mode": "auto"}
html_favicon = "figures/flc_surface.png"
# Pages without a section of their own: no empty navigation column beside their wide tables.
html_sidebars = {page: [] for page in ("index", "tables", "building")}
html_static_path: list[str] = []
html_show_sourcelink = False
