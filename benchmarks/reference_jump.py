"""The HyL jump NLP written directly in casadi, without cimp: the overhead reference.

The same problem as the ``hyl-jump`` preset (full dynamics, backward Euler, Scholtes
complementarity with eps = 1e-4 body-weight metres, the jump task's cost), with the same
variables, scaling, rows and bounds in the same order, but built here from the URDF's
numbers (read by pinocchio) with a hand-written Lagrangian model: ``M(q) = d^2 T / dv^2``,
``c(q, v) = d(M v)/dq v - dT/dq + dV/dq``, the foot force entering through ``J^T f``.
``cimp bench speed`` solves it with IPOPT in the same run as cimp's own NLP.

    PYTHONPATH=. python benchmarks/reference_jump.py --N 50
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import casadi as ca
import numpy as np

URDF = Path(__file__).resolve().parents[1] / "cimp" / "robots" / "hyl" / "hyl.urdf"
G = 9.81


def _model():
    import pinocchio as pin

    return pin.buildModelFromUrdf(str(URDF))


def _kinematics(model, q):
    """World rotation and position of every joint frame, CoM positions, foot and trunk."""
    R, p = [ca.SX.eye(3)], [ca.SX.zeros(3)]
    for i in range(1, model.njoints):
        M = model.jointPlacements[i]
        parent = model.parents[i]
        Rp = R[parent] @ ca.DM(M.rotation)
        pp = p[parent] + R[parent] @ ca.DM(M.translation)
        qi = q[model.joints[i].idx_q]
        kind = model.joints[i].shortname()
        if kind == "JointModelPZ":
            pp = pp + Rp @ ca.vertcat(0, 0, qi)
        elif kind == "JointModelRZ":
            c, s = ca.cos(qi), ca.sin(qi)
            Rp = Rp @ ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))
        else:
            raise ValueError(f"joint kind {kind} is not handled by the reference")
        R.append(Rp)
        p.append(pp)

    def frame(name):
        f = model.frames[model.getFrameId(name)]
        return p[f.parentJoint] + R[f.parentJoint] @ ca.DM(f.placement.translation)

    return R, p, frame


def dynamics_functions(model):
    """``inverse(q, v, a, f) -> tau`` (nv) and ``foot(q)``, ``trunk_z(q)`` as casadi Functions."""
    nq = model.nq
    q, v, a = ca.SX.sym("q", nq), ca.SX.sym("v", nq), ca.SX.sym("a", nq)
    f = ca.SX.sym("f", 3)
    R, p, frame = _kinematics(model, q)
    T, V = 0, 0
    for i in range(1, model.njoints):
        inertia = model.inertias[i]
        com = p[i] + R[i] @ ca.DM(inertia.lever)
        vc = ca.jtimes(com, q, v)
        # angular velocity in the body frame: vee(R^T dR/dt)
        dR = ca.reshape(ca.jtimes(ca.vec(R[i]), q, v), 3, 3)
        W = R[i].T @ dR
        w = ca.vertcat(W[2, 1], W[0, 2], W[1, 0])
        T += 0.5 * inertia.mass * ca.dot(vc, vc) + 0.5 * ca.dot(w, ca.DM(inertia.inertia) @ w)
        V += inertia.mass * G * com[2]
    Mass = ca.hessian(T, v)[0]
    c = ca.jtimes(Mass @ v, q, v) - ca.gradient(T, q) + ca.gradient(V, q)
    foot = frame("foot")
    J = ca.jacobian(foot, q)
    tau = Mass @ a + c - J.T @ f
    inverse = ca.Function("inverse", [q, v, a, f], [tau])
    return (
        inverse,
        ca.Function("foot", [q], [foot]),
        ca.Function("trunk_z", [q], [frame("trunk")[2]]),
    )


def build(N=50, h=0.025, goal=0.85, eps=1.0e-4):
    """``(nlp, args)``: the casadi NLP dict ``{x, p, f, g}`` and the solve arguments (the
    standing guess, bounds, parameters ``(eps, goal)``)."""
    model = _model()
    inverse, foot, trunk_z = dynamics_functions(model)
    nq = model.nq
    mass = sum(model.inertias[i].mass for i in range(1, model.njoints))
    mg = mass * G
    mu, fmax, tscale = 0.8, 4.0, 100.0
    Q, Rw, Vw, QT = 100.0, 1.0e-4, 1.0e-3, 0.1
    q_nom = np.array([0.0, 0.6, -1.5])
    q_nom[0] = -float(foot(q_nom)[2])  # the foot on the ground
    K = N + 1
    q = ca.SX.sym("q", nq, K)
    v = ca.SX.sym("v", nq, K)
    tau_s = ca.SX.sym("tau", 2, K)
    lam = ca.SX.sym("force", 2, K)  # normal, tangential (body weights)
    tau = tscale * tau_s
    P = ca.SX.sym("p", 2)
    p_eps, p_goal = P[0], P[1]
    S = ca.DM([[0, 0], [1, 0], [0, 1]])
    gap, comp, slip, fric, kin, dyn, rest = [], [], [], [], [], [], []
    feet = [foot(q[:, k]) for k in range(K)]
    for k in range(K):
        ln, lt = lam[0, k], lam[1, k]
        gap.append(feet[k][2])
        comp.append(ln * feet[k][2] - p_eps)
        if k > 0:
            dx = feet[k][0] - feet[k - 1][0]
            slip.append(ca.vertcat(ln * dx - p_eps, ln * dx + p_eps))
        fric.append(ca.vertcat(mu * ln - lt, mu * ln + lt))
    for k in range(K):
        dq = q[:, k] - q[:, k - 1] if k > 0 else ca.SX.zeros(nq)
        dv = v[:, k] - v[:, k - 1] if k > 0 else ca.SX.zeros(nq)
        fk = mg * ca.vertcat(lam[1, k], 0, lam[0, k])
        kin.append(dq - h * v[:, k])
        dyn.append((inverse(q[:, k], v[:, k], dv / h, fk) - S @ tau[:, k]) / mg)
    for k in (N - 1, N):
        rest.append(v[:, k])
    cost = 0
    for k in range(1, K):
        cost += h * Q * (trunk_z(q[:, k]) - p_goal) ** 2
        cost += h * Vw * ca.sumsqr(v[1:, k])
        cost += h * Rw * ca.sumsqr(tau[:, k])
    cost += QT * ca.sumsqr(q[1:, N] - q_nom[1:])
    g = ca.vertcat(*gap, *comp, *fric, *slip, *kin, *dyn, *rest)
    ninf = -np.inf
    lbg = np.concatenate(
        [
            np.zeros(K),
            np.full(K, ninf),
            np.zeros(2 * K),
            np.tile([ninf, 0.0], N),
            np.zeros(nq * K * 2),
            np.zeros(2 * nq),
        ]
    )
    ubg = np.concatenate(
        [
            np.full(K, np.inf),
            np.zeros(K),
            np.full(2 * K, np.inf),
            np.tile([0.0, np.inf], N),
            np.zeros(nq * K * 2),
            np.zeros(2 * nq),
        ]
    )
    x = ca.vertcat(ca.vec(q), ca.vec(v), ca.vec(tau_s), ca.vec(lam))
    qlo, qhi = model.lowerPositionLimit, model.upperPositionLimit
    vmax = np.array([np.inf, 12.0, 12.0])
    lbx = np.concatenate(
        [np.tile(qlo, K), np.tile(-vmax, K), np.full(2 * K, -150.0 / tscale), np.tile([0, ninf], K)]
    )
    ubx = np.concatenate(
        [
            np.tile(qhi, K),
            np.tile(vmax, K),
            np.full(2 * K, 150.0 / tscale),
            np.tile([fmax, np.inf], K),
        ]
    )
    for blk, val in ((0, q_nom), (nq * K, np.zeros(nq))):
        lbx[blk : blk + nq] = ubx[blk : blk + nq] = val
    tau_static = np.array(inverse(q_nom, np.zeros(nq), np.zeros(nq), [0, 0, mg])).reshape(-1)[1:]
    x0 = np.concatenate(
        [np.tile(q_nom, K), np.zeros(nq * K), np.tile(tau_static / tscale, K), np.tile([1.0, 0], K)]
    )
    nlp = {"x": x, "p": P, "f": cost, "g": g}
    args = {"x0": x0, "p": [eps, goal], "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
    return nlp, args


#: IPOPT options of cimp's ``ipopt`` solver (cold)
IPOPT = {
    "max_iter": 1000,
    "tol": 1.0e-8,
    "constr_viol_tol": 1.0e-9,
    "acceptable_tol": 1.0e-6,
    "acceptable_constr_viol_tol": 1.0e-8,
    "linear_solver": "mumps",
    "print_level": 0,
    "sb": "yes",
}


def solver(nlp):
    """The IPOPT nlpsol of the reference NLP with cimp's cold options."""
    return ca.nlpsol("reference_jump", "ipopt", nlp, {"ipopt": IPOPT, "print_time": False})


def main(argv=None) -> None:
    """Build, solve and print the reference's time, iterations and cost."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    nlp, args = build(a.N)
    S = solver(nlp)
    print(f"build {time.perf_counter() - t0:.2f} s")
    for _ in range(a.repeats):
        t = time.perf_counter()
        sol = S(**args)
        st = S.stats()
        print(
            f"{st['return_status']}: {st['iter_count']} it, {time.perf_counter() - t:.3f} s, "
            f"cost {float(sol['f']):.8g}"
        )


if __name__ == "__main__":
    main()
