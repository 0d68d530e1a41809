"""``hop``: reach and keep a trunk position in the sagittal plane (forward and up)."""

from __future__ import annotations

from pydantic import Field

from cimp.tasks.jump import JumpTask


class HopTask(JumpTask):
    """The ``jump`` task plus a forward goal and an upright trunk.

    Cost: the ``jump`` terms (trunk height to ``goal_height``, effort, joint velocities,
    terminal posture of the actuated joints, rest over the last ``rest_knots`` knots), and

    * ``goal_x``: ``h sum_{k=1..N} Q_x (x(q[k]) - goal_x)^2``, with ``x(q)`` the world x of
      the trunk frame;
    * ``upright``: ``h sum_{k=1..N} U R_xz(q[k])^2``, with ``R_xz`` the (x, z) entry of the
      trunk frame's rotation (``sin`` of its pitch): a planar body on one point foot is
      otherwise free to end tilted.

    ``goal_x`` and ``goal_height`` are NLP parameters. A goal over a box, at a height only
    reached standing on it, asks for a hop onto the box without saying when or where
    the foot lands.
    """

    class Config(JumpTask.Config):
        goal_x: float = 0.0
        """Desired world x of the trunk frame (m). An NLP parameter."""
        goal_x_weight: float = Field(default=100.0, ge=0.0)
        """``Q_x`` (1/m^2)."""
        upright_weight: float = Field(default=10.0, ge=0.0)
        """``U``: weight of the trunk's tilt."""

    def parameters(self) -> dict[str, float]:
        """``goal_height`` and ``goal_x``."""
        return {**super().parameters(), "goal_x": self.config.goal_x}

    def add_to(self, nlp, robot, symbolic, knots, params) -> None:
        """Add the ``jump`` terms, then ``goal_x`` and ``upright``."""
        super().add_to(nlp, robot, symbolic, knots, params)
        c = self.config
        trunk = robot.meta.trunk_frame
        forward = upright = 0
        for kn in knots[1:]:
            rotation, position = symbolic.model.frame_placement(kn.q, trunk)
            forward += self.h * c.goal_x_weight * (position[0] - params["goal_x"]) ** 2
            upright += self.h * c.upright_weight * rotation[0, 2] ** 2
        nlp.cost("goal_x", forward)
        nlp.cost("upright", upright)

    def metrics(self, robot, plan) -> dict:
        """The ``jump`` metrics, and ``goal_x`` with the trunk's final world x
        (``final_trunk_x``, m) and the forward distance covered (``distance_x``, m)."""
        x = [robot.frame_position(q, robot.meta.trunk_frame)[0] for q in plan.q]
        return {
            **super().metrics(robot, plan),
            "goal_x": float(self.config.goal_x),
            "final_trunk_x": float(x[-1]),
            "distance_x": float(x[-1] - x[0]),
        }
