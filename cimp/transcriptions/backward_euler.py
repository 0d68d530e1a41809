"""Backward Euler with a fixed step, as in the paper (eq. 5-9 and 11-13).

Knots ``k = 0..N`` at ``t = k h``. Every state, control and contact block has one row
per knot. Knot 0 is the task's initial state, fixed by *parameterized bounds*: the
parameter block ``initial.<state block>`` (e.g. ``initial.q``, ``initial.v``) sets the
knot-0 row of that block at every solve, so another initial state needs no rebuild.
Knot 0 is by default in equilibrium: its dynamics rows use a zero state difference, as
if the robot had been at rest before (a task starting in mid-air, e.g. a drop, has no
dynamics rows at knot 0). Knot-0 rows of the fixed initial state alone (e.g. ``h v[0] =
0`` at rest, the gap of a foot standing on the ground) are left out of the NLP and checked
on the initial state (:meth:`~cimp.core.nlp.NLPBuilder.take_constant_rows`).
For ``k >= 1`` the model's implicit dynamics is evaluated at the end of the interval
with ``dx = x[k] - x[k-1]`` (the manifold difference for ``q``), e.g. for the full model
``q[k-1] - q[k] + h v[k] = 0`` and ``M(q[k]) (v[k] - v[k-1]) + h (c(q[k], v[k]) -
sum J_j^T f_j[k] - S^T tau[k]) = 0``, written through one RNEA pass per knot.
"""

from __future__ import annotations

import time
from typing import Literal

import casadi as ca
import numpy as np
from pydantic import Field

from cimp.core import registry
from cimp.core.component import NonNegative
from cimp.core.nlp import NLPBuilder
from cimp.core.plan import Plan
from cimp.core.task import Knot
from cimp.core.transcription import Problem, Transcription

#: prefix of the parameter blocks holding the initial state (``initial.q``, ``initial.v``)
INITIAL = "initial."
#: how far (scaled row units) an initial state may violate a knot-0 row left out of the NLP
INITIAL_TOL = 1.0e-6


class BackwardEuler(Transcription):
    """The paper's transcription. See the module docstring.

    ``layout: stagewise`` emits the same NLP in the form a Riccati-based solver (fatrop)
    needs: stage ``k < N`` has the states ``x_k`` of knot ``k`` and as controls ``u_k`` a
    copy ``next.s_k`` of every state block of knot ``k + 1`` with that knot's other
    variables (stage 0 also holds knot 0's); its rows are the links ``s_{k+1} - next.s_k =
    0`` (an identity on ``x_{k+1}``), then every row of knot ``k + 1`` (stage 0: of knots 0
    and 1), reading ``s_{k+1}`` through ``next.s_k``, as does the cost. Stage ``N`` holds
    ``x_N`` only. The copies are exact (the links hold at any feasible point), so the
    plans are those of the block layout; :attr:`~cimp.core.nlp.NLP.stages` records the
    structure.
    """

    class Config(Transcription.Config):
        layout: Literal["blocks", "stagewise"] = "blocks"
        """``blocks``: one block per variable kind (the paper's NLP); ``stagewise``: the
        same NLP with a stage structure (per knot: states, then controls) for fatrop."""
        clearance_samples: int = Field(default=0, ge=0, le=8)
        """With ``n >= 1``, the path of every contact point between two knots stays out of
        the terrain's solids (boxes) too: the polyline through the two knots' points and
        ``n`` interior samples at ``s = j / (n + 1)`` of the interval on the plan's
        interpolation (the cubic Hermite through the knots' ``q`` and ``v``,
        :meth:`BackwardEulerProblem.between`), each of its ``n + 1`` segments separated
        from each solid by a plane (:meth:`~cimp.core.contact.ContactModel.add_clearance`).
        0 (default): clearance at the knots only."""
        clearance_margin: NonNegative = 0.0
        """With ``clearance_samples >= 1``: the distance (m) the path between knots keeps
        from every box face but the top (on which a foot may land), a margin for the
        tracking error of an executed plan at a box's front corner."""

    #: the Problem class this transcription builds
    problem_class: type = None  # set below (the class is defined after this one)

    def transcribe(self, robot, task, terrain, dynamics, contact, relaxation):
        return self.problem_class(
            robot,
            task,
            terrain,
            dynamics,
            contact,
            relaxation,
            layout=self.config.layout,
            clearance_samples=self.config.clearance_samples,
            clearance_margin=self.config.clearance_margin,
        )


