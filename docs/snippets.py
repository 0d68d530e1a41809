"""Extract and run the shell and Python snippets of ``README.md`` and ``docs/*.md``.

A snippet is a fenced block whose language is ``bash``, ``console`` or ``python``. An HTML
comment on the line before the fence (blank lines between are allowed) marks it:

* ``<!-- docs-test: long -->``: too long for the test suite (a full benchmark, a
  full-size multi-phase plan, a Sphinx build the suite already runs); run by
  ``python benchmarks/doc_snippets.py``;
* ``<!-- docs-test: setup -->``: creates a virtual environment or installs packages; run
  by CI (``.ci/run``), never by the suite.

Every other snippet runs in ``tests/test_doc_snippets.py``. The snippets of one page run
in page order in one fresh directory (so a later snippet may use the ``--out`` folder of
an earlier one), in which every top-level entry of the checkout (``examples``, ``cimp``,
...) is linked, so commands are written as from the root of a checkout. ``bash`` blocks
run through ``bash -e -o pipefail``; in ``console`` blocks only the lines starting with
``$ `` are commands (the others are their output); ``python`` blocks run in a fresh
interpreter. ``cimp`` and ``python`` are those of the running interpreter.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: fence languages that are run
LANGUAGES = ("bash", "console", "python")
#: the markers a snippet may carry, and what they mean
MARKS = {
    "long": "run by benchmarks/doc_snippets.py, not by the test suite",
    "setup": "creates a venv / installs packages: run by CI only",
}
_FENCE = re.compile(r"^(?P<fence>`{3,}|~{3,})(?P<info>[^`]*)$")
_MARK = re.compile(r"^<!--\s*docs-test:\s*(?P<mark>[\w-]+)\s*-->\s*$")


@dataclass(frozen=True)
class Snippet:
    """One fenced block of a page.

    Attributes
    ----------
    page : str
        The page, relative to the checkout (``docs/simulation.md``).
    line : int
        1-based line of the opening fence.
    lang : str
        ``bash``, ``console`` or ``python``.
    code : str
        The block's text.
    mark : str
        ``""`` (run by the suite), ``"long"`` or ``"setup"``.
    """

    page: str
    line: int
    lang: str
    code: str
    mark: str = ""

    @property
    def name(self) -> str:
        """``page:line``, the snippet's identity in reports."""
        return f"{self.page}:{self.line}"

    @property
    def script(self) -> str:
        """What runs: the block, or for ``console`` only its ``$ `` command lines."""
        if self.lang != "console":
            return self.code
        return "\n".join(ln[2:] for ln in self.code.splitlines() if ln.startswith("$ "))

    @property
    def first_line(self) -> str:
        """The first non-blank line of :attr:`script` (for reports)."""
        return next((ln.strip() for ln in self.script.splitlines() if ln.strip()), "")


def pages(root: Path = ROOT) -> list[Path]:
    """``README.md`` and every ``docs/*.md``, in that order."""
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


def extract(path: Path, root: Path = ROOT) -> list[Snippet]:
    """The fenced blocks of ``path`` in ``LANGUAGES``, in page order, with their marks.

    Raises
    ------
    ValueError
        For a ``docs-test`` marker with an unknown kind, or one that is not followed by
        a runnable fenced block.
    """
    rel = path.relative_to(root).as_posix()
    lines = path.read_text().splitlines()
    out: list[Snippet] = []
    mark, mark_line = "", 0
    i = 0
    while i < len(lines):
        line = lines[i]
        m = _MARK.match(line.strip())
        if m:
            if m["mark"] not in MARKS:
                raise ValueError(
                    f"{rel}:{i + 1}: unknown docs-test mark {m['mark']!r}; valid: "
                    f"{', '.join(MARKS)}"
                )
            mark, mark_line = m["mark"], i + 1
            i += 1
            continue
        f = _FENCE.match(line)
        if f is None:
            if line.strip() and mark:
                raise ValueError(f"{rel}:{mark_line}: docs-test mark not followed by a block")
            i += 1
            continue
        fence, lang = f["fence"], f["info"].strip().split(" ")[0]
        j = i + 1
        while j < len(lines) and not (
            lines[j].startswith(fence[0] * len(fence)) and not lines[j].strip(fence[0]).strip()
        ):
            j += 1
        if lang in LANGUAGES:
            out.append(Snippet(rel, i + 1, lang, "\n".join(lines[i + 1 : j]) + "\n", mark))
        elif mark:
            raise ValueError(
                f"{rel}:{mark_line}: docs-test mark before a {lang or 'plain'} block; only "
                f"{', '.join(LANGUAGES)} blocks run"
            )
        mark = ""
        i = j + 1
    return out


def all_snippets(root: Path = ROOT) -> list[Snippet]:
    """Every snippet of every page."""
    return [s for p in pages(root) for s in extract(p, root)]


def prepare(workdir: Path, root: Path = ROOT) -> Path:
    """Link every non-hidden top-level entry of the checkout into ``workdir``."""
    workdir.mkdir(parents=True, exist_ok=True)
    for entry in sorted(root.iterdir()):
        target = workdir / entry.name
        if entry.name.startswith(".") or entry.name in ("out", "build", "dist"):
            continue
        if not target.exists():
            target.symlink_to(entry, target_is_directory=entry.is_dir())
    return workdir


def environment() -> dict[str, str]:
    """The environment of a snippet: this interpreter's ``bin`` first on ``PATH`` (so
    ``cimp`` and ``python`` are the running ones), a non-interactive plot backend."""
    env = dict(os.environ)
    bindir = str(Path(sys.executable).parent)
    env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
    env["MPLBACKEND"] = "Agg"
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


@dataclass
class Outcome:
    """The result of running one snippet."""

    snippet: Snippet
    returncode: int
    seconds: float
    stdout: str
    stderr: str

    @property
    def ok(self) -> bool:
        """True when the snippet exited with 0."""
        return self.returncode == 0

    def report(self, tail: int = 3000) -> str:
        """The snippet, its exit code and the end of its output."""
        return (
            f"{self.snippet.name} ({self.snippet.lang}) exited with {self.returncode}:\n"
            f"{self.snippet.script}\n--- stdout (end) ---\n{self.stdout[-tail:]}\n"
            f"--- stderr (end) ---\n{self.stderr[-tail:]}"
        )


def run(snippet: Snippet, workdir: Path, *, timeout: float = 1800.0) -> Outcome:
    """Run ``snippet`` in ``workdir`` (see the module docstring)."""
    if snippet.lang == "python":
        script = workdir / f"_snippet_{Path(snippet.page).stem}_{snippet.line}.py"
        script.write_text(snippet.script)
        cmd = [sys.executable, str(script)]
    else:
        bash = shutil.which("bash") or "/bin/bash"
        cmd = [bash, "-e", "-o", "pipefail", "-c", snippet.script]
    start = time.perf_counter()
    try:
        proc = subprocess.run(
            cmd,
            cwd=workdir,
            env=environment(),
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
        code, out, err = proc.returncode, proc.stdout, proc.stderr
    except subprocess.TimeoutExpired as exc:
        code = -1
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        err = f"timed out after {timeout:.0f} s"
    return Outcome(snippet, code, time.perf_counter() - start, out, err)
