"""Run the documentation's long snippets, and record the plan output the docs show.

The test suite (``tests/test_doc_snippets.py``) runs every shell and Python snippet of
``README.md`` and ``docs/*.md`` except those marked ``<!-- docs-test: long -->`` (too long
for it: the full Table I, the Sphinx build the suite already runs, ...) and
``<!-- docs-test: setup -->`` (venvs and ``pip install``: CI runs them). This command
runs the long ones, each page in its own temporary folder after the page's earlier
unmarked snippets (a long command may read what they wrote), and prints one line per
snippet: PASS/FAIL, wall time, ``page:line``, the first command.

``--record`` reruns ``cimp plan hyl-jump --out out/hyl-jump`` and writes its output
(per-iteration progress lines left out) to ``benchmarks/results/cimp-plan-hyl-jump.txt``,
which docs/getting-started.md shows; the suite checks its status, iterations and cost
against a fresh run.

Usage::

    python benchmarks/doc_snippets.py              # the long snippets
    python benchmarks/doc_snippets.py --all        # every snippet but the setup ones
    python benchmarks/doc_snippets.py --list       # every snippet and its mark
    python benchmarks/doc_snippets.py --record     # rewrite the recorded plan output
"""

from __future__ import annotations

import argparse
import importlib.util
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECORDED = ROOT / "benchmarks/results/cimp-plan-hyl-jump.txt"


def _snippets_module():
    spec = importlib.util.spec_from_file_location("cimp_doc_snippets", ROOT / "docs/snippets.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def run_pages(snippets, selected, *, keep: Path | None) -> tuple[int, int]:
    """Run the ``selected`` snippets (with the unmarked ones before them on their page);
    print a line per snippet; return the numbers of passed and failed snippets."""
    passed = failures = 0
    for page in dict.fromkeys(s.page for s in selected):
        on_page = [s for s in snippets.all_snippets(ROOT) if s.page == page and s.mark != "setup"]
        last = max(i for i, s in enumerate(on_page) if s in selected)
        with tempfile.TemporaryDirectory(prefix="cimp-doc-") as tmp:
            work = snippets.prepare((keep or Path(tmp)) / page.replace("/", "_"), ROOT)
            for s in on_page[: last + 1]:
                if s not in selected and s.mark:
                    continue
                out = snippets.run(s, work)
                tag = f"[{s.mark}]" if s.mark else ""
                word = "PASS" if out.ok else "FAIL"
                print(
                    f"{word} {out.seconds:7.1f} s  {s.name:<28} {tag:<7} {s.first_line}", flush=True
                )
                if out.ok:
                    passed += 1
                else:
                    failures += 1
                    print(out.report(), file=sys.stderr)
    return passed, failures


def record() -> None:
    """Rewrite :data:`RECORDED` from a fresh ``cimp plan hyl-jump`` run."""
    snippets = _snippets_module()
    with tempfile.TemporaryDirectory(prefix="cimp-doc-") as tmp:
        proc = subprocess.run(
            ["cimp", "plan", "hyl-jump", "--out", "out/hyl-jump"],
            cwd=tmp,
            env=snippets.environment(),
            capture_output=True,
            text=True,
            check=True,
        )
    # Paths as the reader's own run prints them: relative to where they ran the command.
    lines = [
        ln.replace(str(Path(tmp).resolve()) + "/", "").replace(tmp + "/", "")
        for ln in proc.stdout.splitlines()
        if "] it " not in ln
    ]
    RECORDED.write_text("\n".join(lines) + "\n")
    print(f"wrote {RECORDED.relative_to(ROOT)} ({platform.processor() or platform.machine()})")


def main(argv: list[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--all", action="store_true", help="every snippet but the setup ones")
    p.add_argument("--list", action="store_true", help="list the snippets and their marks")
    p.add_argument("--record", action="store_true", help="rewrite the recorded plan output")
    p.add_argument("--keep", type=Path, default=None, help="run in this folder and keep it")
    args = p.parse_args(argv)
    snippets = _snippets_module()
    every = snippets.all_snippets(ROOT)
    if args.list:
        for s in every:
            print(f"{s.name:<28} {s.lang:<8} {s.mark or '-':<6} {s.first_line}")
        return 0
    if args.record:
        record()
        return 0
    selected = [s for s in every if s.mark != "setup" and (args.all or s.mark == "long")]
    passed, failed = run_pages(snippets, selected, keep=args.keep)
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
