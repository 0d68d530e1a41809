"""Independent physics check of a plan against pinocchio and the exact terrain.

:func:`check_plan` re-evaluates an exported :class:`~cimp.core.plan.Plan` (backward Euler
or midpoint, with that transcription's residuals) with pinocchio's own algorithms
(``rnea`` with external forces, ``framesForwardKinematics``, ``difference``,
``integrate``) and a numpy evaluation of the exact terrain
(:func:`~cimp.core.geometry.terrain_distance`). It shares no code with the casadi
models that produced the plan (it imports no casadi at all), so a plan that passes is
physically consistent whatever the planner did.

The check judges with its own limits (:class:`Tolerances`: defaults, or ``cimp check DIR
--tol NAME=VALUE``), never with the plan's: the plan's ``eps`` and ``friction`` are
reported and may only tighten the complementarity / slip limit and the friction cone,
never loosen them. A plan that breaks the ``plan.json`` contract, or does not fit the
model it is checked against, raises :class:`~cimp.core.errors.PlanFormatError`.
"""

from __future__ import annotations

import numbers
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from cimp.core.errors import ConfigError, ModelError, PlanFormatError
from cimp.core.geometry import FACES, axis_vector, terrain_distance
from cimp.core.plan import Plan
from cimp.dynamics.numeric import external_forces

#: limits beyond this magnitude mean none (pinocchio puts +-max float on free-flyers)
_UNBOUNDED = 1e10


def _declared_normal(track, k: int):
    """Outward normal of the exact face a plan names as carrying the force at knot ``k``
    (``"ground"``, ``"box<i>.<face>"``), or None when it names none or an unknown one."""
    names = getattr(track, "surface", None)
    if not names or k >= len(names) or not names[k]:
        return None
    name = names[k]
    if name == "ground":
        return axis_vector(2, 1)
    face = name.split(".", 1)[1] if name.startswith("box") and "." in name else None
    for fname, axis, sign in FACES:
        if fname == face:
            return axis_vector(axis, sign)
    return None


@dataclass
class Tolerances:
    """Limits of :func:`check_plan`; all overridable by keyword (and on the command line,
    ``cimp check DIR --tol NAME=VALUE``).

    The complementarity and slip limits are ``min(plan.eps, eps * m g) + complementarity``
    (``+ slip``) in N m, with ``m g`` the weight of the model checked against: the plan's
    ``eps`` can tighten the check's relaxation ``eps`` (body-weight metres; the default
    1e-4 is the shipped relaxations' final eps) but never loosen it. Likewise the friction
    cone uses ``min(plan.friction, friction_coefficient)``. ``limits`` is relative to
    ``max(|limit|, 1)`` of each joint limit.
    """

    dynamics: float = 1e-6  #: N or N m, generalized force residual
    kinematics: float = 1e-8  #: m or rad
    contact_position: float = 1e-6  #: m
    penetration: float = 1e-6  #: m
    #: body-weight metres: the largest force x gap (and force x slip) product the check
    #: allows, times the model's m g (the shipped relaxations end at eps <= 1e-4)
    eps: float = 1e-4
    complementarity: float = 1e-6  #: N m, on top of the eps limit
    slip: float = 1e-6  #: N m, on top of the eps limit
    #: the largest Coulomb coefficient the check accepts from a plan
    friction_coefficient: float = 1.0
    friction: float = 1e-6  #: N
    #: gap (m) below which a contact counts as closed for the friction and sign checks
    #: (an open contact's force is bounded by the complementarity row instead)
    contact_gap: float = 1e-3
    #: forces below this (N; 1e-5 body weights of HyL) are numerical zeros of an interior-point
    #: solve and are not judged by the friction and sign checks
    force_floor: float = 1e-3
    negative_normal_force: float = 1e-6  #: N
    limits: float = 1e-6  #: relative
    time: float = 1e-9  #: s, of ``t[k] - k h``
    #: m: a plan not in equilibrium at knot 0 (``initial_equilibrium: false``) that starts
    #: at rest must start with every contact point at least this far off the terrain
    initial_gap: float = 1e-6

    @classmethod
    def parse(cls, items) -> Tolerances:
        """Tolerances from ``NAME=VALUE`` strings (the ``--tol`` options of ``cimp check``);
        unnamed fields keep their defaults.

        Raises
        ------
        ConfigError
            For an unknown name, or a value that is not a number >= 0.
        """
        import dataclasses

        names = [f.name for f in dataclasses.fields(cls)]
        values = {}
        for item in items or []:
            name, sep, raw = str(item).partition("=")
            name = name.strip()
            if not sep:
                raise ConfigError("--tol", "expected NAME=VALUE", value=item)
            if name not in names:
                raise ConfigError(f"--tol {name}", "unknown tolerance", choices=names)
            try:
                value = float(raw)
            except ValueError:
                raise ConfigError(f"--tol {name}", "expected a number", value=raw) from None
            if not value >= 0.0:  # NaN fails too
                raise ConfigError(f"--tol {name}", "expected a number >= 0", value=raw)
            values[name] = value
        return cls(**values)


