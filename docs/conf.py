"""Sphinx configuration of cimp's documentation (``sphinx-build -W docs docs/_build``).

Two files are generated at build time into ``docs/_generated`` so that they never go
stale: ``schema.json`` (the config JSON schema, as ``cimp schema`` prints it) and
``api_modules.rst`` (one ``automodule`` per public module under ``cimp/``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

project = "cimp"
author = "the cimp developers"
copyright = "the cimp developers, BSD-3-Clause"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "_generated", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "none"
# Optional extras are not needed to document their modules.
autodoc_mock_imports = ["mujoco", "example_robot_data"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True
napoleon_use_rtype = False

html_theme = "alabaster"
html_static_path: list[str] = []


def public_modules() -> list[str]:
    """Dotted names of cimp's public modules (no path component starting with ``_``)."""
    pkg = ROOT / "cimp"
    out = []
    for f in sorted(pkg.rglob("*.py")):
        parts = f.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts):
            continue
        out.append(".".join(parts))
    return out


def _write_generated() -> None:
    gen = HERE / "_generated"
    gen.mkdir(exist_ok=True)
    from cimp.core.config import json_schema

    schema = json.dumps(json_schema(), indent=1) + "\n"
    target = gen / "schema.json"
    if not target.is_file() or target.read_text() != schema:
        target.write_text(schema)
    lines = []
    for name in public_modules():
        is_package = (ROOT / Path(*name.split(".")) / "__init__.py").is_file()
        lines += [name, "-" * len(name), "", f".. automodule:: {name}"]
        if not is_package:
            lines += ["   :members:", "   :show-inheritance:"]
        lines.append("")
    text = "\n".join(lines)
    target = gen / "api_modules.rst"
    if not target.is_file() or target.read_text() != text:
        target.write_text(text)


_write_generated()


def setup(app):
    """Keep napoleon off attribute docstrings.

    cimp documents config fields with prose docstrings ("eps (schedule) of the full phase:
    ..."); napoleon would read the text before the first colon as the attribute's type.
    """
    from sphinx.ext import napoleon

    for listener in list(app.events.listeners.get("autodoc-process-docstring", [])):
        if listener.handler is napoleon._process_docstring:
            app.disconnect(listener.id)

    def process(app, what, name, obj, options, lines):
        if what != "attribute":
            napoleon._process_docstring(app, what, name, obj, options, lines)

    app.connect("autodoc-process-docstring", process)
