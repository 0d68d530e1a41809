"""MJCF (MuJoCo's model format) from a URDF parsed by pinocchio, plus the exact terrain.

Bodies follow pinocchio's kinematic tree: one MuJoCo body per pinocchio joint, placed at
the joint's ``jointPlacements`` (pinocchio has already merged fixed joints and their
inertias into the moving bodies), with its merged inertia (mass, CoM, full inertia at
the CoM). Supported joints are the 1-DoF ones (prismatic and revolute, axis-aligned or
not), so MuJoCo's ``qpos`` and ``qvel`` are pinocchio's ``q`` and ``v`` entry by entry.
Position limits become joint ranges, effort limits actuator control ranges.

Contact frames carry the only collision geometry: a sphere of radius ``foot_radius``
centred on the frame. The planner's contact point is that frame's origin and it touches
the terrain itself (the gap is the distance of the origin to the solid). So that the
simulated foot touches where the planned point does, the terrain is eroded by the
sphere radius: the ground plane is lowered by it and every box shrunk by it on its top
and sides. A sphere of radius ``r`` then touches the eroded solid exactly when its
centre touches the exact solid, on every face; only the box edges are rounded with
radius ``r``. The default radius is 1 mm rather than HyL's physical 21.85 mm: a larger
sphere rolls on the terrain, so its centre moves by ``r`` times the shank rotation
(about 2 cm over a HyL push-off) and friction adds a moment ``r f_t`` the planner does
not model, whereas the planner's foot is a point that does not slip.
"""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np

UNBOUNDED = 1e10


def _attr(text) -> str:
    """``text`` escaped for a double-quoted XML attribute (names come from shared URDFs)."""
    return escape(str(text), {'"': "&quot;"})


def _fmt(a) -> str:
    return " ".join(repr(float(x)) for x in np.atleast_1d(a))


def _joint_axis(joint):
    """(MuJoCo type, axis in the joint frame) of a 1-DoF pinocchio joint, or ``("free",
    None)`` for the free-flyer (a MuJoCo ``freejoint``)."""
    name = joint.shortname()
    table = {
        "JointModelPX": ("slide", [1, 0, 0]),
        "JointModelPY": ("slide", [0, 1, 0]),
        "JointModelPZ": ("slide", [0, 0, 1]),
        "JointModelRX": ("hinge", [1, 0, 0]),
        "JointModelRY": ("hinge", [0, 1, 0]),
        "JointModelRZ": ("hinge", [0, 0, 1]),
    }
    if name in table:
        return table[name]
    if name == "JointModelPrismaticUnaligned":
        return "slide", list(joint.extract().axis)
    if name == "JointModelRevoluteUnaligned":
        return "hinge", list(joint.extract().axis)
    if name == "JointModelFreeFlyer":
        return "free", None
    raise ValueError(f"the simulator supports 1-DoF prismatic and revolute joints only; got {name}")


def _quat(R) -> list[float]:
    import pinocchio as pin

    c = pin.Quaternion(np.asarray(R)).coeffs()  # x, y, z, w
    return [c[3], c[0], c[1], c[2]]