@dataclass
class CheckItem:
    """One checked quantity: its worst ``value`` over the knots, the ``limit`` it must not
    exceed, the ``knot`` (index into ``plan.t``, None when nothing was evaluated) and
    ``where`` it occurs (joint or contact frame)."""

    name: str
    value: float
    limit: float
    unit: str
    knot: int | None = None
    where: str = ""

    @property
    def passed(self) -> bool:
        """True when the value is finite and within its limit."""
        return bool(np.isfinite(self.value) and self.value <= self.limit)


@dataclass
class CheckReport:
    """Result of :func:`check_plan`: one :class:`CheckItem` per quantity, plus notes."""

    items: dict[str, CheckItem]
    notes: list[str] = field(default_factory=list)
    #: the relaxation behind the complementarity and slip limits (N m): the plan's
    #: ``eps``, the check's (``Tolerances.eps`` times m g) and the one used (the smaller)
    eps: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """True when every quantity is within its limit."""
        return all(item.passed for item in self.items.values())

    def __getitem__(self, name: str) -> CheckItem:
        return self.items[name]

    def failed(self) -> list[str]:
        """Names of the quantities over their limit."""
        return [name for name, item in self.items.items() if not item.passed]

    def to_dict(self) -> dict:
        """JSON-friendly dictionary (non-finite numbers become None)."""
        num = lambda x: float(x) if x is not None and np.isfinite(x) else None
        return {
            "passed": self.passed,
            "notes": list(self.notes),
            "eps": {k: num(v) for k, v in self.eps.items()},
            "quantities": {
                name: {
                    **asdict(item),
                    "value": num(item.value),
                    "limit": num(item.limit),
                    "passed": item.passed,
                }
                for name, item in self.items.items()
            },
        }

    def table(self) -> str:
        """Aligned text table, one row per quantity, with a PASS/FAIL column."""
        head = ("quantity", "value", "limit", "unit", "knot", "where", "status")
        rows = [
            (
                i.name,
                f"{i.value:.3e}",
                f"{i.limit:.3e}",
                i.unit,
                "-" if i.knot is None else str(i.knot),
                i.where or "-",
                "PASS" if i.passed else "FAIL",
            )
            for i in self.items.values()
        ]
        widths = [max(len(r[c]) for r in [head, *rows]) for c in range(len(head))]
        line = lambda r: "  ".join(
            s.rjust(w) if c in (1, 2, 4) else s.ljust(w) for c, (s, w) in enumerate(zip(r, widths))
        ).rstrip()
        out = [
            line(head),
            "  ".join("-" * w for w in widths),
            *map(line, rows),
            f"overall: {'PASS' if self.passed else 'FAIL'}",
        ]
        if self.eps:
            e = self.eps
            out.append(
                f"eps: {e['used']:.4g} N m (the smaller of the plan's {e['plan']:.4g} and the "
                f"check's {e['check']:.4g})"
            )
        return "\n".join(out + [f"note: {n}" for n in self.notes])

    def __str__(self) -> str:
        return self.table()


