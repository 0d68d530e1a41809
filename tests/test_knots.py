"""Derivatives built knot by knot (cimp.core.knots) equal casadi's derivatives of the whole
NLP graph, and IPOPT with them (``derivatives: knots``) finds the same plan."""

from __future__ import annotations

import os
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from cimp.core.config import load
from cimp.core.errors import ConfigError
from cimp.core.knots import knot_derivatives, knot_groups


def _problem(preset, overrides, phase=0):
    s = load(preset, overrides)
    ph = s.pipeline.phases[phase]
    task = ph.task_for(s.task)
    prob = ph.transcription.transcribe(
        s.robot, task, s.terrain, ph.dynamics, ph.contact, ph.relaxation
    )
    return prob, task


def _compare(prob, task, seed=0):
    nlp = prob.nlp
    d = knot_derivatives(nlp)
    x, p, g, f = nlp.x, nlp.p, nlp.g, nlp.f
    rng = np.random.default_rng(seed)
    pv = prob.params(task, eps=1e-3)
    xv = np.asarray(nlp.x0).ravel() + 0.05 * rng.standard_normal(nlp.nx)
    lam = rng.standard_normal(nlp.ng)
    g_ref, jac_ref = ca.Function("ref", [x, p], [g, ca.jacobian(g, x)])(xv, pv)
    g_new, jac_new = d["jac_g"](xv, pv)
    np.testing.assert_array_equal(np.array(g_new), np.array(g_ref))
    assert jac_new.sparsity() == jac_ref.sparsity()
    np.testing.assert_allclose(np.array(jac_new), np.array(jac_ref), rtol=0, atol=1e-12)
    s, lg = ca.SX.sym("s"), ca.SX.sym("l", nlp.ng)
    hess = ca.Function("h", [x, p, s, lg], [ca.triu(ca.hessian(s * f + ca.dot(lg, g), x)[0])])
    h_ref, h_new = hess(xv, pv, 0.7, lam), d["hess_lag"](xv, pv, 0.7, lam)
    assert h_new.sparsity() == h_ref.sparsity()
    np.testing.assert_allclose(np.array(h_new), np.array(h_ref), rtol=0, atol=1e-10)
    f_new, grad_new = d["grad_f"](xv, pv)
    np.testing.assert_allclose(float(f_new), float(ca.Function("f", [x, p], [f])(xv, pv)))
    np.testing.assert_allclose(
        np.array(grad_new), np.array(ca.Function("gf", [x, p], [ca.gradient(f, x)])(xv, pv))
    )
    return d


@pytest.mark.parametrize(
    "preset, overrides, phase",
    [
        ("hyl-jump", ["task.params.N=8"], 0),
        ("hyl-jump", ["task.params.N=8", "recipe.kind=hierarchical"], 0),  # centroidal
        ("hyl-step10-midpoint", ["task.params.N=8"], -1),  # clearance rows between knots
    ],
)
def test_knot_derivatives_equal_casadis_of_the_whole_graph(preset, overrides, phase):
    prob, task = _problem(preset, overrides, phase)
    _compare(prob, task)
    groups = knot_groups(prob.nlp)
    knots = {k for b in prob.nlp.con_blocks.values() for k in (b.knots or [None])}
    assert sum(len(members) for *_, members in groups) == len(knots)  # each knot once
    assert len(groups) < len(knots) / 2  # the interior knots share one Function


def test_knot_derivatives_are_built_once_per_nlp():
    prob, _ = _problem("hyl-jump", ["task.params.N=6"])
    assert knot_derivatives(prob.nlp) is knot_derivatives(prob.nlp)
    assert knot_derivatives(prob.nlp, 2) is knot_derivatives(prob.nlp, 2)
    assert knot_derivatives(prob.nlp, 2) is not knot_derivatives(prob.nlp)
    with pytest.raises(ValueError, match="at least 1"):
        knot_derivatives(prob.nlp, 0)


