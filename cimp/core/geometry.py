"""The exact terrain geometry, numerically (numpy): distances, nearest faces, heights.

The geometry is the data every plan records (``plan.json``'s ``terrain``):
``{ground_height, boxes: [{min: [x, y, z], max: [x, y, z]}]}``. The solid is the
half-space ``z < ground_height`` united with the axis-aligned boxes; its faces are named
``"ground"`` and ``"box<i>.<face>"`` with ``<face>`` one of ``top`` (+z), ``bottom``
(-z), ``front`` (-x), ``back`` (+x), ``left`` (-y), ``right`` (+y).

This module is the one numeric evaluation of that geometry: terrains, the independent
check, the contact sequence, the plots and the simulator all use it. It imports no
casadi, so the check that uses it stays independent of the NLP's expressions.
"""

from __future__ import annotations

import itertools

import numpy as np

#: (name, axis, sign of the outward normal); ties between faces go to the first listed
FACES = (
    ("top", 2, 1),
    ("bottom", 2, -1),
    ("front", 0, -1),
    ("back", 0, 1),
    ("left", 1, -1),
    ("right", 1, 1),
)


def axis_vector(axis: int, sign: float) -> np.ndarray:
    """The unit vector ``sign * e_axis`` (3,)."""
    n = np.zeros(3)
    n[axis] = sign
    return n


def _terrain(terrain: dict) -> tuple[float, list[tuple[np.ndarray, np.ndarray]]]:
    boxes = [
        (np.asarray(b["min"], float), np.asarray(b["max"], float)) for b in terrain.get("boxes", [])
    ]
    return float(terrain.get("ground_height", 0.0)), boxes


def _free_cells(g: float, boxes) -> tuple[np.ndarray, np.ndarray]:
    """Cells (lower, upper corners, each (M, 3)) of the grid spanned by every face plane
    that lie outside the solid; their union is the free space."""
    coords = [
        sorted(
            {
                -np.inf,
                np.inf,
                *(c for lo, hi in boxes for c in (lo[a], hi[a])),
                *([g] if a == 2 else []),
            }
        )
        for a in range(3)
    ]
    lows, highs = [], []
    for cell in itertools.product(*(range(len(c) - 1) for c in coords)):
        lo = np.array([coords[a][i] for a, i in enumerate(cell)])
        hi = np.array([coords[a][i + 1] for a, i in enumerate(cell)])
        mid = np.array(
            [
                0.0
                if np.isinf(a) and np.isinf(b)
                else b - 1.0
                if np.isinf(a)
                else a + 1.0
                if np.isinf(b)
                else 0.5 * (a + b)
                for a, b in zip(lo, hi)
            ]
        )
        if mid[2] >= g and not any(np.all((b_lo < mid) & (mid < b_hi)) for b_lo, b_hi in boxes):
            lows.append(lo)
            highs.append(hi)
    return np.array(lows).reshape(-1, 3), np.array(highs).reshape(-1, 3)


def _face_at(point, axis: int, sign: float, g: float, boxes, tol: float = 1e-12):
    """Name and normal of the solid's face through ``point``.

    The face is the one with outward normal ``sign * e_axis``.
    """
    if axis == 2 and sign > 0 and abs(point[2] - g) <= tol:
        return "ground", axis_vector(2, 1)
    for i, (lo, hi) in enumerate(boxes):
        for name, a, s in FACES:
            plane = hi[a] if s > 0 else lo[a]
            others = [b for b in range(3) if b != a]
            if (
                (a, s) == (axis, sign)
                and abs(point[a] - plane) <= tol
                and np.all(point[others] >= lo[others] - tol)
                and np.all(point[others] <= hi[others] + tol)
            ):
                return f"box{i}.{name}", axis_vector(a, s)
    return None


def terrain_distance(terrain: dict, p) -> tuple[float, str, np.ndarray]:
    """Exact signed distance of a point to the terrain solid, and the nearest surface.

    Parameters
    ----------
    terrain : dict
        ``{ground_height: float, boxes: [{min: [x, y, z], max: [x, y, z]}]}`` in m, world
        frame. The solid is ``{z < ground_height}`` united with the boxes.
    p : array_like (3,)
        Point in m, world frame.

    Returns
    -------
    distance : float
        Euclidean distance in m to the solid when ``p`` is outside (positive), minus the
        distance to the free space when inside (negative), 0 on the boundary.
    surface : str
        Name of the nearest face (``"ground"``, ``"box0.top"``, ``"box0.front"``, ...).
        Outside a box, the face whose plane is farthest from ``p`` (so ``top`` above the
        top face and at its edges, ``front`` beside the -x face); on a tie with the ground,
        the ground.
    normal : ndarray (3,)
        Outward unit normal of that face, world frame.
    """
    p = np.asarray(p, float)
    g, boxes = _terrain(terrain)
    best = (p[2] - g, "ground", axis_vector(2, 1))
    for i, (lo, hi) in enumerate(boxes):
        planes = [p[a] - hi[a] if s > 0 else lo[a] - p[a] for _, a, s in FACES]
        j = int(np.argmax(planes))
        outside = float(np.linalg.norm(np.maximum(np.maximum(lo - p, p - hi), 0.0)))
        d = outside if outside > 0 else planes[j]
        if d < best[0]:
            best = (d, f"box{i}.{FACES[j][0]}", axis_vector(FACES[j][1], FACES[j][2]))
    if best[0] > 0:
        return float(best[0]), best[1], best[2]
    lows, highs = _free_cells(g, boxes)
    nearest = np.clip(p, lows, highs)
    dist = np.linalg.norm(nearest - p, axis=1)
    m = int(np.argmin(dist))
    if dist[m] == 0.0:
        return 0.0, best[1], best[2]
    step = nearest[m] - p
    axis = int(np.argmax(np.abs(step)))
    face = _face_at(nearest[m], axis, float(np.sign(step[axis])), g, boxes)
    name, normal = face if face is not None else best[1:]
    return -float(dist[m]), name, normal


def terrain_height(terrain: dict, x: float, y: float = 0.0) -> float:
    """Height in m of the terrain's highest top surface at world ``(x, y)`` (a height map:
    the ground, or the top of a box whose closed footprint contains the point)."""
    g, boxes = _terrain(terrain)
    tops = [hi[2] for lo, hi in boxes if lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]]
    return max([g, *tops])