class BackwardEulerProblem(Problem):
    """One phase transcribed with backward Euler; built in the constructor.

    Besides the :class:`~cimp.core.transcription.Problem` attributes it holds ``sym``
    (the dynamics model's data: the robot's casadi Functions) and ``contact_data`` (the
    contact model's numeric evaluators).

    Subclasses change where the dynamics rows are evaluated (:meth:`interval_rows`) and
    what the plan says about it (:attr:`transcription`, :attr:`interpolation`).
    """

    #: the ``transcription`` a plan of this problem states (its registered name)
    transcription = "backward_euler"
    #: the ``interpolation`` a plan of this problem states (:mod:`cimp.core.interpolate`)
    interpolation = "hermite"

    def __init__(
        self,
        robot,
        task,
        terrain,
        dynamics,
        contact,
        relaxation,
        *,
        layout="blocks",
        clearance_samples=0,
        clearance_margin=0.0,
    ):
        t0 = time.perf_counter()
        self.layout = layout
        self.dynamics, self.contact, self.relaxation = dynamics, contact, relaxation
        N, h = task.N, task.h
        self.sym = sym = dynamics.create_data(robot)
        self.contact_data = contact.create_data(robot, terrain)
        knots = list(range(N + 1))
        b = NLPBuilder(f"{registry.kind_name('dynamics', type(dynamics))}/{self.transcription}")
        q0, v0 = task.start_state(robot)
        self.q0, self.v0 = q0, v0
        init = dynamics.initial_values(robot, q0, v0)
        self.state_names = [s.name for s in dynamics.state_blocks(robot)]
        x, u = {}, {}
        for spec in dynamics.state_blocks(robot):
            lb = np.tile(np.broadcast_to(spec.lb, (spec.dim,)), (N + 1, 1)).astype(float)
            ub = np.tile(np.broadcast_to(spec.ub, (spec.dim,)), (N + 1, 1)).astype(float)
            lb[0] = ub[0] = init[spec.name]
            x[spec.name] = b.variable(
                spec.name,
                spec.dim,
                knots=knots,
                lb=lb,
                ub=ub,
                init=np.tile(init[spec.name], (N + 1, 1)),
                scale=spec.scale,
                labels=spec.labels,
            )
        for spec in dynamics.control_blocks(robot):
            u[spec.name] = b.variable(
                spec.name,
                spec.dim,
                knots=knots,
                lb=spec.lb,
                ub=spec.ub,
                init=np.tile(init.get(spec.name, 0.0), (N + 1, 1)),
                scale=spec.scale,
                labels=spec.labels,
            )
        eps = b.parameter("eps")
        params = {name: b.parameter(name) for name in task.parameters()}
        # The initial state is data: one parameter block per state block, fixing that
        # block's knot-0 row (a parameterized bound; the stored bounds hold the default).
        for spec in dynamics.state_blocks(robot):
            b.parameter(INITIAL + spec.name, spec.dim)
            b.fix(spec.name, 0, INITIAL + spec.name)

        col = lambda blocks, k: {n: v[:, k] for n, v in blocks.items()}
        points = []
        for k in knots:
            P = sym.contact_points(dynamics.configuration(col(x, k)))
            points.append({f: P[:, i] for i, f in enumerate(robot.contact_frames)})
        forces = contact.add_to(b, robot, terrain, relaxation, knots, points, eps, fixed=(0,))
        if clearance_samples:
            self._add_clearance(
                b, robot, contact, terrain, x, u, N, h, clearance_samples, clearance_margin
            )

        task_knots = []
        for k in knots:
            xk, uk = col(x, k), col(u, k)
            if k == 0 and task.initial_equilibrium:
                # at rest before t = 0: a zero state difference at knot 0
                dx = {n: dynamics.tangent(robot, n, xk[n], xk[n]) for n in self.state_names}
                rows = dynamics.defects(robot, xk, dx, h, uk, forces[k])
            elif k > 0:
                rows = self.interval_rows(robot, col(x, k - 1), col(u, k - 1), xk, uk, forces[k], h)
            else:
                rows = []
            for d in rows:
                b.constraint(d.name, d.expr, knot=k, scale=d.scale, labels=d.labels, hint=d.hint)
            for d in dynamics.path(robot, xk, uk):
                b.constraint(d.name, d.expr, knot=k, scale=d.scale, labels=d.labels, hint=d.hint)
            task_knots.append(
                Knot(
                    k,
                    dynamics.configuration(xk),
                    dynamics.velocity(xk, uk),
                    dynamics.torques(uk),
                    forces[k],
                )
            )
        task.add_to(b, robot, sym, task_knots, params)
        # Knot-0 rows of the fixed initial state alone are constants: left out of the NLP,
        # checked on every initial state by params() (NLPBuilder.take_constant_rows).
        #: the blocks of the knot-0 rows left out of the NLP, in order
        self.initial_rows = b.take_constant_rows(0)
        if layout == "stagewise":
            nlp = _stagewise(b, dynamics.state_blocks(robot), N)
        else:
            nlp = b.build()
        nlp.build_time = time.perf_counter() - t0
        super().__init__(
            robot=robot,
            task=task,
            terrain=terrain,
            nlp=nlp,
            N=N,
            h=h,
            transcribe_time=nlp.build_time,
        )

    # -- the scheme ------------------------------------------------------------------
    def interval_rows(self, robot, x_prev, u_prev, x, u, forces, h):
        """The dynamics rows of the interval ``(t[k-1], t[k]]`` (knot ``k``): backward Euler
        evaluates the model at its end, ``x = x[k]``, with ``dx = x[k] - x[k-1]``."""
        dyn = self.dynamics
        dx = {n: dyn.tangent(robot, n, x_prev[n], x[n]) for n in self.state_names}
        return dyn.defects(robot, x, dx, h, u, forces)

    def between(self, q_prev, v_prev, q, v, h, s):
        """The configuration at fraction ``s`` (0..1) of an interval on the plan's
        interpolation: the cubic Hermite through ``(q_prev, v_prev)`` and ``(q, v)``,
        ``integrate(q_prev, (3 s^2 - 2 s^3) dq + (s^3 - 2 s^2 + s) h v_prev + (s^3 - s^2)
        h v)`` with ``dq = difference(q_prev, q)`` (casadi expressions)."""
        dq = self.sym.difference_fn(q_prev, q)
        tangent = (3 * s**2 - 2 * s**3) * dq + h * (
            (s**3 - 2 * s**2 + s) * v_prev + (s**3 - s**2) * v
        )
        return self.sym.integrate_fn(q_prev, tangent)

    def _add_clearance(self, b, robot, contact, terrain, x, u, N, h, n, margin):
        """Clearance of the path of every interval (knots 1..N): the polyline through the
        knots' contact points and ``n`` interior samples (:meth:`between`)."""
        dyn = self.dynamics
        col = lambda blocks, k: {name: val[:, k] for name, val in blocks.items()}
        frames = robot.contact_frames
        knots, segments = [], []
        for k in range(1, N + 1):
            xp, xk = col(x, k - 1), col(x, k)
            qp, qk = dyn.configuration(xp), dyn.configuration(xk)
            vp, vk = dyn.velocity(xp, col(u, k - 1)), dyn.velocity(xk, col(u, k))
            path = []
            for j in range(n + 2):
                qs = (
                    qp
                    if j == 0
                    else qk
                    if j == n + 1
                    else self.between(qp, vp, qk, vk, h, j / (n + 1))
                )
                P = self.sym.contact_points(qs)
                path.append({f: P[:, i] for i, f in enumerate(frames)})
            for a, c in zip(path[:-1], path[1:]):
                knots.append(k)
                segments.append((a, c))
        contact.add_clearance(b, robot, terrain, knots, segments, name="between", margin=margin)

    def params(self, task, *, eps: float) -> np.ndarray:
        """The NLP parameters of ``task``: eps, the task's parameters and the knot-0 values
        of every state block at the task's :meth:`~cimp.core.task.Task.start_state`."""
        q0, v0 = task.start_state(self.robot)
        init = self.dynamics.initial_values(self.robot, q0, v0)
        initial = {INITIAL + n: init[n] for n in self.state_names}
        p = self.nlp.params({**task.parameters(), "eps": eps, **initial})
        rows, worst = self.nlp.constant_row_violations(p, INITIAL_TOL)
        if rows:
            from cimp.core.errors import ConfigError

            raise ConfigError(
                "task.params.initial_state",
                f"violates the knot-0 rows {', '.join(rows)} by up to {worst:.3g} "
                "(e.g. a contact point inside the terrain, or a velocity at a start in "
                "equilibrium)",
                value={"q": q0.tolist(), "v": v0.tolist()},
            )
        return p

    # -- maps ------------------------------------------------------------------------
    def initial_guess(self, plan: Plan) -> np.ndarray:
        """Put ``plan`` (same grid) onto the variables: q, v, tau, forces, model blocks."""
        robot, dyn = self.robot, self.dynamics
        if plan.N != self.N or abs(plan.h - self.h) > 1e-12:
            raise ValueError(
                f"plan grid (N={plan.N}, h={plan.h}) differs from the phase's "
                f"(N={self.N}, h={self.h}); use the 'resample' warm start first"
            )
        values = {}
        per_knot = [dyn.initial_values(robot, plan.q[k], plan.v[k]) for k in range(self.N + 1)]
        for name in self.nlp.var_blocks:
            if name in per_knot[0]:
                values[name] = np.array([pk[name] for pk in per_knot])
        if "tau" in self.nlp.var_blocks and np.all(np.isfinite(plan.tau)):
            values["tau"] = plan.tau
        values["q"] = plan.q
        if self.layout == "stagewise":
            for n in self.state_names:
                values[f"next.{n}"] = values[n][1:]
        positions = {f: c.position for f, c in plan.contacts.items()}
        forces = {f: c.force for f, c in plan.contacts.items()}
        values.update(
            self.contact.guess(
                self.nlp, robot, self.terrain, forces, positions, data=self.contact_data
            )
        )
        return self.nlp.pack(values)

    def reconstruct(self, x) -> Plan:
        """The Plan of a (scaled) NLP vector."""
        robot = self.robot
        vals = self.nlp.unpack(x)
        q = vals["q"]
        v = vals["v"]
        tau = vals["tau"] if "tau" in vals else np.full((self.N + 1, robot.nu), np.nan)
        positions = self.sym.contact_tracks(q)
        from cimp.core.plan import ContactTrack

        contacts = {}
        for frame, (F, names) in self.contact.extract(
            vals, robot, self.terrain, positions, data=self.contact_data
        ).items():
            contacts[frame] = ContactTrack(F, positions[frame], names)
        return Plan(
            robot=robot.name,
            joint_names=robot.plan_joint_names,
            actuated_joints=list(robot.meta.actuated_joints),
            h=self.h,
            t=np.arange(self.N + 1) * self.h,
            q=q,
            v=v,
            tau=tau,
            contacts=contacts,
            terrain=self.terrain.geometry(),
            dynamics=registry.kind_name("dynamics", type(self.dynamics)),
            transcription=self.transcription,
            interpolation=self.interpolation,
            task=self.task.describe(),
            friction=robot.friction,
            initial_equilibrium=self.task.initial_equilibrium,
            root_joint=robot.root_joint,
        )


