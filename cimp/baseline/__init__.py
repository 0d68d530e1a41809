"""Baselines beside the contact-implicit planner: what kinematics and time-optimal
path parameterisation alone say about a task, and a warm start built from them.

* :func:`kinematic_limit` (placo): the highest trunk height with the feet on a surface.
* :func:`time_optimal_stand_up` (toppra): the fastest rise to it with the foot held.
* :class:`~cimp.baseline.lift.Lift`: the ``lift`` warm start (trunk heights -> joints by IK).
* ``cimp baseline CONFIG`` (:mod:`cimp.baseline.commands`).

placo and toppra are imported only when these run.
"""

from cimp.baseline.kinematics import KinematicLimit, TrunkHeightIK, kinematic_limit
from cimp.baseline.timing import StandUp, stance_path, time_optimal_stand_up

__all__ = [
    "KinematicLimit",
    "StandUp",
    "TrunkHeightIK",
    "kinematic_limit",
    "stance_path",
    "time_optimal_stand_up",
]
