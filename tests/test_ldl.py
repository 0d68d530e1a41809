"""cimp's sparse LDLᵀ behind MA27's interface (cimp.solvers.ldl): the factorization itself
(called as IPOPT calls it), IPOPT with it, its cache and its fallback."""

from __future__ import annotations

import ctypes
import warnings

import numpy as np
import pytest

from cimp.core.config import build
from cimp.core.solver import WarmStart
from cimp.solvers import ldl
from cimp.testing import check_solver

pytestmark = pytest.mark.skipif(
    __import__("cimp.core.compiled", fromlist=["compiler"]).compiler() is None,
    reason="no C compiler: linear_solver ldl falls back to MUMPS (tested below)",
)


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """An empty cache folder and no library remembered by this process."""
    monkeypatch.setenv("CIMP_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(ldl, "_PATH", None)
    monkeypatch.setattr(ldl, "_FAILED", False)
    return tmp_path / "cache"


class MA27:
    """The library's four entry points, called with IPOPT's arguments."""

    def __init__(self, path):
        self.lib = ctypes.CDLL(str(path))
        self.icntl = (ctypes.c_int * 30)()
        self.cntl = (ctypes.c_double * 5)()
        self.lib.ma27id_(self.icntl, self.cntl)

    def factor(self, A: np.ndarray, triangle="lower", duplicate=False):
        """Analyse and factorize the symmetric ``A`` given by one triangle (optionally with
        one entry split into two duplicates, which MA27 sums); return (INFO, state)."""
        n = A.shape[0]
        rows, cols, vals = [], [], []
        for i in range(n):
            for j in range(n):
                keep = i >= j if triangle == "lower" else i <= j
                if keep and (A[i, j] != 0 or i == j):
                    rows.append(i + 1)
                    cols.append(j + 1)
                    vals.append(A[i, j])
        if duplicate:
            vals[0] /= 2
            rows.append(rows[0])
            cols.append(cols[0])
            vals.append(vals[0])
        nz = len(vals)
        Int = ctypes.c_int
        irn, icn = (Int * nz)(*rows), (Int * nz)(*cols)
        liw = 2 * (2 * nz + 3 * n + 1)
        iw, ikeep, iw1 = (Int * liw)(), (Int * (3 * n))(), (Int * (2 * n))()
        nsteps, iflag, info = Int(0), Int(0), (Int * 20)()
        ops = ctypes.c_double(0)
        N, NZ, LIW = Int(n), Int(nz), Int(liw)
        self.lib.ma27ad_(
            ctypes.byref(N),
            ctypes.byref(NZ),
            irn,
            icn,
            iw,
            ctypes.byref(LIW),
            ikeep,
            iw1,
            ctypes.byref(nsteps),
            ctypes.byref(iflag),
            self.icntl,
            self.cntl,
            info,
            ctypes.byref(ops),
        )
        assert info[0] == 0
        la = max(nz, info[4]) * 5
        a = (ctypes.c_double * la)(*vals)
        LA, maxfrt = Int(la), Int(0)
        info = (Int * 20)()
        self.lib.ma27bd_(
            ctypes.byref(N),
            ctypes.byref(NZ),
            irn,
            icn,
            a,
            ctypes.byref(LA),
            iw,
            ctypes.byref(LIW),
            ikeep,
            ctypes.byref(nsteps),
            ctypes.byref(maxfrt),
            iw1,
            self.icntl,
            self.cntl,
            info,
        )
        return list(info), (N, a, LA, iw, LIW, maxfrt, nsteps)

    def solve(self, state, b):
        N, a, LA, iw, LIW, maxfrt, nsteps = state
        n = N.value
        rhs = (ctypes.c_double * n)(*b)
        w = (ctypes.c_double * max(1, maxfrt.value))()
        iw1 = (ctypes.c_int * max(1, nsteps.value))()
        info = (ctypes.c_int * 20)()
        self.lib.ma27cd_(
            ctypes.byref(N),
            a,
            ctypes.byref(LA),
            iw,
            ctypes.byref(LIW),
            w,
            ctypes.byref(maxfrt),
            rhs,
            iw1,
            ctypes.byref(nsteps),
            self.icntl,
            info,
        )
        assert info[0] == 0
        return np.array(rhs[:])


def _kkt(rng, n=12, m=5):
    """A random sparse KKT matrix [[H, J'], [J, 0]] with H positive definite on J's null
    space, its constraint rows interleaved with the variables (zero diagonals in between)."""
    H = np.diag(rng.uniform(0.5, 2.0, n))
    for _ in range(n):
        i, j = rng.integers(0, n, 2)
        if i != j:
            H[i, j] = H[j, i] = rng.uniform(-0.2, 0.2)
    H[0, 0] = -0.3  # indefinite H, still fine on the null space of J below
    J = np.zeros((m, n))
    for r in range(m):
        cols = rng.choice(n, 3, replace=False)
        J[r, cols] = rng.uniform(-1, 1, 3)
    J[0, 0] = 3.0
    K = np.block([[H, J.T], [J, np.zeros((m, m))]])
    order = rng.permutation(n + m)
    return K[np.ix_(order, order)], m


@pytest.mark.parametrize("triangle, duplicate", [("lower", False), ("upper", True)])
def test_the_factorization_solves_kkt_systems_and_counts_their_inertia(fresh, triangle, duplicate):
    ma27 = MA27(ldl.library())
    rng = np.random.default_rng(3)
    for _ in range(5):
        K, m = _kkt(rng)
        info, state = ma27.factor(K, triangle, duplicate)
        assert info[0] == 0
        eig = np.linalg.eigvalsh(K)
        assert info[14] == int(np.sum(eig < 0)) == m  # INFO(15): negative eigenvalues
        b = rng.standard_normal(K.shape[0])
        x = ma27.solve(state, b)
        np.testing.assert_allclose(K @ x, b, atol=1e-9)
        np.testing.assert_allclose(x, np.linalg.solve(K, b), atol=1e-8)


def _orderings(ma27):
    computed, reused = ctypes.c_longlong(0), ctypes.c_longlong(0)
    ma27.lib.cimp_ldl_orderings(ctypes.byref(computed), ctypes.byref(reused))
    return computed.value, reused.value


def test_an_analysis_of_a_known_pattern_reuses_its_ordering(fresh):
    """IPOPT analyses afresh at every solve: the ordering of a pattern (and its nonzero
    diagonal) seen before is reused, with the same solution; another pattern, or the same
    pattern with another zero diagonal, is ordered anew."""
    ma27 = MA27(ldl.library())
    rng = np.random.default_rng(5)
    K, _ = _kkt(rng)
    b = rng.standard_normal(K.shape[0])
    c0, r0 = _orderings(ma27)
    x1 = ma27.solve(ma27.factor(K)[1], b)
    x2 = ma27.solve(ma27.factor(K)[1], b)
    assert _orderings(ma27) == (c0 + 1, r0 + 1)
    np.testing.assert_array_equal(x1, x2)  # the same ordering: the same arithmetic
    x3 = ma27.solve(ma27.factor(1.5 * K)[1], 1.5 * b)  # the same pattern, other values
    assert _orderings(ma27) == (c0 + 1, r0 + 2)
    np.testing.assert_allclose(x3, x1, rtol=1e-10, atol=1e-12)
    K2, _ = _kkt(np.random.default_rng(6))
    ma27.factor(K2)
    assert _orderings(ma27) == (c0 + 2, r0 + 2)
    K3 = K.copy()
    i = int(np.flatnonzero(np.diag(K) != 0)[0])
    K3[i, i] = 0.0  # a structural diagonal entry, now zero: another eligibility
    ma27.factor(K3)
    assert _orderings(ma27) == (c0 + 3, r0 + 2)


def test_a_singular_matrix_is_reported_as_such(fresh):
    """IFLAG = 3 and the rank: IPOPT then regularizes the matrix, as with MUMPS."""
    ma27 = MA27(ldl.library())
    K = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, -1.0]])  # rank 2
    info, _ = ma27.factor(K)
    assert info[0] == 3 and info[1] == 2


