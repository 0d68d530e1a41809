"""The source tree stays clean under the pyproject's ruff settings (lint and format)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("ruff", reason="ruff is not installed (it is in the 'test' extra)")

ROOT = Path(__file__).resolve().parents[1]
PATHS = ["cimp", "tests", "examples", "benchmarks", "docs"]


def _ruff(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ruff", *args, *PATHS],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )


def test_ruff_check_is_clean():
    res = _ruff("check")
    assert res.returncode == 0, f"ruff check found problems:\n{res.stdout}{res.stderr}"


def test_ruff_format_is_clean():
    res = _ruff("format", "--check")
    assert res.returncode == 0, f"ruff format --check would reformat:\n{res.stdout}{res.stderr}"
