"""Every shell command and Python snippet of the README and the docs runs.

The snippets are extracted by ``docs/snippets.py`` (its docstring has the rules): the
snippets of one page run in page order in one temporary directory; those marked
``<!-- docs-test: long -->`` run in ``benchmarks/doc_snippets.py`` instead and those
marked ``<!-- docs-test: setup -->`` (venv creation, ``pip install``) in CI only.
"""

from __future__ import annotations

import importlib.util
import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load_snippets():
    spec = importlib.util.spec_from_file_location("cimp_doc_snippets", ROOT / "docs/snippets.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


snippets = _load_snippets()
SNIPPETS = snippets.all_snippets(ROOT)


def test_snippets_are_found_on_every_page_that_has_commands():
    """The extractor sees the README's and the pages' blocks, and each mark is known."""
    by_page = {s.page for s in SNIPPETS}
    assert {"README.md", "docs/getting-started.md", "docs/simulation.md"} <= by_page
    assert {s.mark for s in SNIPPETS} <= {"", *snippets.MARKS}
    setup = [s for s in SNIPPETS if s.mark == "setup"]
    assert setup and all("pip install" in s.script or "venv" in s.script for s in setup)


def test_a_mark_must_precede_a_runnable_block(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("<!-- docs-test: long -->\n\n```yaml\na: 1\n```\n")
    with pytest.raises(ValueError, match="only bash, console, python blocks run"):
        snippets.extract(page, tmp_path)
    page.write_text("<!-- docs-test: slow -->\n```bash\ntrue\n```\n")
    with pytest.raises(ValueError, match="unknown docs-test mark 'slow'"):
        snippets.extract(page, tmp_path)
    page.write_text("text\n<!-- docs-test: setup -->\n\n```console\n$ echo hi\nhi\n```\n")
    (s,) = snippets.extract(page, tmp_path)
    assert (s.mark, s.lang, s.script, s.line) == ("setup", "console", "echo hi", 4)


@pytest.mark.skipif(not (ROOT / ".ci/run").is_file(), reason="no .ci/run in this checkout")
def test_the_readme_test_command_is_what_ci_runs():
    """The set-up snippets are not run by the suite; CI runs the README's test command."""
    ci = (ROOT / ".ci/run").read_text()
    readme = [s for s in SNIPPETS if s.page == "README.md" and s.mark == "setup"]
    assert any(s.first_line in ci for s in readme), "the README's test command differs from .ci/run"


#: pages with snippets the suite runs, in the order of the docs
SUITE_PAGES = [
    p.relative_to(ROOT).as_posix()
    for p in snippets.pages(ROOT)
    if any(s.page == p.relative_to(ROOT).as_posix() and not s.mark for s in SNIPPETS)
]


@pytest.mark.parametrize("page", SUITE_PAGES)
def test_page_snippets_run(page, tmp_path):
    """Each unmarked snippet of ``page`` exits with 0, run in page order in one folder."""
    work = snippets.prepare(tmp_path / "work", ROOT)
    for snippet in (s for s in SNIPPETS if s.page == page and not s.mark):
        outcome = snippets.run(snippet, work, timeout=600)
        assert outcome.ok, outcome.report()
    if page == "docs/getting-started.md":
        _recorded_output_matches(work / "out/hyl-jump/summary.json")


def _recorded_output_matches(summary_path: Path) -> None:
    """The recorded ``cimp plan hyl-jump`` output that getting-started shows has the
    iterations and cost of the run the page's own command just made (times may differ)."""
    text = (ROOT / "benchmarks/results/cimp-plan-hyl-jump.txt").read_text()
    m = re.search(r"^status: (\w+); (\d+) iterations; .*cost ([\d.]+)", text, re.M)
    assert m, "benchmarks/results/cimp-plan-hyl-jump.txt has no status line"
    summary = json.loads(summary_path.read_text())
    assert m[1] == summary["status"]
    assert int(m[2]) == summary["iterations"]
    assert float(m[3]) == pytest.approx(summary["cost"], abs=1e-5)
