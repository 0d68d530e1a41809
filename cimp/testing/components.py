"""Conformance checks of dynamics models, contact models, relaxations and solvers.

Each ``check_*`` function exercises one plugin through its public contract only, on
seeded samples or small problems with known solutions, and raises an
``AssertionError`` whose message names the plugin, the property and the offending
block, row or value. On success it returns a dictionary of the measured quantities
(residuals, iterations), so a test can also compare them with stored values.

* :func:`check_dynamics_model` — block layout, initial values, defects and path rows
  (names, sizes, labels, scales), finiteness of the rows and their Jacobians at random
  states, and zero residuals at rest in the robot's standing posture;
* :func:`check_contact_model` — the forces it returns, the round trip
  ``guess`` -> NLP -> ``extract``, feasibility of a standing and of a flying robot, and
  infeasibility of a robot whose contact points are inside the terrain;
* :func:`check_relaxation` — the eps schedule, the shape of the relaxed rows, and the
  relaxed set on a grid: points near complementarity admitted, points far from it
  excluded (or penalized, for a cost-only relaxation);
* :func:`check_solver` — a Rosenbrock problem with a disk constraint and a parameter, a
  tiny complementarity problem (an MPCC), a primal-dual warm start and an infeasible
  problem, all built with :class:`~cimp.core.nlp.NLPBuilder`.
"""

from __future__ import annotations

import json
import math

import casadi as ca
import numpy as np

from cimp.dynamics.numeric import even_stance_forces, external_forces

#: the solution of ``min (1 - x)^2 + 100 (y - x^2)^2  s.t.  x^2 + y^2 <= 1.5``
ROSENBROCK_DISK_SOLUTION = (0.9072339605518595, 0.8227554562949053)


def _name(plugin) -> str:
    return type(plugin).__name__


def _finite_random_q(robot, rng, n: int) -> list[np.ndarray]:
    """``n`` configurations within the position limits (infinite limits become [-1, 1])."""
    import pinocchio as pin

    lim = robot.limits()
    lo, hi = lim["q_lower"].copy(), lim["q_upper"].copy()
    lo[~np.isfinite(lo)] = -1.0
    hi[~np.isfinite(hi)] = 1.0
    out = []
    for _ in range(n):
        u = rng.uniform(size=robot.nq)
        q = pin.neutral(robot.model)
        free = np.isfinite(lim["q_lower"]) | np.isfinite(lim["q_upper"]) | (robot.nq == robot.nv)
        q = np.where(free, lo + u * (hi - lo), q)
        out.append(pin.normalize(robot.model, q))
    return out


def _stance_is_balanced(robot, q, f, *, atol: float) -> bool:
    """Whether the unactuated rows of pinocchio's RNEA at rest vanish under forces ``f``."""
    import pinocchio as pin

    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    fext = external_forces(
        model, data, {frame: f[:, i] for i, frame in enumerate(robot.contact_frames)}
    )
    tau = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv), fext)
    unactuated = np.ones(robot.nv, bool)
    unactuated[robot.actuated_v_indices] = False
    return bool(np.all(np.abs(tau[unactuated]) <= atol * robot.weight))


