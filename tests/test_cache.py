"""Compiled NLP functions: the same plans, a cache reused across builds, a clean fallback."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from cimp.core import compiled
from cimp.core.config import load

#: the shortest jump horizon: its generated C compiles fastest
SHORT = ["task.params.N=4"]


def _solver(flag):
    return [f"recipe.params.solver={{kind: ipopt, params: {{compile: {flag}}}}}"]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cimp-cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("CIMP_CACHE_DIR", str(folder))
        yield folder


def _plan(overrides):
    s = load("hyl-jump", SHORT + overrides)
    return s.pipeline.run(s.robot, s.task, s.terrain).plan


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_a_compiled_solve_gives_the_uncompiled_plan_and_a_second_build_hits_the_cache(cache):
    plain = _plan(_solver("false"))
    before = dict(compiled.STATS)
    first = _plan(_solver("true"))
    assert compiled.STATS["compiles"] == before["compiles"] + 1
    np.testing.assert_allclose(first.q, plain.q, atol=1e-8)
    np.testing.assert_allclose(first.tau, plain.tau, atol=1e-8)
    assert first.metrics["cost"] == pytest.approx(plain.metrics["cost"], abs=1e-8)
    second = _plan(_solver("true"))  # a fresh pipeline: the NLP is built again
    assert compiled.STATS["hits"] == before["hits"] + 1
    assert compiled.STATS["compiles"] == before["compiles"] + 1
    np.testing.assert_array_equal(second.q, first.q)
    assert len(compiled.entries()) == 1
    # another process finds the same library
    code = (
        "from cimp.core import compiled; from cimp.core.config import load; "
        f"s = load('hyl-jump', {SHORT + _solver('true')!r}); "
        "s.pipeline.run(s.robot, s.task, s.terrain); print(compiled.STATS['hits'])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "1"


def test_the_key_changes_with_the_nlp(cache):
    keys = []
    for extra in ([], [], ["task.params.goal_weight=50.0"], ["terrain={kind: step}"]):
        s = load("hyl-jump", SHORT + extra)
        phase = s.pipeline.phases[0]
        prob = phase.problem(s.robot, s.task, s.terrain, phase.create_data())[0]
        keys.append(compiled.nlp_key(prob.nlp, "ipopt"))
    assert keys[0] == keys[1] and len(keys[0]) == 64  # the same NLP, the same library
    assert len(set(keys[1:])) == 3
    assert compiled.nlp_key(prob.nlp, "ipopt") != compiled.nlp_key(prob.nlp, "sqpmethod")


def test_without_a_compiler_one_warning_and_the_uncompiled_path(cache, monkeypatch):
    monkeypatch.setenv("CC", "no-such-compiler-cimp")
    monkeypatch.setattr(compiled, "_WARNED", False)
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        plan = _plan(_solver("true"))
    assert plan.solver[0]["status"] == "success"
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _plan(_solver("true"))  # no second warning


def test_cache_info_and_clear(cache, tmp_path, monkeypatch, capsys):
    from cimp.cli import main

    (cache / "nlp").mkdir(exist_ok=True)
    (cache / "nlp" / ("0" * 64 + ".so")).write_bytes(b"x" * 10)
    (cache / "nlp" / ".build-interrupted").mkdir()
    assert main(["cache", "info"]) == 0
    assert str(cache) in capsys.readouterr().out
    assert main(["cache", "clear"]) == 0
    assert "removed" in capsys.readouterr().out
    assert not (cache / "nlp" / ("0" * 64 + ".so")).exists()
    assert not (cache / "nlp" / ".build-interrupted").exists()