class _BackwardEuler:
    """Backward Euler's residuals: the model at the interval's end knot, ``dq = h v[k]``."""

    @staticmethod
    def dynamics_point(model, q_prev, v_prev, q, v, h):
        """Configuration and velocity at which the interval's dynamics hold."""
        return q, v

    @staticmethod
    def mean_v(v_prev, v):
        """The velocity whose ``h`` multiple is the interval's ``difference(q[k-1], q[k])``."""
        return v


class _Midpoint:
    """The midpoint scheme's residuals (:mod:`cimp.transcriptions.midpoint`): the model at
    the constant-acceleration curve's midpoint, ``dq = h (v[k-1] + v[k]) / 2``."""

    @staticmethod
    def dynamics_point(model, q_prev, v_prev, q, v, h):
        """``integrate(q[k-1], h (3 v[k-1] + v[k]) / 8)`` and ``(v[k-1] + v[k]) / 2``."""
        import pinocchio as pin

        q_mid = np.array(pin.integrate(model, q_prev, h * (0.375 * v_prev + 0.125 * v)))
        return q_mid, 0.5 * (v_prev + v)

    @staticmethod
    def mean_v(v_prev, v):
        """The trapezoid's mean velocity."""
        return 0.5 * (v_prev + v)


#: the transcriptions the check knows, by the name a plan states
TRANSCRIPTIONS = {"backward_euler": _BackwardEuler, "midpoint": _Midpoint}


def _load_model(model_path, root_joint=None):
    import pinocchio as pin

    if isinstance(model_path, pin.Model):
        return model_path
    path = Path(model_path)
    if not path.is_file():
        raise ModelError(
            f"{path} is missing: the check needs the exact model written beside plan.json"
        )
    import xml.etree.ElementTree as ET

    try:  # refuse what is not URDF before pinocchio's parser prints its own errors
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ModelError(f"{path} is not a URDF pinocchio can read: {exc}") from None
    if root.tag != "robot":
        raise ModelError(
            f"{path} is not a URDF pinocchio can read: its root element is <{root.tag}>, "
            "expected <robot>"
        )
    if root_joint not in (None, "free_flyer"):
        raise PlanFormatError(f"root_joint {root_joint!r} is not supported (free_flyer or none)")
    try:
        if root_joint == "free_flyer":
            model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        else:
            model = pin.buildModelFromUrdf(str(path))
    except Exception as exc:  # pinocchio raises ValueError / RuntimeError on a bad file
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise ModelError(f"{path} is not a URDF pinocchio can read: {first}") from None
    # names are written into generated files (the simulator's MJCF): no markup in them
    for name in [*model.names, *(f.name for f in model.frames)]:
        if any(c in name for c in "<>&\"'\n"):
            raise ModelError(f"{path}: the name {name!r} contains markup characters")
    return model


def load_checked(path) -> tuple[Plan, Path]:
    """The plan in ``path`` (a plan directory or its ``plan.json``) and the path of the
    ``model.urdf`` beside it, as ``cimp check`` and ``cimp simulate`` read them.

    Raises
    ------
    PlanFormatError
        The plan file is missing or breaks the ``plan.json`` contract.
    ModelError
        ``model.urdf`` is missing.
    """
    path = Path(path)
    plan = Plan.load(path)
    model = (path if path.is_dir() else path.parent) / "model.urdf"
    if not model.is_file():
        raise ModelError(
            f"{model} is missing: the plan needs the exact model written beside plan.json"
        )
    return plan, model