# -- dynamics models --------------------------------------------------------------------
def check_dynamics_model(
    model, robot, *, n_samples: int = 10, seed: int = 0, atol: float = 1e-9
) -> dict:
    """Check a :class:`~cimp.core.dynamics.DynamicsModel` on ``robot``.

    Properties checked:

    * state blocks: unique names, the first is ``q`` of size ``nq``; control blocks:
      unique names distinct from the states'; every block has ``dim >= 1``, bounds and
      scales broadcastable to ``(dim,)``, ``lb <= ub``, positive scales and ``dim``
      labels when it has labels; :meth:`velocity` gives an ``(nv,)`` expression and
      :meth:`torques` an ``(nu,)`` one or ``None``;
    * :meth:`initial_values` at the nominal posture at rest gives every state block
      (and any control block it gives) with the block's size and finite values;
    * :meth:`defects` and :meth:`path` return named rows whose labels match their size,
      with positive finite scales, depending only on the knot's symbols;
    * at ``n_samples`` seeded random states (``q`` within the limits, the other blocks
      standard normal, random forces and steps) every row and its Jacobian is finite;
    * at rest in the nominal posture with the weight carried evenly by the contact
      frames (``dx = 0``), every defect and path row vanishes to ``atol`` (in its
      scaled units). Skipped, and reported as ``None``, when pinocchio says that even
      split does not hold the nominal posture;
    * :meth:`tangent` of ``q`` is pinocchio's ``difference``; :meth:`configuration`
      returns the ``q`` block.

    Parameters
    ----------
    model : DynamicsModel
        The model to check.
    robot : Robot
        The robot it models.
    n_samples : int
        Number of random states.
    seed : int
        Seed of numpy's generator.
    atol : float
        Largest accepted residual at rest (scaled rows).

    Returns
    -------
    dict
        ``rest_residual`` (float or None), ``rows`` (number of defect and path rows per
        knot), ``blocks`` (state and control block names).

    Raises
    ------
    AssertionError
        Naming the model, the robot and the failed property.
    """
    import pinocchio as pin

    who = f"dynamics model {_name(model)} on robot {robot.name!r}"
    states, controls = model.state_blocks(robot), model.control_blocks(robot)
    s_names, c_names = [b.name for b in states], [b.name for b in controls]
    assert states and s_names[0] == "q", f"{who}: the first state block must be 'q', got {s_names}"
    assert states[0].dim == robot.nq, (
        f"{who}: block 'q' has dim {states[0].dim}, the robot has nq = {robot.nq}"
    )
    for kind, names in (("state", s_names), ("control", c_names)):
        dup = sorted({n for n in names if names.count(n) > 1})
        assert not dup, f"{who}: repeated {kind} block names {dup}"
    both = sorted(set(s_names) & set(c_names))
    assert not both, f"{who}: blocks {both} are both state and control blocks"
    for b in states + controls:
        assert b.dim >= 1, f"{who}: block {b.name!r} has dim {b.dim}"
        try:
            lb, ub, sc = (
                np.broadcast_to(np.asarray(a, float), (b.dim,)) for a in (b.lb, b.ub, b.scale)
            )
        except ValueError as exc:
            raise AssertionError(
                f"{who}: bounds or scale of block {b.name!r} do not fit dim {b.dim}: {exc}"
            ) from None
        bad = np.flatnonzero(lb > ub)
        assert bad.size == 0, f"{who}: block {b.name!r} has lb > ub at entries {bad.tolist()}"
        assert np.all(sc > 0) and np.all(np.isfinite(sc)), (
            f"{who}: block {b.name!r} has non-positive scales {sc}"
        )
        if b.labels is not None:
            assert len(b.labels) == b.dim, (
                f"{who}: block {b.name!r} has {len(b.labels)} labels for dim {b.dim}"
            )

    q0, v0 = robot.nominal_q, np.zeros(robot.nv)
    init = model.initial_values(robot, q0, v0)
    dims = {b.name: b.dim for b in states + controls}
    missing = [n for n in s_names if n not in init]
    assert not missing, f"{who}: initial_values misses state blocks {missing}"
    for name, val in init.items():
        if name in dims:
            val = np.asarray(val, float).reshape(-1)
            assert val.shape == (dims[name],), (
                f"{who}: initial_values[{name!r}] has shape {val.shape}, not ({dims[name]},)"
            )
            assert np.all(np.isfinite(val)), f"{who}: initial_values[{name!r}] is not finite: {val}"

    x = {b.name: ca.SX.sym(b.name, b.dim) for b in states}
    dx = {b.name: ca.SX.sym(f"d_{b.name}", robot.nv if b.name == "q" else b.dim) for b in states}
    u = {b.name: ca.SX.sym(b.name, b.dim) for b in controls}
    dt = ca.SX.sym("dt")
    fsym = {frame: ca.SX.sym(f"f_{frame}", 3) for frame in robot.contact_frames}
    vel = ca.SX(model.velocity(x, u))
    assert vel.shape == (robot.nv, 1), (
        f"{who}: velocity(x, u) has shape {vel.shape}, not ({robot.nv}, 1)"
    )
    tau = model.torques(u)
    assert tau is None or ca.SX(tau).shape == (robot.nu, 1), (
        f"{who}: torques(u) has shape {ca.SX(tau).shape}, not ({robot.nu}, 1) "
        f"(or None for a model without torques)"
    )
    rows, labels = [], []
    for where, items in (
        ("defects", model.defects(robot, x, dx, dt, u, fsym)),
        ("path", model.path(robot, x, u)),
    ):
        names = [d.name for d in items]
        dup = sorted({n for n in names if names.count(n) > 1})
        assert not dup, f"{who}: {where} repeats row names {dup}"
        for d in items:
            assert isinstance(d.name, str) and d.name, f"{who}: a {where} row group has no name"
            expr = ca.vec(ca.SX(d.expr))
            n = expr.shape[0]
            if d.labels is not None:
                assert len(d.labels) == n, (
                    f"{who}: {where} {d.name!r} has {len(d.labels)} labels for {n} rows"
                )
            scale = np.broadcast_to(np.asarray(d.scale, float), (n,))
            assert np.all(scale > 0) and np.all(np.isfinite(scale)), (
                f"{who}: {where} {d.name!r} has scale {d.scale}"
            )
            rows.append(expr / ca.DM(scale))
            labels += [f"{d.name}[{i}]" + (f".{d.labels[i]}" if d.labels else "") for i in range(n)]
    inputs = [*x.values(), *dx.values(), dt, *u.values(), *fsym.values()]
    allrows = ca.vertcat(*rows)
    try:
        fn = ca.Function("rows", inputs, [allrows, ca.jacobian(allrows, ca.vertcat(*inputs))])
    except RuntimeError as exc:
        raise AssertionError(
            f"{who}: the rows depend on symbols other than the knot's: {str(exc).splitlines()[-1]}"
        ) from None

    rng = np.random.default_rng(seed)
    for k, q in enumerate(_finite_random_q(robot, rng, n_samples)):
        args = [q] + [rng.standard_normal(b.dim) for b in states[1:]]
        args += [rng.standard_normal(a.shape[0]) for a in dx.values()] + [
            0.01 + 0.1 * rng.uniform()
        ]
        args += [rng.standard_normal(b.dim) for b in controls]
        args += [robot.weight * rng.standard_normal(3) for _ in robot.contact_frames]
        val, jac = (np.array(a) for a in fn(*args))
        bad = np.flatnonzero(~np.isfinite(val.reshape(-1)))
        assert bad.size == 0, (
            f"{who}: non-finite rows at random sample {k}: {[labels[i] for i in bad[:5]]}"
        )
        assert np.all(np.isfinite(jac)), f"{who}: non-finite Jacobian entries at random sample {k}"

    rest = None
    f_even = even_stance_forces(robot)
    if _stance_is_balanced(robot, q0, f_even, atol=1e-9):
        args = [np.asarray(init[b.name], float) for b in states]
        args += [np.zeros(a.shape[0]) for a in dx.values()] + [0.025]
        args += [np.asarray(init.get(b.name, np.zeros(b.dim)), float) for b in controls]
        args += [f_even[:, i] for i in range(len(robot.contact_frames))]
        val = np.array(fn(*args)[0]).reshape(-1)
        rest = float(np.max(np.abs(val), initial=0.0))
        worst = int(np.argmax(np.abs(val))) if val.size else 0
        assert rest <= atol, (
            f"{who}: at rest in the nominal posture, holding the weight evenly, row "
            f"{labels[worst]} is {val[worst]:.3e} (atol {atol:g})"
        )

    qa, qb = _finite_random_q(robot, rng, 2)
    ours = np.array(ca.evalf(model.tangent(robot, "q", ca.DM(qa), ca.DM(qb)))).reshape(-1)
    ref = pin.difference(robot.model, qa, qb)
    assert np.allclose(ours, ref, atol=1e-9, rtol=0), (
        f"{who}: tangent('q') is not pinocchio's difference"
    )
    assert model.configuration(x) is x["q"] or ca.is_equal(ca.SX(model.configuration(x)), x["q"]), (
        f"{who}: configuration(x) is not the 'q' block"
    )
    return {"rest_residual": rest, "rows": len(labels), "blocks": s_names + c_names}


