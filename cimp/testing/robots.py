"""Conformance checks for robot plugins."""

from __future__ import annotations

import numpy as np

from cimp.testing.dynamics import check_symbolic_model


def check_robot(robot, *, n_samples: int = 100, seed: int = 0, atol: float = 1e-9) -> dict:
    """Check a :class:`~cimp.core.robot.Robot` plugin; raise AssertionError with a readable message.

    * the casadi algorithms built from its model match pinocchio (:func:`check_symbolic_model`);
    * its metadata names existing frames and joints, ``base_axes`` and ``contact_axes`` are valid;
    * the nominal posture is within the joint limits and puts its lowest contact point at z = 0;
    * the actuation matrix selects distinct velocity coordinates.

    Returns the max errors of the dynamics comparison.
    """
    from cimp.core.robot import BASE_AXES

    meta = robot.meta
    bad = [a for a in meta.base_axes if a not in BASE_AXES]
    assert not bad, f"{robot.name}: base_axes {bad} are not among {', '.join(BASE_AXES)}"
    bad = [a for a in meta.contact_axes if a not in ("x", "y", "z")] + (
        [] if "z" in meta.contact_axes else ["z missing"]
    )
    assert not bad, (
        f"{robot.name}: contact_axes must be a subset of x, y, z containing z (problem: {bad})"
    )
    model = robot.model  # raises ModelError for missing frames
    S = robot.actuation
    assert np.all(S.sum(axis=0) <= 1) and np.all(S.sum(axis=1) == 1), (
        f"{robot.name}: actuated joints repeat"
    )
    lim = robot.limits()
    q = robot.nominal_q
    inside = (q >= lim["q_lower"] - 1e-12) & (q <= lim["q_upper"] + 1e-12)
    outside = np.flatnonzero(~inside)
    assert inside.all(), (
        f"{robot.name}: nominal posture outside the limits at "
        f"{[robot.joint_names_v[i] if robot.nq == robot.nv else i for i in outside]}"
    )
    lowest = min(robot.frame_position(q, f)[2] for f in robot.contact_frames)
    assert abs(lowest) < 1e-9, (
        f"{robot.name}: nominal posture's lowest contact point is at z = {lowest}, not 0"
    )
    return check_symbolic_model(
        model, n_samples=n_samples, seed=seed, atol=atol, frames=robot.contact_frames
    )
