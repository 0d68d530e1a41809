"""Plan: the result of a phase or a pipeline, and its file format.

A plan holds the knots of a trajectory on a uniform grid (``t`` has N+1 entries),
the contact forces and positions of every contact frame in the world frame, the
exact terrain it was planned against, the contact sequence it discovered and
metrics. :meth:`Plan.to_dict` / :meth:`Plan.from_dict` define ``plan.json``
(documented field by field in ``docs/plan-format.md``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

SCHEMA_VERSION = 1


@dataclass
class ContactTrack:
    """Force (N+1, 3) in N exerted by the terrain on the robot, and position (N+1, 3) in m,
    of one contact frame, world frame.

    ``surface`` (optional, N+1 strings) names the terrain surface carrying the force at
    each knot ("" when none does).
    """

    force: np.ndarray
    position: np.ndarray
    surface: list[str] | None = None


@dataclass
class Interval:
    """One stance or flight interval of one contact frame: knots ``start..end`` inclusive."""

    frame: str
    mode: str  # "stance" or "flight"
    start: int
    end: int
    t_start: float
    t_end: float
    foothold: list[float] | None = None
    surface: str | None = None

    def to_dict(self) -> dict:
        """JSON-friendly dictionary of the interval."""
        return {k: v for k, v in self.__dict__.items()}


@dataclass
class Plan:
    """Knots of a trajectory and everything needed to check or execute it.

    Attributes
    ----------
    robot : str
        Robot name.
    joint_names : list of str
        Order of the entries of ``v`` (and of ``q`` when nq == nv); for a free-flying base
        (``root_joint``) the joints after the base, whose 7 configuration and 6 velocity
        entries come first.
    actuated_joints : list of str
        Order of ``tau``.
    h : float
        Knot spacing in s.
    t : ndarray (N+1,)
    q : ndarray (N+1, nq)
    v : ndarray (N+1, nv)
    tau : ndarray (N+1, nu)
        Joint torques; row k acts on the interval ending at knot k (backward Euler);
        row 0 holds the initial state in equilibrium. ``nan`` when the phase had none.
    contacts : dict of str -> ContactTrack
    terrain : dict
        Exact geometry ``{ground_height, boxes: [{min: [x, y, z], max: [x, y, z]}]}``.
    """

    robot: str
    joint_names: list[str]
    actuated_joints: list[str]
    h: float
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    contacts: dict[str, ContactTrack]
    terrain: dict
    transcription: str = "backward_euler"
    dynamics: str = "full"
    task: dict = field(default_factory=dict)
    eps: float = 0.0
    friction: float = 0.0
    solver: list[dict] = field(default_factory=list)
    contact_sequence: list[Interval] = field(default_factory=list)
    metrics: dict = field(default_factory=dict)
    #: whether knot 0 is in static equilibrium (its dynamics use a zero acceleration)
    initial_equilibrium: bool = True
    #: the raw NLP iterate (x, lam_x, lam_g, p) and NLP signature; kept in memory only
    iterate: dict | None = field(default=None, repr=False, compare=False)
    #: ``free_flyer`` for a free-flying base (``q`` rows are pinocchio configurations with
    #: the base position and quaternion x, y, z, w; ``joint_names`` are the joints after
    #: the root joint); ``None`` for a robot whose URDF has its own base joints
    root_joint: str | None = None

    @property
    def N(self) -> int:
        """Number of intervals (knots - 1)."""
        return len(self.t) - 1

    def to_dict(self) -> dict:
        """JSON-friendly dictionary (the ``plan.json`` format)."""

        def arr(a):
            return np.where(np.isfinite(a), a, np.nan).tolist()

        return {
            "schema_version": SCHEMA_VERSION,
            "robot": self.robot,
            "joint_names": list(self.joint_names),
            "actuated_joints": list(self.actuated_joints),
            "transcription": self.transcription,
            "dynamics": self.dynamics,
            "h": self.h,
            "N": self.N,
            "t": arr(self.t),
            "q": arr(self.q),
            "v": arr(self.v),
            "tau": arr(self.tau),
            "contacts": {
                name: {
                    "force": arr(c.force),
                    "position": arr(c.position),
                    **({"surface": list(c.surface)} if c.surface is not None else {}),
                }
                for name, c in self.contacts.items()
            },
            "terrain": self.terrain,
            "task": self.task,
            "eps": self.eps,
            "friction": self.friction,
            "solver": self.solver,
            "initial_equilibrium": self.initial_equilibrium,
            "root_joint": self.root_joint,
            "contact_sequence": [i.to_dict() for i in self.contact_sequence],
            "metrics": self.metrics,
        }

    @classmethod
    def from_dict(cls, d: dict) -> Plan:
        """Inverse of :meth:`to_dict`."""
        version = d.get("schema_version")
        if version != SCHEMA_VERSION:
            raise ValueError(
                f"plan schema_version {version!r} is not supported (expected {SCHEMA_VERSION})"
            )
        f = lambda x: np.array(x, dtype=float)
        return cls(
            robot=d["robot"],
            joint_names=d["joint_names"],
            actuated_joints=d["actuated_joints"],
            h=float(d["h"]),
            t=f(d["t"]),
            q=f(d["q"]),
            v=f(d["v"]),
            tau=f(d["tau"]),
            contacts={
                k: ContactTrack(f(c["force"]), f(c["position"]), c.get("surface"))
                for k, c in d["contacts"].items()
            },
            terrain=d["terrain"],
            transcription=d.get("transcription", "backward_euler"),
            dynamics=d.get("dynamics", "full"),
            task=d.get("task", {}),
            eps=float(d.get("eps", 0.0)),
            friction=float(d.get("friction", 0.0)),
            solver=d.get("solver", []),
            contact_sequence=[Interval(**i) for i in d.get("contact_sequence", [])],
            metrics=d.get("metrics", {}),
            initial_equilibrium=bool(d.get("initial_equilibrium", True)),
            root_joint=d.get("root_joint"),
        )

    def save(self, path: str | Path) -> Path:
        """Write ``plan.json`` to ``path`` (a file or a directory)."""
        path = Path(path)
        if path.is_dir() or path.suffix == "":
            path.mkdir(parents=True, exist_ok=True)
            path = path / "plan.json"
        path.write_text(json.dumps(self.to_dict(), indent=1))
        return path

    @classmethod
    def load(cls, path: str | Path) -> Plan:
        """Read ``plan.json`` (a file, or a directory containing one)."""
        path = Path(path)
        if path.is_dir():
            path = path / "plan.json"
        if not path.is_file():
            raise FileNotFoundError(f"no plan at {path}")
        return cls.from_dict(json.loads(path.read_text()))

    def sample(self, t: float, method: str = "hermite") -> dict:
        """The plan at time ``t`` as a continuous trajectory: ``{q, v, tau, forces}``
        (see :mod:`cimp.core.interpolate`)."""
        from cimp.core.interpolate import sample

        return sample(self, t, method)

    def resample_continuous(self, dt: float, method: str = "hermite") -> dict:
        """The continuous trajectory sampled every ``dt`` s: a dict of arrays
        (see :func:`cimp.core.interpolate.resample`)."""
        from cimp.core.interpolate import resample

        return resample(self, dt, method)