# -- contact models ---------------------------------------------------------------------
def _contact_nlp(contact, robot, terrain, relaxation, eps: float, n_knots: int):
    from cimp.core.nlp import NLPBuilder
    from cimp.dynamics.symbolic import SymbolicRobot

    sym = SymbolicRobot(robot)
    knots = list(range(n_knots))
    b = NLPBuilder("contact_check")
    q = b.variable("q", robot.nq, knots=knots)
    e = b.parameter("eps", value=eps)
    points = []
    for i in knots:
        P = sym.contact_points(q[:, i])
        points.append({f: P[:, j] for j, f in enumerate(robot.contact_frames)})
    forces = contact.add_to(b, robot, terrain, relaxation, knots, points, e)
    return b, forces, sym


def check_contact_model(
    contact,
    robot,
    terrain,
    *,
    relaxation=None,
    eps: float = 1e-4,
    n_knots: int = 3,
    atol: float = 1e-8,
) -> dict:
    """Check a :class:`~cimp.core.contact.ContactModel` with ``robot`` on ``terrain``.

    The model is posed over ``n_knots`` knots whose configurations are NLP variables,
    with ``relaxation`` (``scholtes`` by default) and an ``eps`` parameter. Properties:

    * :meth:`add_to` returns one dictionary per knot with a world force (3,) for every
      contact frame, depending only on the NLP's variables, and adds named blocks;
    * standing in the nominal posture (base shifted so that the contact points rest on
      the terrain top under them) with the weight carried evenly: :meth:`guess` maps the
      forces onto the model's blocks, the NLP's forces at that point reproduce them,
      :meth:`extract` returns them (both to ``atol`` relative to the weight) with a
      non-empty surface name, and every constraint row holds;
    * 10 cm above that, with zero forces, every constraint row holds (flight);
    * 5 cm below the terrain top, with zero forces, some constraint row is violated
      (the model keeps contact points out of the terrain).

    Parameters
    ----------
    contact : ContactModel
    robot : Robot
    terrain : Terrain
    relaxation : Relaxation, optional
        Defaults to ``scholtes`` with ``eps``.
    eps : float
        Relaxation parameter (body-weight metres).
    n_knots : int
        Knots of the test problem (>= 2, so that no-slip rows exist).
    atol : float
        Tolerance of the round trip (relative to the weight) and of the constraint rows.

    Returns
    -------
    dict
        ``blocks`` (variable blocks added), ``constraints`` (constraint blocks),
        ``stance_violation``, ``flight_violation``, ``penetration_violation``.

    Raises
    ------
    AssertionError
        Naming the model, the terrain and the failed property.
    """
    if relaxation is None:
        from cimp.contacts.relaxations import Scholtes

        relaxation = Scholtes(eps=eps)
    who = f"contact model {_name(contact)} (robot {robot.name!r}, terrain {_name(terrain)})"
    assert n_knots >= 2, f"{who}: n_knots must be >= 2"
    builder, forces, sym = _contact_nlp(contact, robot, terrain, relaxation, eps, n_knots)
    assert isinstance(forces, list) and len(forces) == n_knots, (
        f"{who}: add_to returned {type(forces).__name__} of length "
        f"{len(forces) if hasattr(forces, '__len__') else '?'}"
        f", expected one entry per knot ({n_knots})"
    )
    for i, fk in enumerate(forces):
        missing = [f for f in robot.contact_frames if f not in fk]
        assert not missing, f"{who}: knot {i} has no force for frames {missing}"
        for f in robot.contact_frames:
            assert ca.SX(fk[f]).shape in ((3, 1), (1, 3)), (
                f"{who}: force[{i}][{f!r}] has shape {ca.SX(fk[f]).shape}"
            )
    nlp = builder.build()
    added = [n for n in nlp.var_blocks if n != "q"]
    assert added, f"{who}: add_to added no variable block"
    fstack = ca.vertcat(*[ca.vec(ca.SX(fk[f])) for fk in forces for f in robot.contact_frames])
    try:
        force_fn = ca.Function("forces", [nlp.x, nlp.p], [fstack])
    except RuntimeError as exc:
        raise AssertionError(
            f"{who}: forces depend on symbols that are not NLP variables: "
            f"{str(exc).splitlines()[-1]}"
        ) from None
    g_fn = ca.Function("g", [nlp.x, nlp.p], [nlp.g])
    p = nlp.params({"eps": eps})

    # Standing: the nominal posture, lowered or raised onto the terrain top under the contacts.
    q = robot.nominal_q.copy()
    pts = np.array(sym.contact_points(q))
    tops = [terrain.height(pts[0, j], pts[1, j]) for j in range(pts.shape[1])]
    q[robot.meta.base_height_index] += max(tops) - float(np.min(pts[2]))

    def violation(qk, fworld):
        P = np.array(sym.contact_points(qk))
        positions = {f: np.tile(P[:, j], (n_knots, 1)) for j, f in enumerate(robot.contact_frames)}
        fr = {f: np.tile(fworld[:, j], (n_knots, 1)) for j, f in enumerate(robot.contact_frames)}
        values = contact.guess(nlp, robot, terrain, fr, positions)
        unknown = sorted(set(values) - set(nlp.var_blocks))
        assert not unknown, f"{who}: guess returned values for unknown blocks {unknown}"
        values["q"] = np.tile(qk, (n_knots, 1))
        xk = nlp.pack(values)
        viol = nlp.constraint_violation(np.array(g_fn(xk, p)).reshape(-1))
        return xk, values, positions, viol

    f_even = even_stance_forces(robot)

    def feasible(viol, what):
        """Largest violation, asserting it is within ``atol``."""
        worst = int(np.argmax(viol)) if viol.size else 0
        assert viol.size == 0 or viol[worst] <= atol, (
            f"{who}: {what} violates {nlp.locate_constraint(worst)} by {viol[worst]:.3e}"
        )
        return float(viol.max(initial=0.0))

    xs, _, positions, viol = violation(q, f_even)
    stance = feasible(viol, "standing in the nominal posture with the weight carried evenly")
    got = np.array(force_fn(xs, p)).reshape(n_knots, len(robot.contact_frames), 3)
    err = float(np.max(np.abs(got - f_even.T[None])))
    assert err <= atol * robot.weight, (
        f"{who}: forces of the guessed blocks differ from the standing forces by {err:.3e} N"
    )
    extracted = contact.extract(
        {k: v for k, v in nlp.unpack(xs).items()}, robot, terrain, positions
    )
    for j, f in enumerate(robot.contact_frames):
        assert f in extracted, f"{who}: extract returned no entry for frame {f!r}"
        F, surfaces = extracted[f]
        F = np.asarray(F, float)
        assert F.shape == (n_knots, 3), f"{who}: extract gave forces of shape {F.shape} for {f!r}"
        e = float(np.max(np.abs(F - f_even[:, j])))
        assert e <= atol * robot.weight, (
            f"{who}: extract({f!r}) differs from the standing forces by {e:.3e} N"
        )
        assert len(surfaces) == n_knots and all(surfaces), (
            f"{who}: extract({f!r}) names no carrying surface while standing: {surfaces}"
        )

    zero = np.zeros_like(f_even)
    up = q.copy()
    up[robot.meta.base_height_index] += 0.10
    _, _, _, viol = violation(up, zero)
    flight = feasible(viol, "a robot 10 cm above the terrain with no force")

    down = q.copy()
    down[robot.meta.base_height_index] -= 0.05
    _, _, _, viol = violation(down, zero)
    pen = float(viol.max(initial=0.0))
    assert pen > 1e-3, (
        f"{who}: contact points 5 cm inside the terrain violate no constraint "
        f"(largest violation {pen:.3e}): the model does not keep them out"
    )
    return {
        "blocks": added,
        "constraints": list(nlp.con_blocks),
        "stance_violation": stance,
        "flight_violation": flight,
        "penetration_violation": pen,
    }