def test_the_library_is_compiled_once_into_the_cache(fresh, monkeypatch):
    path = ldl.library()
    assert path.is_file() and path.parent == fresh / "ldl"
    assert ldl.entries() == [{"path": str(path), "size": path.stat().st_size}]
    # another process (nothing remembered) finds the cached library and compiles nothing
    monkeypatch.setattr(ldl, "_PATH", None)
    monkeypatch.setattr(ldl, "_compile", lambda p: pytest.fail("compiled again"))
    assert ldl.library() == path
    from cimp.cache import info

    assert info()["ldl"] == ldl.entries()  # `cimp cache info` lists it, `clear` removes it
    assert ldl.clear() == 1 and not path.exists()


def test_a_damaged_cached_library_is_compiled_again(fresh, monkeypatch):
    import os

    path = ldl.library()
    # a damaged file (a disk fault, a hand edit) put in place as a new file: overwriting
    # the loaded library in place would take this process down with SIGBUS
    damaged = path.with_name("damaged")
    damaged.write_bytes(b"not a shared library")
    os.replace(damaged, path)
    monkeypatch.setattr(ldl, "_PATH", None)  # another process
    assert ldl.library() == path
    assert path.read_bytes()[:4] == b"\x7fELF"  # compiled again, not the damaged bytes