def _same_derivatives(prob, task, a, b, *, seed=3, atol=0.0):
    """Knot derivative sets ``a`` and ``b`` of ``prob`` evaluate the same Jacobian (with the
    constraints) and Hessian, sparsity included, at a random point."""
    nlp = prob.nlp
    rng = np.random.default_rng(seed)
    xv = np.asarray(nlp.x0).ravel() + 0.05 * rng.standard_normal(nlp.nx)
    pv, lam = prob.params(task, eps=1e-3), rng.standard_normal(nlp.ng)
    for name, args in (("jac_g", (xv, pv)), ("hess_lag", (xv, pv, 0.3, lam))):
        u, v = a[name](*args), b[name](*args)
        for x, y in zip(u if isinstance(u, tuple) else [u], v if isinstance(v, tuple) else [v]):
            assert x.sparsity() == y.sparsity()
            np.testing.assert_allclose(np.array(y), np.array(x), rtol=0, atol=atol)


def test_threaded_knot_derivatives_equal_the_serial_ones():
    """casadi's thread map over the knots (``threads: 2``) evaluates the same values."""
    prob, task = _problem("hyl-jump", ["task.params.N=12"])
    _same_derivatives(prob, task, knot_derivatives(prob.nlp), knot_derivatives(prob.nlp, 2))


def test_ipopt_with_knot_derivatives_finds_the_same_plan(tmp_path):
    from cimp.run import plan

    base = ["task.params.N=20", "task.params.h=0.05", "task.params.goal_height=0.8"]
    knots = base + [
        "recipe.params.solver.kind=ipopt",
        "recipe.params.solver.params.derivatives=knots",
    ]
    a = plan(load("hyl-jump", base), log=None, plot=False)
    b = plan(load("hyl-jump", knots), log=None, plot=False)
    assert a.ok and b.ok, (a.error, b.error)
    assert b.summary["check"]["passed"]
    np.testing.assert_allclose(b.plan.q, a.plan.q, atol=1e-6)
    np.testing.assert_allclose(b.plan.tau, a.plan.tau, atol=1e-4)
    assert abs(b.summary["iterations"] - a.summary["iterations"]) <= 5


def test_compiled_knot_derivatives_equal_the_uncompiled_and_are_cached(tmp_path, monkeypatch):
    """``compile`` with ``derivatives: knots`` compiles the few distinct knot Functions
    (whatever the horizon): the same values as the SX ones; a second NLP of the same
    knots, at another horizon, loads them from the cache (hits, no compile); IPOPT with
    them finds the plan of the uncompiled derivatives."""
    from cimp.core import compiled
    from cimp.run import plan

    monkeypatch.setenv("CIMP_CACHE_DIR", str(tmp_path / "cache"))
    prob, task = _problem("hyl-jump", ["task.params.N=8"])
    nlp = prob.nlp
    before = dict(compiled.STATS)
    plain, built = knot_derivatives(nlp), knot_derivatives(nlp, compile=True)
    n_fns = 3 * len(knot_groups(nlp))
    assert compiled.STATS["compiles"] - before["compiles"] == n_fns
    assert len(compiled.entries()) == n_fns
    _same_derivatives(prob, task, plain, built, atol=1e-13)
    # casadi's thread map over the compiled Functions too
    _same_derivatives(prob, task, plain, knot_derivatives(nlp, 2, compile=True), atol=1e-13)
    longer, _ = _problem("hyl-jump", ["task.params.N=10"])
    before = dict(compiled.STATS)
    knot_derivatives(longer.nlp, compile=True)
    assert compiled.STATS["compiles"] == before["compiles"]
    assert compiled.STATS["hits"] - before["hits"] == n_fns
    base = ["task.params.N=20", "task.params.h=0.05", "task.params.goal_height=0.8"]
    solver = ["recipe.params.solver.kind=ipopt", "recipe.params.solver.params.derivatives=knots"]
    a = plan(load("hyl-jump", base + solver), log=None, plot=False)
    b = plan(
        load("hyl-jump", [*base, *solver, "recipe.params.solver.params.compile=true"]),
        log=None,
        plot=False,
    )
    assert a.ok and b.ok, (a.error, b.error)
    np.testing.assert_allclose(b.plan.q, a.plan.q, atol=1e-8)
    assert b.summary["iterations"] == a.summary["iterations"]