# -- relaxations ------------------------------------------------------------------------
def _relaxed_fn(relaxation, which: str):
    a, b, e = ca.SX.sym("a"), ca.SX.sym("b"), ca.SX.sym("eps")
    r = getattr(relaxation, which)(a, b, e)
    who = f"relaxation {_name(relaxation)}.{which}"
    assert len(r.rows) == len(r.lb) == len(r.ub), (
        f"{who}: {len(r.rows)} rows but {len(r.lb)} lower and {len(r.ub)} upper bounds"
    )
    lb, ub = np.array(r.lb, float), np.array(r.ub, float)
    assert np.all(lb <= ub), f"{who}: a row has lb > ub ({lb}, {ub})"
    rows = ca.vertcat(*[ca.SX(x) for x in r.rows]) if r.rows else ca.SX(0, 1)
    try:
        fn = ca.Function(which, [a, b, e], [rows, ca.SX(r.cost)])
    except RuntimeError as exc:
        raise AssertionError(
            f"{who}: rows or cost depend on symbols other than (a, b, eps): "
            f"{str(exc).splitlines()[-1]}"
        ) from None

    def evaluate(av, bv, ev):
        g, c = fn(av, bv, ev)
        g = np.array(g).reshape(-1)
        viol = float(np.max(np.maximum(np.maximum(lb - g, g - ub), 0.0), initial=0.0))
        return viol, float(c), g

    return evaluate, len(r.rows)