def test_an_unwritable_cache_falls_back_to_mumps(monkeypatch, tmp_path):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    monkeypatch.setenv("CIMP_CACHE_DIR", str(blocker))  # the ldl/ folder cannot be made
    monkeypatch.setattr(ldl, "_PATH", None)
    monkeypatch.setattr(ldl, "_FAILED", False)
    with pytest.warns(RuntimeWarning, match="IPOPT uses MUMPS"):
        assert ldl.ipopt_options() == {}


def test_without_a_compiler_ipopt_uses_mumps_with_one_warning(fresh, monkeypatch):
    import cimp.core.compiled as compiled

    monkeypatch.setattr(compiled, "compiler", lambda: None)
    with pytest.warns(RuntimeWarning, match="IPOPT uses MUMPS"):
        assert ldl.ipopt_options() == {}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert ldl.ipopt_options() == {}  # warned once
    solver = build("solvers", {"kind": "ipopt", "params": {"linear_solver": "ldl"}}, "s")
    opts = solver.ipopt_options(WarmStart.COLD)
    assert opts["linear_solver"] == "mumps" and "hsllib" not in opts


def test_a_failing_compile_falls_back_to_mumps(fresh, monkeypatch):
    monkeypatch.setenv("CC", "false")  # a "compiler" that always fails
    with pytest.warns(RuntimeWarning, match="cannot compile"):
        assert ldl.library() is None
    assert not (fresh / "ldl").exists() or not list((fresh / "ldl").iterdir())


def test_ipopt_with_ldl_passes_the_solver_suite(fresh):
    out = check_solver(build("solvers", {"kind": "ipopt", "params": {"linear_solver": "ldl"}}, "s"))
    assert out["rosenbrock_error"] < 1e-6 and out["mpcc_error"] < 1e-6
    assert out["warm_iterations"] <= out["rosenbrock_iterations"]


def test_ldl_needs_no_unsafe_flag_and_other_libraries_still_do():
    from cimp.core.errors import ConfigError

    build("solvers", {"kind": "ipopt", "params": {"linear_solver": "ldl"}}, "s")
    with pytest.raises(ConfigError, match="loads a shared library"):
        build("solvers", {"kind": "ipopt", "params": {"linear_solver": "ma27"}}, "s")
    with pytest.raises(ConfigError):
        build("solvers", {"kind": "ipopt", "params": {"options": {"hsllib": "/tmp/x.so"}}}, "s")


def _with_ldl(preset, sets=()):
    from conftest import run_preset

    spec = "{kind: ipopt, params: {linear_solver: ldl}}"
    a = run_preset(preset, list(sets))
    b = run_preset(preset, [*sets, f"recipe.params.solver={spec}"])
    assert a.ok and b.ok and a.summary["check"]["passed"] and b.summary["check"]["passed"]
    return a.summary, b.summary


def test_the_jump_with_ldl_is_the_jump_with_mumps(fresh):
    """The same optimum, whichever linear solver IPOPT factorizes with."""
    a, b = _with_ldl("hyl-jump", ["task.params.N=30"])
    assert b["cost"] == pytest.approx(a["cost"], rel=1e-6)
    assert b["metrics"]["apex_trunk_height"] == pytest.approx(
        a["metrics"]["apex_trunk_height"], abs=1e-6
    )


