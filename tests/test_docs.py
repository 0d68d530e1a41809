"""The documentation builds without a warning, and every public name of cimp has a docstring."""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: public names without a docstring in modules maintained elsewhere; remove an entry
#: when its docstring is written (the test fails while a listed name has one)
KNOWN_MISSING: set[str] = set()


def public_modules() -> list[str]:
    """Dotted names of the modules under ``cimp/`` with no path component starting with ``_``."""
    out = []
    for f in sorted((ROOT / "cimp").rglob("*.py")):
        parts = f.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if not any(p.startswith("_") for p in parts):
            out.append(".".join(parts))
    return out


def _documented(obj) -> bool:
    return bool((inspect.getdoc(obj) or "").strip())


def undocumented(module) -> list[str]:
    """Public classes, functions, methods and properties defined in ``module`` without a docstring.

    A class needs its own docstring; a method or property may inherit its base's.
    """
    name = module.__name__
    out = [] if (module.__doc__ or "").strip() else [name]
    for attr, obj in vars(module).items():
        if attr.startswith("_") or getattr(obj, "__module__", None) != name:
            continue
        if inspect.isfunction(obj) and not _documented(obj):
            out.append(f"{name}.{attr}")
        if not inspect.isclass(obj):
            continue
        if not (obj.__dict__.get("__doc__") or "").strip():
            out.append(f"{name}.{attr}")
        for member, raw in vars(obj).items():
            if member.startswith("_"):
                continue
            if isinstance(raw, property):
                docs = [
                    getattr(b.__dict__.get(member), "__doc__", None)
                    for b in obj.__mro__
                    if isinstance(b.__dict__.get(member), property)
                ]
                if not any((d or "").strip() for d in docs):
                    out.append(f"{name}.{attr}.{member}")
            elif (
                inspect.isfunction(raw) or isinstance(raw, (staticmethod, classmethod))
            ) and not _documented(getattr(obj, member)):
                out.append(f"{name}.{attr}.{member}")
    return out


@pytest.mark.parametrize("name", public_modules())
def test_public_names_have_docstrings(name):
    try:
        module = importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name and not exc.name.startswith("cimp"):
            pytest.skip(f"{name} needs the optional dependency {exc.name}")
        raise
    missing = set(undocumented(module))
    new = sorted(missing - KNOWN_MISSING)
    assert not new, f"public names of {name} without a docstring: {', '.join(new)}"
    fixed = sorted(k for k in KNOWN_MISSING if _owner(k) == name and k not in missing)
    assert not fixed, f"documented now, remove from KNOWN_MISSING: {', '.join(fixed)}"


def _owner(dotted: str) -> str:
    """The public module that defines ``dotted`` (the longest module prefix)."""
    return max((m for m in public_modules() if dotted.startswith(m + ".")), key=len, default="")


@pytest.mark.skipif(importlib.util.find_spec("sphinx") is None, reason="sphinx is not installed")
def test_docs_build_without_warnings(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-W",
            "--keep-going",
            "-b",
            "html",
            "-q",
            "-d",
            str(tmp_path / "doctrees"),
            str(ROOT / "docs"),
            str(tmp_path / "html"),
        ],
        check=False,
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert proc.returncode == 0, f"sphinx-build -W failed:\n{proc.stderr[-5000:]}"
    html = (tmp_path / "html" / "api.html").read_text()
    assert 'id="cimp.testing.components.check_solver"' in html
    assert 'id="cimp.core.solver.Solver"' in html


def _layers_drawn() -> dict[str, set[str]]:
    """The layering table of docs/architecture.md (the block after its ``layering`` comment)."""
    lines = (ROOT / "docs/architecture.md").read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("<!-- layering:"))
    assert lines[start + 1].startswith("```"), "the layering comment must precede its block"
    end = next(i for i in range(start + 2, len(lines)) if lines[i].startswith("```"))
    drawn = {}
    for row in lines[start + 3 : end]:  # skip the fence and the header row
        package, allowed = row.split(maxsplit=1)
        drawn[package] = (
            set() if allowed.strip() == "-" else {a.strip() for a in allowed.split(",")}
        )
    return drawn


def test_the_architecture_page_draws_the_enforced_layering():
    """docs/architecture.md's table is the LAYERS that tests/test_architecture.py enforces."""
    spec = importlib.util.spec_from_file_location(
        "cimp_test_architecture", ROOT / "tests/test_architecture.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert _layers_drawn() == module.LAYERS


#: prose that states a measured duration ("solve time 0.77 s", "about 10 min", "took 224 s")
_TYPED_TIME = re.compile(
    r"(solve time|solve|wall time|took|about)\s[^.|`]{0,40}?\b\d+(\.\d+)?\s?[-–]?\s?"
    r"(\d+(\.\d+)?)?\s?(s|min|minutes|seconds)\b",
    re.IGNORECASE,
)


def test_every_substitution_a_page_uses_is_defined():
    """A ``{{ name }}`` the pages use is computed by docs/conf.py from the result files (a
    misspelt name would render as the raw braces)."""
    import runpy

    subs = runpy.run_path(str(ROOT / "docs" / "conf.py"))["myst_substitutions"]
    used = {
        (page.name, m[1])
        for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
        for m in re.finditer(r"\{\{\s*(\w+)\s*\}\}", page.read_text())
    }
    assert used, "no page uses a substitution"
    missing = sorted(f"{page}: {name}" for page, name in used if name not in subs)
    assert not missing, missing


def test_no_measured_time_is_typed_in_the_docs():
    """Measured times are MyST substitutions computed from benchmarks/results (see
    benchmarks/README.md), never typed: typed copies drift apart from page to page."""
    typed = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for n, line in enumerate(page.read_text().splitlines(), 1):
            typed += [f"{page.name}:{n}: {m[0]}" for m in _TYPED_TIME.finditer(line)]
    assert not typed, "typed measured times (use a substitution from docs/conf.py):\n" + "\n".join(
        typed
    )