def check_relaxation(relaxation, *, eps: float = 1e-4, tol: float = 1e-9) -> dict:
    """Check a :class:`~cimp.core.relaxation.Relaxation`.

    Properties:

    * :meth:`schedule` is a non-empty list of positive finite floats;
    * :meth:`pair` and :meth:`product` return :class:`~cimp.core.relaxation.Relaxed`
      with as many bounds as rows, ``lb <= ub``, rows and cost depending only on
      ``(a, b, eps)``, finite on the test grid;
    * a relaxation that ``constrains`` has rows, and on the grid ``a`` in {0.5, 1, 2}
      (body weights): for the pair some ``b`` in ``[0, 2 eps / a]`` and, symmetrically,
      some ``a`` for each ``b``, is admitted (near complementarity is feasible), while
      ``a b >= 10 eps`` is excluded; for the product (``c`` free) ``c = 0`` is
      admitted and ``|a c| >= 10 eps`` excluded for both signs;
    * a cost-only relaxation (``constrains = False``) costs nothing at exact
      complementarity and more at ``a b = 10 eps`` than at ``a b = eps``.

    Parameters
    ----------
    relaxation : Relaxation
    eps : float
        The relaxation parameter of the test (body-weight metres).
    tol : float
        Feasibility tolerance of a row.

    Returns
    -------
    dict
        ``pair_rows``, ``product_rows`` (rows per condition) and ``schedule``.

    Raises
    ------
    AssertionError
        Naming the relaxation, the condition and the offending point.
    """
    who = f"relaxation {_name(relaxation)}"
    sched = relaxation.schedule()
    assert isinstance(sched, list) and sched, (
        f"{who}: schedule() must be a non-empty list, got {sched!r}"
    )
    assert all(isinstance(e, float) and math.isfinite(e) and e > 0 for e in sched), (
        f"{who}: schedule() must hold positive finite floats, got {sched!r}"
    )
    pair, n_pair = _relaxed_fn(relaxation, "pair")
    product, n_prod = _relaxed_fn(relaxation, "product")
    scales = (0.5, 1.0, 2.0)
    for fn, which in ((pair, "pair"), (product, "product")):
        for av in (0.0, *scales):
            for bv in (-2.0, -0.1, 0.0, 1e-3, 0.1, 2.0):
                if which == "pair" and bv < 0:
                    continue
                viol, cost, g = fn(av, bv, eps)
                assert np.all(np.isfinite(g)) and math.isfinite(cost), (
                    f"{who}.{which}: not finite at a = {av}, b = {bv}, eps = {eps}"
                )
    if relaxation.constrains:
        assert n_pair and n_prod, (
            f"{who}: constrains is true but pair/product add {n_pair}/{n_prod} rows"
        )
        for av in scales:
            grid = np.linspace(0.0, 2 * eps / av, 41)
            for fn, first in (
                (lambda x, y: pair(x, y, eps), True),
                (lambda x, y: pair(y, x, eps), False),
            ):
                ok = [fn(av, bv)[0] <= tol for bv in grid]
                side = (
                    f"a = {av}, b in [0, {2 * eps / av:.2e}]"
                    if first
                    else f"b = {av}, a in [0, {2 * eps / av:.2e}]"
                )
                assert any(ok), (
                    f"{who}.pair: no point near complementarity is admitted at {side} (eps {eps:g})"
                )
                far = 10 * eps / av
                viol = fn(av, far)[0]
                assert viol > tol, (
                    f"{who}.pair: the point with a b = 10 eps ({'a' if first else 'b'} = {av}) "
                    f"is admitted (violation {viol:.2e})"
                )
            viol = product(av, 0.0, eps)[0]
            assert viol <= tol, f"{who}.product: a = {av}, c = 0 is excluded (violation {viol:.2e})"
            for sign in (1.0, -1.0):
                viol = product(av, sign * 10 * eps / av, eps)[0]
                assert viol > tol, f"{who}.product: a = {av}, a c = {sign * 10 * eps:g} is admitted"
    else:
        for av in scales:
            c0 = pair(av, 0.0, eps)[1]
            c1, c10 = pair(av, eps / av, eps)[1], pair(av, 10 * eps / av, eps)[1]
            assert abs(c0) <= tol, (
                f"{who}.pair: cost {c0:.3e} at exact complementarity (a = {av}, b = 0)"
            )
            assert c10 > c1, (
                f"{who}.pair: cost at a b = 10 eps ({c10:.3e}) is not above "
                f"that at a b = eps ({c1:.3e})"
            )
            p0, p10 = product(av, 0.0, eps)[1], product(av, 10 * eps / av, eps)[1]
            assert abs(p0) <= tol and p10 > p0, (
                f"{who}.product: the cost does not penalize a c = 10 eps (a = {av})"
            )
    return {"pair_rows": n_pair, "product_rows": n_prod, "schedule": sched}


