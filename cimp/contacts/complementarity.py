"""The complementarity contact model of the paper (eq. 3-4, 11-13)."""

from __future__ import annotations

from typing import Literal

import casadi as ca
import numpy as np

from cimp.core.component import Positive
from cimp.core.contact import ContactModel

EY = np.array([0.0, 1.0, 0.0])
_HINT = (
    "the complementarity rows are the hardest to meet: start with a larger eps and continue "
    "(relaxation.params.eps: [1.0e-2, 1.0e-4]) or use a hierarchical recipe."
)


def _tangents(n, axes):
    """Unit tangents of a surface with normal ``n`` within the plane of the motion ``axes``."""
    t1 = ca.cross(ca.DM(EY), n)
    t1 = t1 / ca.norm_2(t1)
    if "y" not in axes:
        return [t1]
    return [t1, ca.cross(n, t1)]


class ComplementarityContact(ContactModel):
    """Point contacts with complementarity, no-slip and a friction pyramid.

    For every contact frame ``j``, terrain surface ``s`` and knot ``k`` the force is
    ``m g (lambda_n n + sum_i lambda_t,i t_i)`` with NLP variables in body weights, and

    * ``0 <= lambda_n <= max_normal_force``; ``gap_s(x_j) >= 0`` where the surface
      demands it (the ground);
    * ``complementarity``: ``0 <= lambda_n ⟂ gap_s(x_j) >= 0`` (relaxed with eps / n_surfaces,
      so that the summed force of all surfaces meets eps against the exact terrain);
    * ``no_slip``: ``lambda_n (t_i . (x_j[k] - x_j[k-1])) = 0`` (relaxed likewise, with
      ``eps / sqrt(n_t)`` per tangent in 3D so that the norm of the slip meets eps);
    * ``friction``: with ``friction_cone: pyramid`` (default) ``|lambda_t,i| <= mu_p
      lambda_n`` per tangent, ``mu_p = mu`` with one tangent (exact in a plane) and ``mu /
      sqrt(2)`` with two (3D: the pyramid inscribed in the Coulomb cone, so every force it
      allows is inside the cone the check judges); with ``cone`` the second-order cone
      ``mu^2 lambda_n^2 - sum_i lambda_t,i^2 >= 0`` (one row, exact; ``lambda_n >= 0`` is
      a bound);
    * ``region``: ``lambda_n r(x_j) >= 0`` for each region row of a bounded surface
      (a box top carries force only over the box);
    * ``clearance``: for every solid, weights ``alpha >= 0`` summing to 1 with
      ``sum_i alpha_i d_i(x_j) >= 0`` over its face distances ``d_i``: exactly "at
      least one face distance is non-negative", i.e. the point is outside the solid.
      :meth:`add_clearance` poses the same rows for straight segments (both ends sharing
      the weights: a separating plane), e.g. the contact path between knots.

    ``max_normal_force`` bounds the push-off: with backward Euler the unbounded optimum
    is a one-knot impulse of many body weights.
    """

    class Config(ContactModel.Config):
        max_normal_force: Positive = 4.0
        """Upper bound of each normal force, in body weights."""
        friction_cone: Literal["pyramid", "cone"] = "pyramid"
        """Friction model: the inscribed ``pyramid`` (linear rows) or the second-order
        ``cone`` (one quadratic row per contact and surface)."""

    def _surfaces(self, robot, terrain):
        return terrain.surfaces(robot.meta.contact_axes)

    def add_to(self, nlp, robot, terrain, relaxation, knots, points, eps, *, fixed=()):
        axes = robot.meta.contact_axes
        surfaces = self._surfaces(robot, terrain)
        solids = terrain.solids(axes)
        mu = robot.friction
        mg = robot.weight
        forces = [{f: ca.SX.zeros(3) for f in robot.contact_frames} for _ in knots]
        # Each surface's pair gets an equal share of eps, so that the frame's total force
        # times its exact distance to the terrain (at most each surface's gap) stays <= eps.
        eps_s = eps / len(surfaces)
        for frame in robot.contact_frames:
            for s in surfaces:
                nt = len(axes) - 1
                lam = nlp.variable(
                    f"force[{frame}@{s.name}]",
                    1 + nt,
                    knots=knots,
                    lb=[0.0] + [-np.inf] * nt,
                    ub=[self.config.max_normal_force] + [np.inf] * nt,
                    labels=["n"] + [f"t{i}" for i in range(nt)],
                )
                for i, k in enumerate(knots):
                    p = points[i][frame]
                    n = s.normal(p)
                    ts = _tangents(n, axes)
                    ln, lt = lam[0, i], [lam[1 + j, i] for j in range(nt)]
                    forces[i][frame] += mg * (ln * n + sum(lam_t * t for lam_t, t in zip(lt, ts)))
                    gap = s.gap(p)
                    tag = f"{frame}@{s.name}"
                    if s.nonnegative_gap:
                        nlp.constraint(f"gap[{tag}]", gap, lb=0.0, ub=np.inf, knot=k)
                    pair = (
                        relaxation.bound(ln, gap, eps_s)
                        if k in fixed
                        else relaxation.pair(ln, gap, eps_s)
                    )
                    self._relaxed(nlp, f"complementarity[{tag}]", pair, k)
                    if i > 0:
                        dp = p - points[i - 1][frame]
                        # per tangent eps_s / sqrt(n_t): the tangential displacement's
                        # norm times the force then meets eps_s, as the check judges it
                        for j, t in enumerate(ts):
                            self._relaxed(
                                nlp,
                                f"no_slip[{tag}].t{j}",
                                relaxation.product(ln, ca.dot(t, dp), eps_s / np.sqrt(len(ts))),
                                k,
                            )
                    self._friction(nlp, tag, ln, lt, mu, k)
                    if s.region is not None:
                        nlp.constraint(
                            f"region[{tag}]",
                            ca.vertcat(*[ln * r for r in s.region(p)]),
                            lb=0.0,
                            ub=np.inf,
                            knot=k,
                        )
            for solid in solids:
                groups = [(pts[frame],) for pts in points]
                self._outside(nlp, f"clearance[{frame}@{solid.name}]", solid, knots, groups)
        return forces

    def add_clearance(self, nlp, robot, terrain, knots, segments, *, name, margin=0.0):
        """Keep straight segments out of every solid: per segment and solid, weights
        ``alpha >= 0`` summing to 1 shared by both ends, with ``sum_i alpha_i d_i >= 0`` at
        each end. The face distances ``d_i`` are affine, so their ``alpha`` combination is
        an affine function that is non-negative along the whole segment and negative
        inside the solid (where every ``d_i < 0``): a separating plane. With ``margin``,
        ``d_i - margin`` replaces ``d_i`` on every face but the solid's ``supports``.
        Blocks ``clearance.<name>[<frame>@<solid>]``."""
        for frame in robot.contact_frames:
            for solid in terrain.solids(robot.meta.contact_axes):
                tag = f"clearance.{name}[{frame}@{solid.name}]"
                groups = [(a[frame], b[frame]) for a, b in segments]
                self._outside(nlp, tag, solid, knots, groups, margin=margin)

    @staticmethod
    def _outside(nlp, tag, solid, knots, groups, *, margin=0.0):
        """Weights ``alpha >= 0`` summing to 1 with ``sum_i alpha_i d_i(p) >= 0`` at every
        position ``p`` of ``groups[i]`` (one point, or both ends of a segment, sharing the
        weights): the point (segment) is outside ``solid``."""
        nfaces = len(solid.faces(ca.SX.zeros(3)))
        alpha = nlp.variable(tag, nfaces, knots=knots, lb=0.0, ub=1.0, init=1.0 / nfaces)
        off = [0.0 if j in solid.supports else margin for j in range(nfaces)]
        for i, k in enumerate(knots):
            outside = [
                sum(alpha[j, i] * (d[j] - off[j]) for j in range(nfaces))
                for d in (solid.faces(p) for p in groups[i])
            ]
            n = len(outside)
            nlp.constraint(
                tag,
                ca.vertcat(*outside, ca.sum1(alpha[:, i]) - 1.0),
                lb=[0.0] * (n + 1),
                ub=[np.inf] * n + [0.0],
                knot=k,
                labels=(["outside"] if n == 1 else [f"outside{j}" for j in range(n)]) + ["weights"],
            )

    def _friction(self, nlp, tag, ln, lt, mu, k):
        if self.config.friction_cone == "cone" and len(lt) > 1:
            nlp.constraint(
                f"friction[{tag}]",
                mu**2 * ln**2 - sum(lam_t**2 for lam_t in lt),
                lb=0.0,
                ub=np.inf,
                knot=k,
            )
            return
        mu_p = mu / np.sqrt(len(lt))  # inscribed in the cone
        for j, lam_t in enumerate(lt):
            nlp.constraint(
                f"friction[{tag}].t{j}",
                ca.vertcat(mu_p * ln - lam_t, mu_p * ln + lam_t),
                lb=0.0,
                ub=np.inf,
                knot=k,
            )

    @staticmethod
    def _relaxed(nlp, name, relaxed, k):
        if relaxed.rows:
            nlp.constraint(
                name, ca.vertcat(*relaxed.rows), lb=relaxed.lb, ub=relaxed.ub, knot=k, hint=_HINT
            )
        if not (isinstance(relaxed.cost, float) and relaxed.cost == 0.0):
            nlp.cost(name.split("[")[0], relaxed.cost)

    # -- guesses and extraction -----------------------------------------------------------
    def create_data(self, robot, terrain):
        """Numeric (gap, normal, tangents, region) evaluators per surface and face evaluators
        per solid: ``(surfaces, solids)``, lists of ``(surface, casadi.Function)``."""
        p = ca.SX.sym("p", 3)
        axes = robot.meta.contact_axes
        surf = []
        for s in self._surfaces(robot, terrain):
            n = s.normal(p)
            ts = _tangents(n, axes)
            reg = s.region(p) if s.region is not None else []
            fn = ca.Function("surface", [p], [s.gap(p), n, ca.horzcat(*ts), ca.vertcat(*reg, 1.0)])
            surf.append((s, fn))
        sol = [
            (so, ca.Function("faces", [p], [ca.vertcat(*so.faces(p))]))
            for so in terrain.solids(axes)
        ]
        return surf, sol

    def guess(self, nlp, robot, terrain, forces, positions, *, data=None):
        """Each knot's force goes to the nearest surface whose region holds the point."""
        surf, sol = data if data is not None else self.create_data(robot, terrain)
        mg = robot.weight
        out = {}
        for frame in robot.contact_frames:
            P, F = np.asarray(positions[frame]), np.asarray(forces[frame])
            nk = P.shape[0]
            # every surface's functions evaluated at all knots at once (columns)
            at = [_at_knots(fn, P) for _, fn in surf]
            gaps = np.array([gap for gap, _, _, _ in at])
            inside = np.array([np.min(reg, axis=1) >= 0 for _, _, _, reg in at])
            # Each knot's force goes to the nearest surface whose region contains the point.
            score = np.where(inside, np.abs(gaps), np.inf)
            owner = np.argmin(score, axis=0)
            for si, (s, _) in enumerate(surf):
                _, n, T, _ = at[si]
                dims = 1 + (len(robot.meta.contact_axes) - 1)
                lam = np.zeros((nk, dims))
                mine = (owner == si) & np.isfinite(score[si])
                lam[:, 0] = np.maximum(np.einsum("kj,kj->k", F, n) / mg, 0.0)
                lam[:, 1:] = np.einsum("kjt,kj->kt", T, F) / mg
                lam[~mine] = 0.0
                out[f"force[{frame}@{s.name}]"] = lam
            for so, fn in sol:
                d = np.array(fn(P.T)).T.reshape(nk, -1)
                alpha = np.zeros_like(d)
                alpha[np.arange(nk), np.argmax(d, axis=1)] = 1.0
                out[f"clearance[{frame}@{so.name}]"] = alpha
        return out

    def extract(self, values, robot, terrain, positions, *, data=None):
        """World forces summed over the surfaces; the carrying surface is the one with the
        largest normal force."""
        surf, _ = data if data is not None else self.create_data(robot, terrain)
        mg = robot.weight
        out = {}
        for frame in robot.contact_frames:
            P = np.asarray(positions[frame])
            nk = P.shape[0]
            F = np.zeros((nk, 3))
            best = np.zeros(nk)
            names = [""] * nk
            for s, fn in surf:
                lam = values[f"force[{frame}@{s.name}]"]
                _, n, T, _ = _at_knots(fn, P)
                F += mg * (lam[:, :1] * n + np.einsum("kjt,kt->kj", T, lam[:, 1:]))
                for k in range(nk):
                    if lam[k, 0] * mg > max(best[k], 1e-12):
                        best[k], names[k] = lam[k, 0] * mg, s.name
            out[frame] = (F, names)
        return out


def _at_knots(fn, P):
    """A surface function ``fn(p) -> (gap, n, T, region)`` at every row of ``P`` (K, 3),
    in one call over K columns: ``gap`` (K,), ``n`` (K, 3), ``T`` (K, 3, n_t), ``region``
    (K, m)."""
    nk = P.shape[0]
    gap, n, T, reg = (np.array(o) for o in fn(np.asarray(P, float).T))
    T = T.reshape(3, nk, -1).transpose(1, 0, 2) if T.size else np.zeros((nk, 3, 0))
    return gap.reshape(-1), n.T, T, reg.T
