"""Clearance of a plan's contact points against the terrain's boxes between knots.

The knots of a plan keep every contact point out of the boxes (the check's
``penetration``); between knots the point follows the plan's interpolation, which can cut
a box corner on a coarse grid. :func:`box_clearance` samples the continuous plan
(:mod:`cimp.core.interpolate`) finely and measures, with pinocchio's forward kinematics
and the exact terrain distance (:func:`~cimp.core.geometry.terrain_distance`, the ground
left out), how close each contact point comes to a box, or how deep it goes into one.
"""

from __future__ import annotations

import numpy as np

from cimp.core.geometry import terrain_distance


def box_clearance(plan, model_path, *, dt: float = 1e-3, method: str | None = None) -> dict:
    """The smallest signed distance (m; negative inside) of any contact point to any box
    of ``plan.terrain`` along the continuous plan sampled every ``dt`` s.

    ``method`` is the interpolation (default: the plan's). Returns ``{min, t, frame,
    point}`` (``min`` is ``inf`` on a terrain without boxes); 1-DoF-joint plans only
    (as :mod:`cimp.core.interpolate`).
    """
    import pinocchio as pin

    from cimp.analysis.check import _load_model
    from cimp.core.interpolate import resample

    boxes = list(plan.terrain.get("boxes", []))
    out = {"min": float("inf"), "t": None, "frame": None, "point": None}
    if not boxes:
        return out
    terrain = {"ground_height": -1e9, "boxes": boxes}
    model = _load_model(model_path, plan.root_joint)
    data = model.createData()
    traj = resample(plan, dt, method)
    fids = {f: model.getFrameId(f) for f in plan.contacts}
    for t, q in zip(traj["t"], traj["q"]):
        pin.framesForwardKinematics(model, data, q)
        for frame, fid in fids.items():
            p = np.array(data.oMf[fid].translation)
            d = float(terrain_distance(terrain, p)[0])
            if d < out["min"]:
                out = {"min": d, "t": float(t), "frame": frame, "point": p.tolist()}
    return out