def check_plan(plan: Plan, model_path, *, tolerances: Tolerances | None = None) -> CheckReport:
    """Check a plan against pinocchio and the exact terrain, with the residuals of the
    transcription it states (``plan.transcription``: ``backward_euler`` or ``midpoint``).

    For k = 1..N, ``a[k] = (v[k] - v[k-1]) / h``. Backward Euler: ``q[k]`` must equal
    ``integrate(q[k-1], h v[k])`` and the dynamics hold at ``(q[k], v[k])``. Midpoint:
    ``q[k] = integrate(q[k-1], h (v[k-1] + v[k]) / 2)`` and the dynamics hold at the
    constant-acceleration curve's midpoint ``q_mid = integrate(q[k-1], h (3 v[k-1] + v[k])
    / 8)``, ``v_mid = (v[k-1] + v[k]) / 2``, with the forces of knot k applied at the
    contact frames of ``q_mid``. Knot 0 is the initial state in equilibrium (``a[0] = 0``).
    Contact forces (world frame) act at the world positions of the contact frames given by
    forward kinematics at ``q[k]``; normals, gaps and tangent planes are those of the
    nearest terrain face (:func:`terrain_distance`) at that position.

    Quantities (each the worst over the knots):

    * ``dynamics`` (N, N m): max-abs entry of ``rnea(q, v, a, f_ext) - S^T tau``, knots 0..N;
      when ``tau`` is all NaN (a centroidal-phase plan) only the unactuated rows.
    * ``kinematics`` (m, rad): max-abs entry of ``difference(q[k-1], q[k]) - h v[k]``
      (midpoint: ``- h (v[k-1] + v[k]) / 2``)
      (``q[k] = integrate(q[k-1], h v[k])`` on the configuration manifold, so ``nq != nv``
      is fine); for a free-flying base (``plan.root_joint``) also ``| ||quat|| - 1 |``.
    * ``contact_position`` (m): distance between the FK and the plan's contact positions.
    * ``penetration`` (m): ``max(0, -distance)``.
    * ``complementarity`` (N m): ``max(f_n, 0) * max(distance, 0)``; ``n`` is the normal of
      the exact face the plan names as carrying the force (``contacts[frame].surface``), else
      of the nearest face. Limit ``min(plan.eps, tol.eps * m g) + tol.complementarity``.
    * ``slip`` (N m): ``max(f_n[k], 0)`` times the tangential displacement of the contact
      point from knot k-1 to k; limit as complementarity's (with ``tol.slip``).
    * ``friction`` (N): ``max(0, |f_t| - mu f_n)``,
      ``mu = min(plan.friction, tol.friction_coefficient)``.
    * ``negative_normal_force`` (N): ``max(0, -f_n)``.
    * ``position_limits`` (all coordinates), ``velocity_limits`` and ``torque_limits``
      (actuated joints): the violation of the model's limits divided by
      ``max(|limit|, 1)`` of the violated limit; position limits beyond 1e10 and velocity or
      effort limits of 0 mean none.
    * ``torques`` (entries): the number of non-finite ``tau`` entries of a plan whose
      ``dynamics`` is ``full`` (limit 0). A plan of another model with an all-``NaN`` ``tau``
      (a centroidal phase) is checked on the unactuated rows only.
    * ``time_grid`` (s): ``max |t[k] - k h|``.
    * ``initial_contact`` (frames): for a plan not in equilibrium at knot 0 that starts at
      rest (``v[0] = 0``), the number of contact frames closer than ``tol.initial_gap`` to
      the terrain at knot 0 (limit 0): a robot at rest on the terrain is in equilibrium
      there, so its knot-0 torques and forces are judged. A moving start (``v[0] != 0``,
      a state measured in mid-motion such as a closed-loop replan's) may touch the
      terrain: knot 0 is its initial condition, and the first interval is judged at
      knot 1 with the forces of knot 1.

    Parameters
    ----------
    plan : Plan
        The plan; ``plan.joint_names`` must be the model's joints in order.
    model_path : str, Path or pinocchio.Model
        URDF of the exact model the plan was made for (or the model itself); with
        ``plan.root_joint == "free_flyer"`` pinocchio adds the free-flyer root joint.
    tolerances : Tolerances, optional
        Limits; defaults to :class:`Tolerances`.

    Returns
    -------
    CheckReport

    Raises
    ------
    PlanFormatError
        The plan cannot be checked: another transcription, a non-positive or non-finite
        ``h`` or ``eps``, arrays whose shapes do not fit the model, joints or contact
        frames the model does not have.
    ModelError
        ``model_path`` is missing or not a URDF pinocchio can read.
    """
    import pinocchio as pin

    if plan.transcription not in TRANSCRIPTIONS:
        raise PlanFormatError(
            f"transcription {plan.transcription!r} cannot be checked; valid: "
            f"{', '.join(TRANSCRIPTIONS)}"
        )
    scheme = TRANSCRIPTIONS[plan.transcription]
    tol = tolerances or Tolerances()
    for key in ("h", "eps", "friction"):
        value = getattr(plan, key)
        if (
            not isinstance(value, numbers.Real)
            or isinstance(value, bool)
            or not np.isfinite(value)
            or value < 0
        ):
            raise PlanFormatError(f"{key} must be a finite number >= 0 (got {value!r})")
    if not plan.h > 0:
        raise PlanFormatError(f"h must be > 0 (got {plan.h!r})")
    model = _load_model(model_path, plan.root_joint)
    data = model.createData()
    names = list(model.names)[1:]
    # a free-flying base is named by plan.root_joint; joint_names are the joints after it
    listed = names[1:] if plan.root_joint is not None else names
    if list(plan.joint_names) != listed:
        raise PlanFormatError(
            f"plan joints {list(plan.joint_names)} differ from the model's {listed}"
        )
    Q, V, tau, h, N = (
        np.asarray(plan.q, float),
        np.asarray(plan.v, float),
        np.asarray(plan.tau, float),
        float(plan.h),
        plan.N,
    )
    T = np.asarray(plan.t, float)
    if T.shape != (N + 1,) or N < 1:
        raise PlanFormatError(f"t has shape {T.shape}, expected at least 2 knot times")
    if Q.shape != (N + 1, model.nq) or V.shape != (N + 1, model.nv):
        raise PlanFormatError(
            f"q {Q.shape} / v {V.shape} do not match N + 1 = {N + 1} knots and "
            f"nq, nv = {model.nq}, {model.nv} of the model"
        )
    unknown = [j for j in plan.actuated_joints if not model.existJointName(j)]
    if unknown:
        raise PlanFormatError(f"actuated joints {unknown} are not in the model")
    if tau.shape != (N + 1, len(plan.actuated_joints)):
        raise PlanFormatError(
            f"tau {tau.shape} does not match N + 1 = {N + 1} knots and "
            f"{len(plan.actuated_joints)} actuated joints"
        )
    weight = float(pin.computeTotalMass(model) * np.linalg.norm(model.gravity.linear))
    check_eps = tol.eps * weight
    eps = min(float(plan.eps), check_eps)
    mu = min(float(plan.friction), tol.friction_coefficient)
    v_labels = [
        n if j.nv == 1 else f"{n}.{i}"
        for n, j in zip(names, list(model.joints)[1:])
        for i in range(j.nv)
    ]
    act = [model.joints[model.getJointId(j)].idx_v for j in plan.actuated_joints]
    S = np.zeros((len(act), model.nv))
    S[range(len(act)), act] = 1.0
    full = plan.dynamics == "full"
    centroidal = not full and bool(np.all(np.isnan(tau)))
    rows = [i for i in range(model.nv) if i not in act] if centroidal else list(range(model.nv))
    frames = {}
    for name, track in plan.contacts.items():
        if not model.existFrame(name):
            raise PlanFormatError(f"contact frame {name!r} is not in the model")
        for key in ("force", "position"):
            if np.shape(getattr(track, key)) != (N + 1, 3):
                raise PlanFormatError(
                    f"contacts.{name}.{key} has shape {np.shape(getattr(track, key))}, "
                    f"expected ({N + 1}, 3)"
                )
        fid = model.getFrameId(name)
        frames[name] = (fid, model.frames[fid].parentJoint)

    worst: dict[str, tuple[float, int | None, str]] = {}

    def bump(key, value, knot, where=""):
        value, cur = float(value), worst.get(key)
        if cur is None or (np.isnan(value) and not np.isnan(cur[0])) or value > cur[0]:
            worst[key] = (value, knot, where)

    def limit_violation(key, x, lo, hi, labels, knot):
        lo, hi = (
            np.where(np.abs(lo) > _UNBOUNDED, -np.inf, lo),
            np.where(np.abs(hi) > _UNBOUNDED, np.inf, hi),
        )
        with np.errstate(invalid="ignore"):
            viol = np.maximum(
                np.nan_to_num((lo - x) / np.maximum(np.abs(lo), 1.0), nan=0.0, neginf=0.0),
                np.nan_to_num((x - hi) / np.maximum(np.abs(hi), 1.0), nan=0.0, neginf=0.0),
            )
        viol = np.where(np.isnan(x), np.nan, np.maximum(viol, 0.0))
        if viol.size:
            i = int(np.argmax(np.nan_to_num(viol, nan=np.inf)))
            bump(key, viol[i], knot, labels[i])

    q_labels = [
        n if j.nq == 1 else f"{n}.{i}"
        for n, j in zip(names, list(model.joints)[1:])
        for i in range(j.nq)
    ]
    act_labels = list(plan.actuated_joints)
    vmax, tmax = (
        np.where(lim > 0, lim, np.inf)
        for lim in (np.array(model.velocityLimit)[act], np.array(model.effortLimit)[act])
    )
    no_lower = np.full(len(act), -np.inf)
    previous = {}
    touching = []  # contact frames on the terrain at knot 0 of a plan not in equilibrium
    at_rest_unbalanced = not plan.initial_equilibrium and not np.any(np.asarray(V[0]) != 0.0)
    for k in range(N + 1):
        q, v = Q[k], V[k]
        a = np.zeros(model.nv) if k == 0 else (V[k] - V[k - 1]) / h
        pin.framesForwardKinematics(model, data, q)
        fext = external_forces(
            model, data, {name: track.force[k] for name, track in plan.contacts.items()}
        )
        for name, track in plan.contacts.items():
            fid, jid = frames[name]
            p = np.array(data.oMf[fid].translation)
            f = np.asarray(track.force[k], float)
            bump(
                "contact_position",
                np.linalg.norm(p - np.asarray(track.position[k], float)),
                k,
                name,
            )
            dist, _, n = terrain_distance(plan.terrain, p)
            declared = _declared_normal(track, k)
            if declared is not None:  # the plan names the face carrying the force
                n = declared
            fn = float(f @ n)
            bump("penetration", max(0.0, -dist), k, name)
            bump("complementarity", max(fn, 0.0) * max(dist, 0.0), k, name)
            if k == 0 and at_rest_unbalanced and not dist >= tol.initial_gap:
                touching.append(name)
            if dist <= tol.contact_gap and np.linalg.norm(f) > tol.force_floor:
                # a closed contact carrying force: the force must lie in the cone
                bump("friction", max(0.0, np.linalg.norm(f - fn * n) - mu * fn), k, name)
                bump("negative_normal_force", max(0.0, -fn), k, name)
            if k > 0:
                dp = p - previous[name]
                bump("slip", max(fn, 0.0) * np.linalg.norm(dp - (dp @ n) * n), k, name)
            previous[name] = p
        if k > 0:  # the interval (t[k-1], t[k]]: where the scheme evaluates the model
            qd, vd = scheme.dynamics_point(model, Q[k - 1], V[k - 1], q, v, h)
            if qd is not q:
                pin.framesForwardKinematics(model, data, qd)
                fext = external_forces(
                    model, data, {name: tr.force[k] for name, tr in plan.contacts.items()}
                )
        else:
            qd, vd = q, v
        residual = np.array(pin.rnea(model, data, qd, vd, a, fext))
        if not centroidal:
            residual = residual - S.T @ tau[k]
        r = np.abs(residual[rows]) if (k > 0 or plan.initial_equilibrium) else np.zeros(0)
        if r.size:
            i = int(np.argmax(r))
            bump("dynamics", r[i], k, v_labels[rows[i]])
        if k > 0:
            e = np.abs(
                np.array(pin.difference(model, Q[k - 1], q)) - h * scheme.mean_v(V[k - 1], v)
            )
            i = int(np.argmax(e))
            bump("kinematics", e[i], k, v_labels[i])
        if plan.root_joint is not None:  # the base quaternion must stay a unit quaternion
            bump("kinematics", abs(np.linalg.norm(q[3:7]) - 1.0), k, f"{names[0]}.quaternion")
        limit_violation(
            "position_limits",
            q,
            np.array(model.lowerPositionLimit),
            np.array(model.upperPositionLimit),
            q_labels,
            k,
        )
        limit_violation("velocity_limits", np.abs(v[act]), no_lower, vmax, act_labels, k)
        if not centroidal:
            limit_violation("torque_limits", np.abs(tau[k]), no_lower, tmax, act_labels, k)

    if full:
        bad = ~np.isfinite(tau)
        if bad.any():
            k, j = np.argwhere(bad)[0]
            worst["torques"] = (float(bad.sum()), int(k), act_labels[j])
    if touching:
        worst["initial_contact"] = (float(len(touching)), 0, ", ".join(touching))
    with np.errstate(invalid="ignore"):
        grid = np.abs(T - h * np.arange(N + 1))
    i = int(np.argmax(np.nan_to_num(grid, nan=np.inf)))
    worst["time_grid"] = (float(grid[i]), i, "")
    spec = {
        "dynamics": ("N, N m", tol.dynamics),
        "kinematics": ("m, rad", tol.kinematics),
        "contact_position": ("m", tol.contact_position),
        "penetration": ("m", tol.penetration),
        "complementarity": ("N m", eps + tol.complementarity),
        "slip": ("N m", eps + tol.slip),
        "friction": ("N", tol.friction),
        "negative_normal_force": ("N", tol.negative_normal_force),
        "position_limits": ("rel", tol.limits),
        "velocity_limits": ("rel", tol.limits),
        "torque_limits": ("rel", tol.limits),
        "torques": ("entries", 0.0),
        "time_grid": ("s", tol.time),
        "initial_contact": ("frames", 0.0),
    }
    items = {}
    for key, (unit, limit) in spec.items():
        value, knot, where = worst.get(key, (0.0, None, ""))
        items[key] = CheckItem(
            key, value, limit, unit, *((knot, where) if value != 0.0 else (None, ""))
        )
    notes = []
    if centroidal:
        notes.append(
            "tau is NaN (centroidal-phase plan): dynamics checks only the unactuated rows "
            f"({', '.join(v_labels[i] for i in rows) or 'none'}); torque limits are not checked"
        )
    if float(plan.friction) > tol.friction_coefficient:
        notes.append(
            f"the plan's friction {float(plan.friction):g} is above the check's ceiling "
            f"{tol.friction_coefficient:g}: the cone uses {mu:g}"
        )
    if not plan.contacts:
        notes.append("the plan has no contact frames")
    report = CheckReport(items, notes)
    report.eps = {"plan": float(plan.eps), "check": check_eps, "used": eps}
    return report


__all__ = ["CheckItem", "CheckReport", "Tolerances", "check_plan", "load_checked"]