def test_knot_solver_options_are_checked():
    with pytest.raises(ConfigError, match="graph"):
        load(
            "hyl-jump",
            ["recipe.params.solver.kind=ipopt", "recipe.params.solver.params.derivatives=all"],
        )
    with pytest.raises(ConfigError, match="derivatives 'knots' only"):
        load(
            "hyl-jump",
            ["recipe.params.solver.kind=ipopt", "recipe.params.solver.params.threads=2"],
        )


def test_hyq_knot_derivatives_equal_casadis():
    from cimp.robots.hyq import hyq_available

    if not hyq_available():
        pytest.skip("example-robot-data is not installed (pip install 'cimp[robots]')")
    prob, task = _problem("hyq-jump", ["task.params.N=4", "task.params.h=0.05"])
    _compare(prob, task)


def test_rows_of_parameters_alone_and_rows_without_a_knot_are_differentiated_too():
    """A knot whose rows depend on no variable (parameters only) and rows without a knot
    (one group over the variables they use) are covered like any other."""
    from cimp.core.nlp import NLPBuilder

    b = NLPBuilder("t")
    x = b.variable("x", 2)
    ys = b.variable("y", 1, knots=[0, 1, 2])
    y = [ys[:, k] for k in range(3)]
    p = b.parameter("p", 1, value=0.3)
    for k in range(3):
        b.constraint("c", ca.sin(y[k]) * p + y[k] ** 2 * x[1], knot=k)
    b.constraint("only_p", p**2, knot=3)
    b.constraint("free", x[0] * x[1] + ca.exp(x[0]), lb=-1, ub=1)
    b.cost("f", ca.sumsqr(x) + sum(yk**4 for yk in y))
    nlp = b.build()
    d = knot_derivatives(nlp)
    rng = np.random.default_rng(2)
    xv, pv, lam = rng.standard_normal(nlp.nx), rng.standard_normal(1), rng.standard_normal(nlp.ng)
    X, P, g, f = nlp.x, nlp.p, nlp.g, nlp.f
    np.testing.assert_allclose(
        np.array(d["jac_g"](xv, pv)[1]),
        np.array(ca.Function("j", [X, P], [ca.jacobian(g, X)])(xv, pv)),
        atol=1e-14,
    )
    s, lg = ca.SX.sym("s"), ca.SX.sym("l", nlp.ng)
    h = ca.Function("h", [X, P, s, lg], [ca.triu(ca.hessian(s * f + ca.dot(lg, g), X)[0])])
    np.testing.assert_allclose(
        np.array(d["hess_lag"](xv, pv, 0.5, lam)), np.array(h(xv, pv, 0.5, lam)), atol=1e-14
    )


def test_compiled_knot_derivatives_without_a_compiler(tmp_path, monkeypatch):
    """No C compiler: one warning and the SX knot Functions, the same derivatives; a
    compiler that fails: a warning naming it, the SX Functions, nothing half-written left
    in the cache."""
    from cimp.core import compiled

    monkeypatch.setenv("CIMP_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", "no-such-compiler-cimp")
    monkeypatch.setattr(compiled, "_WARNED", False)
    prob, task = _problem("hyl-jump", ["task.params.N=6"])
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        d = knot_derivatives(prob.nlp, compile=True)
    _same_derivatives(prob, task, knot_derivatives(prob.nlp), d)
    assert compiled.entries() == []
    monkeypatch.setenv("CC", "false")  # a compiler that always fails
    other, task = _problem("hyl-jump", ["task.params.N=7"])
    with pytest.warns(RuntimeWarning, match="failed .exit 1.; using the uncompiled"):
        d = knot_derivatives(other.nlp, compile=True)
    _same_derivatives(other, task, knot_derivatives(other.nlp), d)
    assert compiled.entries() == []
    assert not list((tmp_path / "cache" / "nlp").glob(".build-*"))