def test_the_step_jump_with_ldl_discovers_the_step_top(fresh):
    """The discovery recipe's MPCCs have several local optima and the two factorizations'
    rounding takes IPOPT down different paths (measured: cost 0.3657 with ldl, 0.3676 with
    MUMPS): both end on the step top, pass the check, at costs within 2 %."""
    a, b = _with_ldl("hyl-step10")
    assert a["final_foothold"]["surface"] == b["final_foothold"]["surface"] == "box0.top"
    assert b["cost"] == pytest.approx(a["cost"], rel=0.02)


def test_two_processes_compiling_at_once_both_get_the_whole_library(fresh):
    """The compile goes to a temporary file that replaces the library atomically: two
    processes starting on an empty cache at the same moment both load a whole library."""
    import os
    import subprocess
    import sys

    code = (
        "from cimp.solvers import ldl; import ctypes; p = ldl.library(); "
        "ctypes.CDLL(str(p)).ma27id_; print(p)"
    )
    env = {**os.environ, "CIMP_CACHE_DIR": str(fresh)}
    procs = [
        subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    paths = {p.communicate()[0].strip() for p in procs}
    assert all(p.returncode == 0 for p in procs)
    assert len(paths) == 1 and ldl.entries()[0]["path"] in paths
    assert not [p for p in (fresh / "ldl").iterdir() if p.name.startswith(".build-")]


def test_two_threads_solving_at_once_get_the_plans_of_one(fresh):
    """Each IPOPT solve owns its analysis (the table of analyses is locked), so two planners
    solving in two threads at once find the plan one planner finds alone."""
    import threading

    from cimp.planner import Planner

    sets = ["task.params.N=20", "recipe.params.solver={kind: ipopt, params: {linear_solver: ldl}}"]
    alone = Planner("hyl-jump", overrides=sets).plan(goal_height=0.84).metrics["cost"]
    planners = [Planner("hyl-jump", overrides=sets) for _ in range(2)]
    costs, errors = [], []

    def work(planner):
        try:
            for _ in range(3):
                planner.forget()
                costs.append(planner.plan(goal_height=0.84).metrics["cost"])
        except Exception as exc:  # reported below, with the thread's error
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(p,)) for p in planners]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(costs) == 6
    assert costs == pytest.approx([alone] * 6, rel=1e-9)


#: a standing posture held with no torque cost and a tight eps: a nearly singular KKT
#: matrix, on which IPOPT with the unpivoted LDLᵀ fails where MUMPS converges
STANDING = [
    "task.params.goal_height=0.5827148544304133",
    "task.params.N=10",
    "task.params.torque_weight=0.0",
    "recipe.params.eps=1.0e-8",
]


def test_a_failed_solve_with_ldl_names_mumps_in_its_hint(fresh):
    from conftest import run_preset

    spec = "recipe.params.solver={kind: ipopt, params: {linear_solver: %s}}"
    with_ldl = run_preset("hyl-jump", [*STANDING, spec % "ldl"])
    assert not with_ldl.ok and with_ldl.summary["result"] == "solve_failed"
    hint = with_ldl.summary["diagnosis"]["hint"]
    assert "cimp's LDLᵀ (linear_solver: ldl), which does not pivot" in hint
    assert "linear_solver: mumps" in with_ldl.error
    with_mumps = run_preset("hyl-jump", [*STANDING, spec % "mumps"])
    assert with_mumps.ok  # the same problem converges with MUMPS

    from cimp.core.solver import Status

    class Result:  # what the hint reads of a failed solve: its status
        def __init__(self, status):
            self.status = status

    def hint(params, status=Status.INFEASIBLE):
        return build("solvers", {"kind": "ipopt", "params": params}, "s").failure_hint(
            Result(status)
        )

    assert "does not pivot" in hint({"linear_solver": "ldl"})
    assert "does not pivot" in hint({"linear_solver": "ldl"}, Status.ERROR)
    assert hint({"linear_solver": "ldl"}, Status.MAX_ITER) is None  # the cap, not the LDLᵀ
    assert hint({"linear_solver": "mumps"}) is None
    # an options entry that puts MUMPS back: IPOPT did not factorize with the LDLᵀ
    assert hint({"linear_solver": "ldl", "options": {"linear_solver": "mumps"}}) is None
