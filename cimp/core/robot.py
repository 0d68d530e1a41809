"""Robot: a pinocchio model plus the metadata a planner needs.

A robot is data: a URDF and a small YAML parameter file (contact frames, actuated
joints, nominal posture, friction, ...). A robot plugin is usually a subclass that only
says where its two files are (``cimp.robots.hyl.HyL``); ``cimp.robots.urdf.UrdfRobot``
takes both paths from its config.
"""

from __future__ import annotations

import contextlib
import functools
import os
from abc import abstractmethod
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from cimp.core.component import Component, Finite, NonNegative, Params, Positive, validate_params
from cimp.core.errors import ConfigError, ModelError

BASE_AXES = ("x", "y", "z", "rx", "ry", "rz")


class RobotMetadata(BaseModel):
    """The robot's parameter file (``<robot>.yaml``), validated.

    Attributes
    ----------
    name : str
        Robot name.
    contact_frames : list of str
        Point-contact frames (their origins touch the world).
    actuated_joints : list of str
        Joints with a motor, in the order of ``tau``.
    trunk_frame : str
        Frame whose height is the task feature ``w(q)``.
    base_height_index : int
        Index in ``q`` of the base height coordinate (adjusted to stand on the ground).
    base_axes : list of str
        Directions in which the floating base moves freely, a subset of
        ``x, y, z, rx, ry, rz``; selects the rows of the centroidal dynamics.
        A rail-mounted leg has ``[z]``, a free-flyer all six.
    contact_axes : list of str
        World axes of the contact force, ``[x, z]`` for a planar robot.
    nominal_joints : dict
        Joint name -> angle of the nominal standing posture (rad or m).
    friction : float
        Coulomb friction coefficient mu.
    foot_radius : float
        Radius of the foot sphere in m (the contact point is its centre).
    pd_gains : dict
        Joint name -> [P, D] gains used when executing plans.
    trunk_gains : list of 4 floats or None
        ``[Kp, Kd, Kp_R, Kd_R]`` of the simulator's trunk feedback for a free-flying base
        (:mod:`cimp.sim.simulate`); None: joint PD only.
    root_joint : str or None
        ``free_flyer`` when the URDF's root link is a free-flying base (pinocchio adds a
        ``JointModelFreeFlyer`` named ``root_joint``: ``q`` then starts with the base
        position and quaternion ``x, y, z, w``); ``None`` when the URDF has its own base
        joints.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    name: str = Field(min_length=1)
    contact_frames: list[str] = Field(min_length=1)
    actuated_joints: list[str] = Field(min_length=1)
    trunk_frame: str
    base_height_index: int = Field(default=0, ge=0)
    base_axes: list[Literal["x", "y", "z", "rx", "ry", "rz"]] = Field(
        default_factory=lambda: list(BASE_AXES)
    )
    contact_axes: list[Literal["x", "y", "z"]] = Field(
        default_factory=lambda: ["x", "y", "z"], min_length=1
    )
    nominal_joints: dict[str, Finite] = Field(default_factory=dict)
    friction: Positive = 0.8
    foot_radius: NonNegative = 0.0
    pd_gains: dict[str, tuple[NonNegative, NonNegative]] = Field(default_factory=dict)
    trunk_gains: tuple[NonNegative, NonNegative, NonNegative, NonNegative] | None = None
    root_joint: Literal["free_flyer"] | None = None


@contextlib.contextmanager
def _captured_stderr():
    """Collect what C libraries write to file descriptor 2 meanwhile (a list of lines,
    filled on exit) instead of letting it reach the terminal."""
    import sys
    import tempfile

    lines: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            lines += tmp.read().decode(errors="replace").splitlines()


def check_urdf(path: Path) -> None:
    """Refuse, as one-line :class:`~cimp.core.errors.ModelError`, a URDF path that is
    missing, a folder, empty, not UTF-8 XML (with line and column) or not a ``<robot>``."""
    import xml.etree.ElementTree as ET

    where = f"URDF {path}"
    if not path.exists():
        raise ModelError(f"{where}: no such file")
    if not path.is_file():
        raise ModelError(f"{where}: is not a file")
    try:
        text = path.read_bytes()
    except OSError as exc:
        raise ModelError(f"{where}: cannot be read: {exc.strerror}") from None
    if not text.strip():
        raise ModelError(f"{where}: the file is empty")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        line, col = exc.position
        raise ModelError(
            f"{where}:{line}:{col + 1}: not a URDF (not well-formed XML: {str(exc).split(':')[0]})"
        ) from None
    if root.tag != "robot":
        raise ModelError(f"{where}: not a URDF (its root element is <{root.tag}>, not <robot>)")
    if root.find("link") is None:
        raise ModelError(f"{where}: the <robot> has no <link>")


class Robot(Component):
    """A pinocchio model plus metadata.

    Contract: :meth:`urdf_path` and :meth:`metadata_path` locate the two data files.
    Everything else (model, limits, nominal posture, actuation matrix) is a pure function
    of them and of ``Config``, derived on first use (``functools.cached_property``); a
    robot holds no other state, so two robots with equal :meth:`key` are interchangeable.
    Limits may be narrowed through ``Config`` (e.g. to study a weaker actuator) without
    editing the URDF.
    """

    group = "robots"

    class Config(Params):
        effort_limits: dict[str, Positive] | None = None
        """Joint name -> effort limit overriding the URDF's (N m or N; finite, > 0)."""
        velocity_limits: dict[str, NonNegative] | None = None
        """Joint name -> velocity limit overriding the URDF's (rad/s or m/s; finite, >= 0:
        0 locks the joint)."""
        friction: Positive | None = None
        """Friction coefficient overriding the parameter file's (finite, > 0)."""

    @abstractmethod
    def urdf_path(self) -> Path:
        """Absolute path of the URDF."""

    @abstractmethod
    def metadata_path(self) -> Path:
        """Absolute path of the YAML parameter file."""

    # -- derived data -------------------------------------------------------------
    @functools.cached_property
    def meta(self) -> RobotMetadata:
        """The validated parameter file (a :class:`~cimp.core.errors.ConfigError` naming the
        file and the entry when it is missing, not YAML, or holds a bad value)."""
        from cimp.core.config import parse_yaml, read_text

        path = Path(self.metadata_path())
        where = f"robot parameter file {path}"
        raw = parse_yaml(read_text(path, "robot parameter file"), str(path))
        if not isinstance(raw, dict) or not raw:
            raise ConfigError(
                where,
                "must be a mapping with name, contact_frames, actuated_joints, trunk_frame",
                value=raw,
            )
        try:
            return validate_params(RobotMetadata, raw, "")
        except ConfigError as exc:
            raise ConfigError(where, str(exc)) from None

    @functools.cached_property
    def model(self):
        """The ``pinocchio.Model`` built from the URDF, with limits overridden by ``Config``
        (a :class:`~cimp.core.errors.ModelError` naming the file when it is missing, empty,
        not URDF, or lacks a frame the parameter file names)."""
        import pinocchio as pin

        path = Path(self.urdf_path())
        check_urdf(path)
        with _captured_stderr() as said:  # urdfdom prints its reasons to the C stderr
            try:
                if self.meta.root_joint == "free_flyer":
                    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
                else:
                    model = pin.buildModelFromUrdf(str(path))
            except Exception as exc:  # pinocchio raises ValueError / RuntimeError
                failure = exc
            else:
                failure = None
        if failure is not None:
            reasons = [
                ln.strip()[len("Error:") :].strip()
                for ln in said
                if ln.strip().startswith("Error:")
            ]
            why = "; ".join(reasons) or " ".join(str(failure).split())
            raise ModelError(f"URDF {path}: not a valid URDF model: {why}")
        for attr, table, field in (
            ("effortLimit", self.config.effort_limits, "effort_limits"),
            ("velocityLimit", self.config.velocity_limits, "velocity_limits"),
        ):
            if table:
                arr = np.array(getattr(model, attr))
                for joint, value in table.items():
                    try:
                        arr[self._v_index(model, joint)] = value
                    except ModelError as exc:
                        raise ConfigError(f"robot.params.{field}", str(exc)) from None
                setattr(model, attr, arr)
        meta = self.meta
        for key, frames in (
            ("contact_frames", meta.contact_frames),
            ("trunk_frame", [meta.trunk_frame]),
        ):
            for frame in frames:
                if not model.existFrame(frame):
                    raise ModelError(
                        f"robot parameter file {self.metadata_path()}: {key}: frame {frame!r} "
                        f"is not in {path}; frames: {', '.join(f.name for f in model.frames)}"
                    )
        joints = list(model.names)[1:]
        for key, names in (
            ("actuated_joints", meta.actuated_joints),
            ("nominal_joints", list(meta.nominal_joints)),
            ("pd_gains", list(meta.pd_gains)),
        ):
            for joint in names:
                if not model.existJointName(joint):
                    raise ModelError(
                        f"robot parameter file {self.metadata_path()}: {key}: joint {joint!r} "
                        f"is not in {path}; joints: {', '.join(joints)}"
                    )
        if meta.base_height_index >= model.nq:
            raise ModelError(
                f"robot parameter file {self.metadata_path()}: base_height_index "
                f"{meta.base_height_index} is not an index of q (nq = {model.nq})"
            )
        return model

    @staticmethod
    def _v_index(model, joint: str) -> int:
        if not model.existJointName(joint):
            names = [n for n in model.names][1:]
            raise ModelError(f"unknown joint {joint!r}; joints: {', '.join(names)}")
        j = model.joints[model.getJointId(joint)]
        if j.nv != 1:
            raise ModelError(
                f"joint {joint!r} has {j.nv} velocity coordinates; "
                f"only 1-DoF joints have a scalar limit"
            )
        return j.idx_v

    @property
    def name(self) -> str:
        """Robot name (from the parameter file)."""
        return self.meta.name

    @property
    def nq(self) -> int:
        """Size of the configuration ``q``."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of the velocity ``v`` (the tangent space of ``q``)."""
        return self.model.nv

    @property
    def nu(self) -> int:
        """Number of actuated joints (size of ``tau``)."""
        return len(self.meta.actuated_joints)

    @property
    def mass(self) -> float:
        """Total mass in kg."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    @property
    def weight(self) -> float:
        """m g in N (the unit of forces in the NLP is one body weight)."""
        return self.mass * float(np.linalg.norm(self.model.gravity.linear))

    @property
    def joint_names(self) -> list[str]:
        """Names of the joints in the order of ``v`` (the free-flyer, if any, counts once)."""
        return list(self.model.names)[1:]

    @property
    def joint_names_v(self) -> list[str]:
        """One label per entry of ``v`` (a multi-DoF joint ``j`` gives ``j.0``, ``j.1``, ...)."""
        out = []
        for name, j in zip(list(self.model.names)[1:], list(self.model.joints)[1:]):
            out += [name] if j.nv == 1 else [f"{name}.{i}" for i in range(j.nv)]
        return out

    @property
    def root_joint(self) -> str | None:
        """``free_flyer`` for a free-flying base, else ``None`` (see :class:`RobotMetadata`)."""
        return self.meta.root_joint

    @property
    def plan_joint_names(self) -> list[str]:
        """``joint_names`` of this robot's plans: one label per entry of ``v``, or, for a
        free-flying base, the model's joints after the root joint (``docs/plan-format.md``)."""
        if self.root_joint is not None:
            return self.joint_names[1:]
        return self.joint_names_v

    @property
    def contact_frames(self) -> list[str]:
        """Names of the point-contact frames, in the order of the contact forces."""
        return list(self.meta.contact_frames)

    @property
    def friction(self) -> float:
        """Coulomb friction coefficient mu (the config's override, else the parameter file's)."""
        return self.config.friction if self.config.friction is not None else self.meta.friction

    @functools.cached_property
    def actuation(self) -> np.ndarray:
        """Selection matrix ``S`` (nu, nv): ``S^T tau`` are the generalized actuation forces."""
        S = np.zeros((self.nu, self.nv))
        for i, joint in enumerate(self.meta.actuated_joints):
            S[i, self._v_index(self.model, joint)] = 1.0
        return S

    @property
    def actuated_v_indices(self) -> list[int]:
        """Indices in ``v`` of the actuated joints, in the order of ``tau``."""
        return [self._v_index(self.model, j) for j in self.meta.actuated_joints]

    def limits(self) -> dict[str, np.ndarray]:
        """Joint limits: ``q_lower, q_upper`` (nq,), ``v_max`` (nv,), ``tau_max`` (nu,).

        Unactuated coordinates keep infinite velocity limits; URDF limits of 0 on
        unactuated joints mean "none".
        """
        m = self.model
        lo, hi = np.array(m.lowerPositionLimit, float), np.array(m.upperPositionLimit, float)
        vmax = np.full(self.nv, np.inf)
        act = self.actuated_v_indices
        vmax[act] = np.array(m.velocityLimit)[act]
        tau = np.array(m.effortLimit)[act]
        # Base coordinates: pinocchio puts +-max float on free-flyers; keep them unbounded.
        lo[~np.isfinite(lo) | (np.abs(lo) > 1e10)] = -np.inf
        hi[~np.isfinite(hi) | (np.abs(hi) > 1e10)] = np.inf
        return {"q_lower": lo, "q_upper": hi, "v_max": vmax, "tau_max": tau}

    # -- kinematic helpers (numeric, pinocchio) -----------------------------------
    def frame_position(self, q, frame: str) -> np.ndarray:
        """World position (3,) of ``frame`` at configuration ``q``."""
        import pinocchio as pin

        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, float))
        return np.array(data.oMf[self.model.getFrameId(frame)].translation)

    def frame_positions(self, qs, frame: str) -> np.ndarray:
        """World positions (M, 3) of ``frame`` at each configuration of ``qs`` (M, nq)."""
        import pinocchio as pin

        data, fid = self.model.createData(), self.model.getFrameId(frame)
        out = []
        for q in np.asarray(qs, float):
            pin.framesForwardKinematics(self.model, data, q)
            out.append(data.oMf[fid].translation.copy())
        return np.array(out).reshape(-1, 3)

    def trunk_height(self, q) -> float:
        """Height of the trunk frame (the task feature ``w(q)``) in m."""
        return float(self.frame_position(q, self.meta.trunk_frame)[2])

    @functools.cached_property
    def nominal_q(self) -> np.ndarray:
        """The nominal standing posture (nq,): nominal joints, base lifted so the lowest
        contact point is at z = 0."""
        import pinocchio as pin

        q = pin.neutral(self.model)
        for joint, value in self.meta.nominal_joints.items():
            j = (
                self.model.joints[self.model.getJointId(joint)]
                if self.model.existJointName(joint)
                else None
            )
            if j is None or j.nq != 1:
                raise ModelError(f"nominal_joints: {joint!r} is not a 1-DoF joint of {self.name}")
            q[j.idx_q] = value
        lowest = min(self.frame_position(q, f)[2] for f in self.contact_frames)
        q[self.meta.base_height_index] -= lowest
        return q

    def summary(self) -> dict:
        """A JSON-friendly description of the robot (``cimp robot NAME --json``)."""
        lim = self.limits()

        def fin(a):
            return [None if not np.isfinite(x) else float(x) for x in a]

        return {
            "name": self.name,
            "urdf": str(Path(self.urdf_path()).resolve()),
            "mass": self.mass,
            "weight": self.weight,
            "nq": self.nq,
            "nv": self.nv,
            "nu": self.nu,
            "joint_names": self.joint_names,
            "actuated_joints": list(self.meta.actuated_joints),
            "contact_frames": self.contact_frames,
            "trunk_frame": self.meta.trunk_frame,
            "base_axes": list(self.meta.base_axes),
            "root_joint": self.root_joint,
            "position_limits": {"lower": fin(lim["q_lower"]), "upper": fin(lim["q_upper"])},
            "velocity_limits": fin(lim["v_max"]),
            "effort_limits": fin(lim["tau_max"]),
            "friction": self.friction,
            "foot_radius": self.meta.foot_radius,
            "nominal_q": [float(x) for x in self.nominal_q],
            "nominal_trunk_height": self.trunk_height(self.nominal_q),
        }