def test_background_compile_serves_later_builds(tmp_path, monkeypatch):
    """``compile="background"``: this build runs uncompiled while one detached process
    compiles what the cache lacks; a second build meanwhile starts no other compile (the
    pending markers); once it is done, builds load the libraries (hits), and the values
    are those of the SX Functions."""
    from cimp.core import compiled

    monkeypatch.setenv("CIMP_CACHE_DIR", str(tmp_path / "cache"))
    prob, task = _problem("hyl-jump", ["task.params.N=6"])
    n_fns = 3 * len(knot_groups(prob.nlp))
    started = len(compiled.BACKGROUND)
    first = knot_derivatives(prob.nlp, compile="background")
    again, _ = _problem("hyl-jump", ["task.params.N=7"])
    knot_derivatives(again.nlp, compile="background")
    assert len(compiled.BACKGROUND) == started + 1
    proc = compiled.BACKGROUND[-1]
    assert proc.wait(timeout=600) == 0
    assert len(compiled.entries()) == n_fns and compiled.pending() == 0
    assert not list((tmp_path / "cache" / "nlp").glob(".job-*"))
    later, task = _problem("hyl-jump", ["task.params.N=8"])
    before = dict(compiled.STATS)
    loaded = knot_derivatives(later.nlp, compile="background")
    assert compiled.STATS["hits"] - before["hits"] == n_fns
    assert len(compiled.BACKGROUND) == started + 1
    _same_derivatives(later, task, knot_derivatives(later.nlp), loaded, atol=1e-13)
    _same_derivatives(
        prob, _problem("hyl-jump", ["task.params.N=6"])[1], knot_derivatives(prob.nlp), first
    )


def test_a_background_compile_that_cannot_start(tmp_path, monkeypatch):
    """No process can start: a warning, the SX Functions, no marker or job left behind
    (a later run tries again)."""
    import sys

    from cimp.core import compiled

    monkeypatch.setenv("CIMP_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(sys, "executable", str(tmp_path / "no-such-python"))
    prob, task = _problem("hyl-jump", ["task.params.N=6"])
    with pytest.warns(RuntimeWarning, match="cannot start the background compile"):
        d = knot_derivatives(prob.nlp, compile="background")
    _same_derivatives(prob, task, knot_derivatives(prob.nlp), d)
    folder = tmp_path / "cache" / "nlp"
    assert compiled.pending() == 0 and not list(folder.glob(".job-*"))


@pytest.mark.parametrize(
    "flag, env, expect",
    [
        (None, "", "off"),
        (None, "1", "on"),
        (None, "background", "background"),
        (True, "0", "on"),
        (False, "1", "off"),
        ("background", "", "background"),
        ("background", "1", "background"),
        ("background", "0", "off"),
    ],
)
def test_compile_mode(flag, env, expect, monkeypatch):
    """A solver's ``compile`` decides when true or false; ``None`` follows $CIMP_COMPILE;
    ``background`` is a preference that CIMP_COMPILE=0 turns off."""
    from cimp.core import compiled

    monkeypatch.setenv("CIMP_COMPILE", env)
    assert compiled.mode(flag) == expect
    assert compiled.enabled(flag) == (expect == "on")


_LOAD_BROKEN = """
import sys, warnings
import numpy as np
sys.path.insert(0, sys.argv[1])
from test_knots import _problem, _same_derivatives
from cimp.core.knots import knot_derivatives
prob, task = _problem("hyl-jump", ["task.params.N=7"])
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    d = knot_derivatives(prob.nlp, compile=True)
_same_derivatives(prob, task, knot_derivatives(prob.nlp), d, atol=1e-13)
print("|".join(str(w.message) for w in caught))
"""


def test_a_cached_library_that_cannot_be_loaded_gives_the_uncompiled_function(tmp_path):
    """A library in the cache that a process cannot load (here: replaced by garbage, in a
    process that had not loaded it yet) is reported in a warning naming it, and its SX
    Function is used: the same derivatives."""
    import subprocess
    import sys

    env = {**os.environ, "CIMP_CACHE_DIR": str(tmp_path / "cache")}
    script = [sys.executable, "-c", _LOAD_BROKEN, str(Path(__file__).parent)]
    first = subprocess.run(script, env=env, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    libs = sorted((tmp_path / "cache" / "nlp").glob("*.so"))
    assert len(libs) == 3 * len(knot_groups(_problem("hyl-jump", ["task.params.N=7"])[0].nlp))
    (tmp_path / "garbage.so").write_bytes(b"not a shared library")
    os.replace(tmp_path / "garbage.so", libs[0])
    second = subprocess.run(script, env=env, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr
    assert f"cannot load the cached library {libs[0]}" in second.stdout
    assert "cannot load" not in first.stdout