BackwardEuler.problem_class = BackwardEulerProblem


def _stagewise(b: NLPBuilder, states, N: int):
    """Build ``b`` in the stage-wise layout (see :class:`BackwardEuler`)."""
    from cimp.core.nlp import Block

    knots = list(range(N + 1))
    for spec in states:
        b.variable(
            f"next.{spec.name}",
            spec.dim,
            knots=knots[:-1],
            lb=spec.lb,
            ub=spec.ub,
            scale=spec.scale,
        )
    nlp = b.build()
    x = nlp.x
    names = [s.name for s in states]

    def rows(name, i):
        blk = nlp.var_blocks[name]
        dim = blk.shape[1]
        return list(range(blk.rows.start + i * dim, blk.rows.start + (i + 1) * dim))

    row_knot = np.zeros(nlp.ng, dtype=int)  # rows without a knot go to stage 0
    for blk in nlp.con_blocks.values():
        nk, dim = blk.shape
        for j in range(nk):
            k = blk.knots[j] if blk.knots is not None else 0
            row_knot[blk.rows.start + j * dim : blk.rows.start + (j + 1) * dim] = k
    # The rows of knot k >= 1 read s_k through next.s_{k-1} (s_{k-1} stays: it is x_{k-1});
    # the cost reads every s_k so (its terms are per knot).
    g = [nlp.g[i] for i in range(nlp.ng)]
    for k in knots[1:]:
        idx = np.flatnonzero(row_knot == k)
        if not len(idx):
            continue
        cur = sum((rows(n, k) for n in names), [])
        nxt = sum((rows(f"next.{n}", k - 1) for n in names), [])
        sub = ca.substitute([ca.vertcat(*[g[i] for i in idx])], [x[cur]], [x[nxt]])[0]
        for j, i in enumerate(idx):
            g[i] = sub[j]
    old = sum((rows(n, k) for k in knots[1:] for n in names), [])
    new = sum((rows(f"next.{n}", k - 1) for k in knots[1:] for n in names), [])
    f = ca.substitute([nlp.f], [x[old]], [x[new]])[0]
    link, stages = [], []
    n0 = nlp.ng
    var_knot = {}
    for name, blk in nlp.var_blocks.items():
        nk, dim = blk.shape
        for j in range(nk):
            k = blk.knots[j] if blk.knots is not None else 0
            var_knot.setdefault(k, []).append((name, rows(name, j)))
    for k in knots:
        xs = sum((rows(n, k) for n in names), [])
        own = lambda kk: [
            i
            for name, r in var_knot.get(kk, [])
            if name not in names and not name.startswith("next.")
            for i in r
        ]
        us, lk, path = [], [], []
        if k == 0:
            us += own(0)
            path += [int(i) for i in np.flatnonzero(row_knot == 0)]
        if k < N:
            us += sum((rows(f"next.{n}", k) for n in names), []) + own(k + 1)
            for a, c in zip(
                sum((rows(n, k + 1) for n in names), []),
                sum((rows(f"next.{n}", k) for n in names), []),
            ):
                lk.append(n0 + len(link))
                link.append(x[a] - x[c])
            path += [int(i) for i in np.flatnonzero(row_knot == k + 1)]
        stages.append({"x": xs, "u": us, "link": lk, "path": path})
    nlp.g = ca.vertcat(*g, *link)
    nlp.f = f
    nlp.lbg = np.concatenate([nlp.lbg, np.zeros(len(link))])
    nlp.ubg = np.concatenate([nlp.ubg, np.zeros(len(link))])
    nlp.con_blocks["link"] = Block(
        "link", slice(n0, n0 + len(link)), (len(link), 1), None, None, None, None
    )
    nlp.stages = stages
    return nlp