def build_mjcf(
    model,
    terrain: dict,
    contact_frames: list[str],
    *,
    foot_radius: float = 1e-3,
    friction: float = 0.8,
    timestep: float = 1e-3,
    integrator: str = "implicitfast",
    solref: tuple[float, float] = (0.004, 1.0),
    name: str = "robot",
) -> str:
    """MJCF text of ``model`` (a ``pinocchio.Model``) standing on ``terrain``.

    ``terrain`` is the plan's exact geometry ``{ground_height, boxes: [{min, max}]}``;
    ``solref`` (time constant s, damping ratio) sets the stiffness of contacts and limits
    (the time constant must be at least twice ``timestep``).
    """
    r = float(foot_radius)
    sr = _fmt(solref)
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(model.parents[j], []).append(j)
    frames_of: dict[int, list] = {}
    for f in contact_frames:
        if not model.existFrame(f):
            raise ValueError(f"contact frame {f!r} is not in the model")
        fr = model.frames[model.getFrameId(f)]
        frames_of.setdefault(fr.parentJoint, []).append(fr)

    lo, hi = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
    lines: list[str] = []

    def body(j, indent):
        pad = " " * indent
        M = model.jointPlacements[j]
        inertia = model.inertias[j]
        kind, axis = _joint_axis(model.joints[j])
        iq = model.joints[j].idx_q
        Ic = np.array(inertia.inertia)
        mass = max(float(inertia.mass), 1e-6)
        lines.append(
            f'{pad}<body name="{_attr(model.names[j])}" pos="{_fmt(M.translation)}" '
            f'quat="{_fmt(_quat(M.rotation))}">'
        )
        lines.append(
            f'{pad}  <inertial pos="{_fmt(inertia.lever)}" mass="{mass!r}" fullinertia="'
            f'{_fmt([Ic[0, 0], Ic[1, 1], Ic[2, 2], Ic[0, 1], Ic[0, 2], Ic[1, 2]])}"/>'
        )
        if kind == "free":  # a free-flying base: pinocchio's root_joint
            lines.append(f'{pad}  <freejoint name="{_attr(model.names[j])}"/>')
        else:
            rng = ""
            if abs(lo[iq]) < UNBOUNDED and abs(hi[iq]) < UNBOUNDED and hi[iq] > lo[iq]:
                rng = (
                    f' limited="true" range="{float(lo[iq])!r} {float(hi[iq])!r}" '
                    f'solreflimit="{sr}"'
                )
            lines.append(
                f'{pad}  <joint name="{_attr(model.names[j])}" type="{kind}" '
                f'axis="{_fmt(axis)}"{rng}/>'
            )
        for fr in frames_of.get(j, []):
            p = _fmt(fr.placement.translation)
            lines.append(
                f'{pad}  <site name="{_attr(fr.name)}" pos="{p}" size="{max(r, 1e-3)!r}"/>'
            )
            lines.append(
                f'{pad}  <geom name="{_attr(fr.name)}" type="sphere" pos="{p}" size="{r!r}" '
                f'friction="{friction!r} 0.005 0.0001" condim="3" solref="{sr}" '
                f'contype="1" conaffinity="1" mass="0"/>'
            )
        for c in children.get(j, []):
            body(c, indent + 2)
        lines.append(f"{pad}</body>")

    g = float(terrain.get("ground_height", 0.0))
    world = [
        f'    <geom name="ground" type="plane" pos="0 0 {g - r!r}" size="0 0 1" '
        f'friction="{friction!r} 0.005 0.0001" solref="{sr}" contype="1" conaffinity="1"/>'
    ]
    for i, b in enumerate(terrain.get("boxes", [])):
        bmin, bmax = np.array(b["min"], float), np.array(b["max"], float)
        bmin = np.array([bmin[0] + r, bmin[1] + r, min(bmin[2], g) - r])
        bmax = bmax - r
        if np.any(bmax <= bmin):
            raise ValueError(f"box {i} is thinner than twice the foot radius {r}")
        c, s = 0.5 * (bmin + bmax), 0.5 * (bmax - bmin)
        world.append(
            f'    <geom name="box{i}" type="box" pos="{_fmt(c)}" size="{_fmt(s)}" '
            f'friction="{friction!r} 0.005 0.0001" solref="{sr}" contype="1" conaffinity="1"/>'
        )
    for c in children.get(0, []):
        body(c, 4)
    actuators = []
    eff = np.array(model.effortLimit)
    for j in range(1, model.njoints):
        iv = model.joints[j].idx_v
        if model.joints[j].nv == 1 and eff[iv] > 0:
            actuators.append(
                f'    <motor name="{_attr(model.names[j])}" '
                f'joint="{_attr(model.names[j])}" gear="1" '
                f'ctrllimited="true" ctrlrange="{-float(eff[iv])!r} {float(eff[iv])!r}"/>'
            )
    gvec = _fmt(model.gravity.linear)
    return "\n".join(
        [
            f'<mujoco model="{_attr(name)}">',
            '  <compiler angle="radian" autolimits="true"/>',
            f'  <option timestep="{timestep!r}" gravity="{gvec}" integrator="{integrator}" '
            'cone="elliptic"/>',
            "  <worldbody>",
            *world,
            *lines,
            "  </worldbody>",
            "  <actuator>",
            *actuators,
            "  </actuator>",
            "</mujoco>",
            "",
        ]
    )
