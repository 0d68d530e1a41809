"""Contact sequence of a plan: stance and flight intervals read off its knots."""

from __future__ import annotations

import numpy as np

from cimp.core.geometry import terrain_distance
from cimp.core.plan import Interval, Plan


def contact_sequence(
    plan: Plan, *, force_tol: float | None = None, gap_tol: float = 1e-3
) -> list[Interval]:
    """Maximal runs of stance and flight knots of every contact frame.

    A knot is in stance when the normal force (the plan's world-frame force projected on
    the outward normal of the nearest terrain face, :func:`~cimp.core.geometry.terrain_distance`)
    exceeds ``force_tol`` **and** the signed distance of the plan's contact position to the
    exact terrain is below ``gap_tol``; otherwise it is in flight.

    Parameters
    ----------
    plan : Plan
        Uses ``t``, ``contacts`` (force and position, (N+1, 3), world frame) and ``terrain``.
    force_tol : float, optional
        Normal-force threshold in N; None means 1 N (pass e.g. ``0.01 * m g`` to scale it
        with the robot).
    gap_tol : float
        Distance threshold in m.

    Returns
    -------
    list of Interval
        Per contact frame (in the order of ``plan.contacts``), its intervals in time order,
        knots ``start..end`` inclusive. A stance interval carries its ``foothold`` (mean
        contact position over the interval, m, world frame) and the ``surface`` nearest to
        that foothold (``"ground"``, ``"box0.top"``, ...); flight intervals carry None.
    """
    force_tol = 1.0 if force_tol is None else float(force_tol)
    t = np.asarray(plan.t, float)
    out = []
    for frame, track in plan.contacts.items():
        pos, force = np.asarray(track.position, float), np.asarray(track.force, float)
        stance = []
        for p, f in zip(pos, force):
            dist, _, n = terrain_distance(plan.terrain, p)
            stance.append(bool(f @ n > force_tol and dist < gap_tol))
        start = 0
        for k in range(1, len(stance) + 1):
            if k == len(stance) or stance[k] != stance[start]:
                interval = Interval(
                    frame,
                    "stance" if stance[start] else "flight",
                    start,
                    k - 1,
                    float(t[start]),
                    float(t[k - 1]),
                )
                if stance[start]:
                    foothold = pos[start:k].mean(axis=0)
                    interval.foothold = foothold.tolist()
                    interval.surface = terrain_distance(plan.terrain, foothold)[1]
                out.append(interval)
                start = k
    return out
