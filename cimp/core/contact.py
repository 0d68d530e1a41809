"""ContactModel: how contact between the robot's contact points and the terrain is posed.

Contract
--------
:meth:`ContactModel.add_to` receives the NLP under construction, the contact-point
positions at every knot (casadi expressions of ``q``), the terrain (its NLP form),
the relaxation and the ``eps`` parameter. It adds its own named variable and
constraint blocks and returns, per knot, the world-frame force on every contact
frame (N) for the dynamics. :meth:`ContactModel.guess` maps a plan's world forces
and positions onto those blocks; :meth:`ContactModel.extract` maps a solution back.
Both may use the numeric data :meth:`ContactModel.create_data` builds once for a
(robot, terrain) pair; the caller (a transcribed problem) keeps it and passes it in.
"""

from __future__ import annotations

from abc import abstractmethod

from cimp.core.component import Component


class ContactModel(Component):
    """Base class of contact models. See the module docstring."""

    group = "contacts"

    @abstractmethod
    def add_to(
        self,
        nlp,
        robot,
        terrain,
        relaxation,
        knots: list[int],
        points: list[dict],
        eps,
        *,
        fixed=(),
    ) -> list[dict]:
        """Pose the contacts; return ``forces[i][frame]`` (SX (3,), N, world) for knot ``knots[i]``.

        ``fixed`` lists knots whose configuration is data (the initial state): there a
        gap is a number, and its pair reduces to :meth:`Relaxation.bound`.
        """

    def add_clearance(
        self, nlp, robot, terrain, knots: list[int], segments: list, *, name, margin=0.0
    ):
        """Keep straight segments of the contact points' paths out of the terrain's solids.

        ``segments[i] = (a, b)``, two dicts frame -> SX (3,), is a segment belonging to
        knot ``knots[i]`` (e.g. a piece of the path between knots ``k - 1`` and ``k``);
        ``name`` tells these rows apart from the knots' own. ``margin`` (m) keeps the
        segments that far from every face but the solid's
        :attr:`~cimp.core.terrain.Solid.supports` (a foot may still land on a box top).
        The default refuses: a contact model offers this explicitly.
        """
        raise NotImplementedError(
            f"the contact model {type(self).__name__} has no clearance rows between knots; "
            "use clearance_samples: 0 or the complementarity contact model"
        )

    def create_data(self, robot, terrain):
        """Numeric helpers for :meth:`guess` and :meth:`extract` on ``(robot, terrain)``
        (e.g. compiled surface evaluators); ``None`` by default."""
        return None

    @abstractmethod
    def guess(self, nlp, robot, terrain, forces: dict, positions: dict, *, data=None) -> dict:
        """Initial values of this model's blocks from world forces/positions ``(n_knots, 3)``
        per frame; ``data`` is :meth:`create_data`'s (built on the spot when ``None``)."""

    @abstractmethod
    def extract(self, values: dict, robot, terrain, positions: dict, *, data=None) -> dict:
        """World forces ``(n_knots, 3)`` and carrying-surface names per frame from block values.

        Returns ``{frame: (force, surfaces)}``; ``data`` as in :meth:`guess`.
        """