# -- solvers ----------------------------------------------------------------------------
def _rosenbrock_disk():
    from cimp.core.nlp import NLPBuilder

    b = NLPBuilder("rosenbrock_disk")
    x = b.variable("xy", 2, lb=-2.0, ub=2.0, init=[-1.0, 1.0], labels=["x", "y"])
    r2 = b.parameter("radius2", value=1.5)
    b.cost("rosenbrock", (1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2)
    b.constraint("disk", x[0] ** 2 + x[1] ** 2 - r2, lb=-np.inf, ub=0.0)
    return b.build()


def _mpcc(eps: float):
    from cimp.core.nlp import NLPBuilder

    b = NLPBuilder("mpcc")
    x = b.variable("ab", 2, lb=0.0, ub=10.0, init=[1.0, 0.5], labels=["a", "b"])
    e = b.parameter("eps", value=eps)
    b.cost("distance", (x[0] - 1.0) ** 2 + (x[1] - 0.5) ** 2)
    b.constraint("complementarity", x[0] * x[1] - e, lb=-np.inf, ub=0.0)
    return b.build()


def _mpcc_solution(eps: float) -> np.ndarray:
    """The minimizer of ``(a - 1)^2 + (b - 0.5)^2`` on ``a b = eps`` near ``(1, 0)``.

    Found by bisection.
    """

    def slope(a):  # derivative of (a - 1)^2 + (eps / a - 0.5)^2
        return 2 * (a - 1) + 2 * (eps / a - 0.5) * (-eps / a**2)

    lo, hi = 0.5, 1.5
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if slope(mid) < 0 else (lo, mid)
    a = 0.5 * (lo + hi)
    return np.array([a, eps / a])


def _infeasible():
    from cimp.core.nlp import NLPBuilder

    b = NLPBuilder("infeasible")
    x = b.variable("x", 2, lb=-5.0, ub=5.0, init=[1.0, 1.0])
    b.cost("square", ca.sumsqr(x))
    b.constraint(
        "impossible",
        ca.vertcat(x[0] + x[1] - 1.0, x[0] + x[1] + 1.0),
        lb=[0.0, -np.inf],
        ub=[np.inf, 0.0],
    )
    return b.build()


def _check_result(who, res, nlp):
    from cimp.core.solver import SolveResult, Status

    assert isinstance(res, SolveResult), (
        f"{who}: solve returned {type(res).__name__}, not SolveResult"
    )
    assert isinstance(res.status, Status), f"{who}: status {res.status!r} is not a cimp Status"
    assert isinstance(res.raw_status, str), f"{who}: raw_status {res.raw_status!r} is not a string"
    for name, n in (("x", nlp.nx), ("lam_x", nlp.nx), ("lam_g", nlp.ng), ("g", nlp.ng)):
        arr = np.asarray(getattr(res, name))
        assert arr.shape == (n,), f"{who}: result.{name} has shape {arr.shape}, expected ({n},)"
    assert isinstance(res.iterations, int) and res.iterations >= 0, (
        f"{who}: iterations {res.iterations!r}"
    )
    assert res.solve_time >= 0 and res.build_time >= 0, (
        f"{who}: negative times {res.solve_time}, {res.build_time}"
    )
    try:
        json.dumps(res.summary())
    except TypeError as exc:
        raise AssertionError(f"{who}: summary() is not JSON-serializable: {exc}") from None


def _kkt(nlp, res, p) -> float:
    """Largest stationarity residual ``|grad f + J^T lam_g + lam_x|`` (casadi's sign convention)."""
    lam_g = ca.SX.sym("lam_g", nlp.ng)
    grad = ca.gradient(nlp.f + ca.dot(lam_g, nlp.g), nlp.x)
    fn = ca.Function("grad_lag", [nlp.x, nlp.p, lam_g], [grad])
    r = np.array(fn(res.x, p, res.lam_g)).reshape(-1) + res.lam_x
    return float(np.max(np.abs(r)))


def check_solver(solver, *, atol: float = 1e-6, check_duals: bool = True) -> dict:
    """Check a :class:`~cimp.core.solver.Solver` on small problems with known solutions.

    Problems (all built with :class:`~cimp.core.nlp.NLPBuilder`):

    1. Rosenbrock ``(1 - x)^2 + 100 (y - x^2)^2`` with the disk ``x^2 + y^2 <= r2``,
       ``r2 = 1.5`` an NLP parameter, from ``(-1, 1)``: status ``SUCCESS`` or
       ``ACCEPTABLE``, the solution :data:`ROSENBROCK_DISK_SOLUTION` to ``atol``, and,
       with ``check_duals``, the Lagrangian's gradient with the returned multipliers
       (casadi's sign convention) below ``1e3 atol``;
    2. the same, warm-started ``PRIMAL_DUAL`` from that solution: the same solution in no
       more iterations than the cold solve;
    3. the complementarity problem ``min (a - 1)^2 + (b - 0.5)^2`` with ``a, b >= 0``,
       ``a b <= eps`` (``eps = 1e-4``, a parameter) from ``(1, 0.5)``: the solution on
       the branch ``b ~ 0`` (computed by bisection) to ``atol``;
    4. an infeasible problem (``x + y >= 1`` and ``x + y <= -1``): the solve returns a
       result (no exception) whose status is not ``SUCCESS``/``ACCEPTABLE``.

    Every result must be a :class:`~cimp.core.solver.SolveResult` with a
    :class:`~cimp.core.solver.Status`, arrays of the NLP's sizes, an iteration count,
    non-negative times and a JSON-serializable summary.

    Parameters
    ----------
    solver : Solver
    atol : float
        Tolerance on the known solutions.
    check_duals : bool
        Whether to check the multipliers through the KKT stationarity residual.

    Returns
    -------
    dict
        Iterations and errors of each problem.

    Raises
    ------
    AssertionError
        Naming the solver, the problem and the failed property.
    """
    from cimp.core.solver import WarmStart

    who = f"solver {_name(solver)}"
    ok, why = type(solver).available()
    assert isinstance(ok, bool) and isinstance(why, str), (
        f"{who}: available() must return (bool, str)"
    )
    assert ok, f"{who}: not available here: {why}"
    out = {}

    nlp = _rosenbrock_disk()
    p = nlp.params()
    res = solver.solve(nlp, x0=nlp.x0, p=p)
    _check_result(f"{who} (rosenbrock_disk)", res, nlp)
    assert res.status.ok, (
        f"{who}: Rosenbrock with a disk constraint ended {res.status.value} ({res.raw_status})"
    )
    err = float(np.max(np.abs(res.x - ROSENBROCK_DISK_SOLUTION)))
    assert err <= atol, (
        f"{who}: Rosenbrock with a disk constraint: x = {res.x.tolist()}, expected "
        f"{list(ROSENBROCK_DISK_SOLUTION)} (error {err:.2e} > {atol:g})"
    )
    out["rosenbrock_iterations"], out["rosenbrock_error"] = res.iterations, err
    if check_duals:
        kkt = _kkt(nlp, res, p)
        assert kkt <= 1e3 * atol, (
            f"{who}: Rosenbrock: the multipliers do not satisfy stationarity "
            f"(|grad L| = {kkt:.2e}); are they in casadi's sign convention?"
        )
        out["rosenbrock_kkt"] = kkt

    warm = solver.solve(
        nlp, x0=res.x, p=p, lam_x0=res.lam_x, lam_g0=res.lam_g, warm=WarmStart.PRIMAL_DUAL
    )
    _check_result(f"{who} (warm rosenbrock_disk)", warm, nlp)
    assert warm.status.ok, (
        f"{who}: the primal-dual warm start from the solution ended {warm.status.value}"
    )
    werr = float(np.max(np.abs(warm.x - ROSENBROCK_DISK_SOLUTION)))
    assert werr <= atol, f"{who}: the warm start moved away from the solution (error {werr:.2e})"
    assert warm.iterations <= res.iterations, (
        f"{who}: a primal-dual warm start from the solution took {warm.iterations} iterations, "
        f"more than the cold solve's {res.iterations}"
    )
    out["warm_iterations"] = warm.iterations

    eps = 1e-4
    mp = _mpcc(eps)
    res = solver.solve(mp, x0=mp.x0, p=mp.params({"eps": eps}))
    _check_result(f"{who} (mpcc)", res, mp)
    assert res.status.ok, (
        f"{who}: the complementarity problem ended {res.status.value} ({res.raw_status})"
    )
    ref = _mpcc_solution(eps)
    err = float(np.max(np.abs(res.x - ref)))
    assert err <= atol, (
        f"{who}: complementarity problem: x = {res.x.tolist()}, expected {ref.tolist()} "
        f"(error {err:.2e})"
    )
    out["mpcc_iterations"], out["mpcc_error"] = res.iterations, err

    bad = _infeasible()
    res = solver.solve(bad, x0=bad.x0, p=bad.params())
    _check_result(f"{who} (infeasible)", res, bad)
    assert not res.status.ok, (
        f"{who}: an infeasible problem ended {res.status.value} ({res.raw_status})"
    )
    out["infeasible_status"] = res.status.value
    return out
