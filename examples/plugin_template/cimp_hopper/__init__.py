"""cimp-hopper: a cimp plugin package.

It registers, through entry points only (see ``pyproject.toml``):

* robot ``hopper`` (:class:`cimp_hopper.robot.Hopper`): a planar Raibert-style hopper;
* relaxation ``fb_inequality`` (:class:`cimp_hopper.relaxations.FBInequality`);
* solver ``sleqp`` (:class:`cimp_hopper.solvers.Sleqp`): SLEQP (SLP-EQP active set) through casadi;
* task ``hop`` (:class:`cimp_hopper.tasks.HopTask`): reach a trunk position (x and height).

``CONFIGS`` is the folder of the shipped configs (``cimp plan <file> --out DIR``).
"""

from pathlib import Path

CONFIGS = Path(__file__).resolve().parent / "configs"

__all__ = ["CONFIGS"]
