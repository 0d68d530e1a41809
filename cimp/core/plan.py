"""Plan: the result of a phase or a pipeline, and its file format.

A plan holds the knots of a trajectory on a uniform grid (``t`` has N+1 entries),
the contact forces and positions of every contact frame in the world frame, the
exact terrain it was planned against, the contact sequence it discovered and
metrics. :meth:`Plan.to_dict` / :meth:`Plan.from_dict` define ``plan.json``
(documented field by field in ``docs/plan-format.md``).

:meth:`Plan.from_dict` (and so :meth:`Plan.load`) validates every key of that contract
before building a plan (:func:`validate_plan_dict`): a missing key, a wrong type or shape,
a string where a number belongs, or a non-finite number in ``t``, ``q``, ``v``, the contact
forces and positions or the terrain raises :class:`~cimp.core.errors.PlanFormatError`
(``not a valid plan: <what>``) naming the key. ``tau`` may hold ``NaN`` (or ``null``):
"no torques", which the physics check judges.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cimp.core.errors import PlanFormatError
from cimp.core.interpolate import METHODS

SCHEMA_VERSION = 1

#: the transcriptions whose plans cimp can read, and the interpolation each states by
#: default (a plan without ``interpolation`` takes its transcription's; a plan without
#: ``transcription`` is backward Euler's, the only one older plans knew)
TRANSCRIPTIONS = {"backward_euler": "hermite", "midpoint": "hermite"}
#: the interpolations of :mod:`cimp.core.interpolate` a plan may state
INTERPOLATIONS = METHODS

#: keys every ``plan.json`` has (``N``, ``transcription``, ``interpolation``, ``task``,
#: ``solver``, ``contact_sequence``, ``metrics`` and ``root_joint`` are optional; other
#: keys are ignored)
REQUIRED_KEYS = (
    "schema_version",
    "robot",
    "joint_names",
    "actuated_joints",
    "dynamics",
    "h",
    "t",
    "q",
    "v",
    "tau",
    "contacts",
    "terrain",
    "eps",
    "friction",
    "initial_equilibrium",
)


def _kind(x) -> str:
    return "null" if x is None else type(x).__name__


def _is_number(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _number(d: dict, key: str, *, minimum=None, strict=False) -> float:
    x = d[key]
    if not _is_number(x):
        raise PlanFormatError(f"{key} must be a number (got {_kind(x)} {x!r})")
    if not math.isfinite(x):
        raise PlanFormatError(f"{key} must be finite (got {x!r})")
    if minimum is not None and (x <= minimum if strict else x < minimum):
        raise PlanFormatError(f"{key} must be {'>' if strict else '>='} {minimum} (got {x!r})")
    return float(x)


def _string(x, where: str) -> str:
    if not isinstance(x, str) or not x:
        raise PlanFormatError(f"{where} must be a non-empty string (got {_kind(x)} {x!r})")
    return x


def _strings(x, where: str) -> list[str]:
    if not isinstance(x, list):
        raise PlanFormatError(f"{where} must be a list of strings (got {_kind(x)})")
    for i, s in enumerate(x):
        _string(s, f"{where}[{i}]")
    if len(set(x)) != len(x):
        raise PlanFormatError(f"{where} has duplicate names")
    return list(x)


def _matrix(x, where: str, rows: int, cols: int | None, *, nan_ok: bool = False) -> np.ndarray:
    """``x`` as a (rows, cols) float array; every entry a finite number (or, with
    ``nan_ok``, NaN / null)."""
    if not isinstance(x, list):
        raise PlanFormatError(f"{where} must be a list of {rows} rows (got {_kind(x)})")
    if len(x) != rows:
        raise PlanFormatError(f"{where} has {len(x)} rows, expected {rows} (one per knot)")
    for k, row in enumerate(x):
        if not isinstance(row, list):
            raise PlanFormatError(f"{where}[{k}] must be a list of numbers (got {_kind(row)})")
        if cols is None:
            cols = len(row)
            if cols == 0:
                raise PlanFormatError(f"{where}[{k}] is empty")
        if len(row) != cols:
            raise PlanFormatError(f"{where}[{k}] has {len(row)} entries, expected {cols}")
        for j, e in enumerate(row):
            if e is None and nan_ok:
                continue
            if not _is_number(e):
                raise PlanFormatError(f"{where}[{k}][{j}] must be a number (got {_kind(e)} {e!r})")
            if not math.isfinite(e) and not (nan_ok and math.isnan(e)):
                raise PlanFormatError(
                    f"{where}[{k}][{j}] is {e!r}; "
                    + ("only finite numbers or NaN" if nan_ok else "only finite numbers")
                    + " are valid"
                )
    return np.array([[np.nan if e is None else e for e in row] for row in x], dtype=float)


def _vector3(x, where: str) -> np.ndarray:
    if not isinstance(x, list):
        raise PlanFormatError(f"{where} must be a list of 3 numbers (got {_kind(x)})")
    return _matrix([x], where, 1, 3)[0]


def _terrain_dict(x) -> dict:
    if not isinstance(x, dict):
        raise PlanFormatError(f"terrain must be an object (got {_kind(x)})")
    unknown = sorted(set(x) - {"ground_height", "boxes"})
    if unknown:
        raise PlanFormatError(f"terrain has unknown keys {unknown}; valid: ground_height, boxes")
    if "ground_height" not in x:
        raise PlanFormatError("terrain.ground_height is missing")
    g = x["ground_height"]
    if not _is_number(g) or not math.isfinite(g):
        raise PlanFormatError(f"terrain.ground_height must be a finite number (got {g!r})")
    boxes = x.get("boxes", [])
    if not isinstance(boxes, list):
        raise PlanFormatError(f"terrain.boxes must be a list (got {_kind(boxes)})")
    for i, b in enumerate(boxes):
        where = f"terrain.boxes[{i}]"
        if not isinstance(b, dict) or set(b) != {"min", "max"}:
            raise PlanFormatError(f"{where} must be an object with exactly min and max")
        lo, hi = _vector3(b["min"], f"{where}.min"), _vector3(b["max"], f"{where}.max")
        if not np.all(lo < hi):
            raise PlanFormatError(f"{where}: min {lo.tolist()} must be below max {hi.tolist()}")
    return x


_INTERVAL_KEYS = {"frame", "mode", "start", "end", "t_start", "t_end", "foothold", "surface"}


def _interval(x, where: str, n: int):
    if not isinstance(x, dict):
        raise PlanFormatError(f"{where} must be an object (got {_kind(x)})")
    missing = sorted(_INTERVAL_KEYS - {"foothold", "surface"} - set(x))
    unknown = sorted(set(x) - _INTERVAL_KEYS)
    if missing or unknown:
        raise PlanFormatError(
            f"{where}: " + (f"missing {missing}" if missing else f"unknown keys {unknown}")
        )
    _string(x["frame"], f"{where}.frame")
    if x["mode"] not in ("stance", "flight"):
        raise PlanFormatError(f"{where}.mode must be stance or flight (got {x['mode']!r})")
    for key in ("start", "end"):
        k = x[key]
        if not isinstance(k, int) or isinstance(k, bool) or not 0 <= k <= n:
            raise PlanFormatError(f"{where}.{key} must be a knot index 0..{n} (got {k!r})")
    for key in ("t_start", "t_end"):
        if not _is_number(x[key]) or not math.isfinite(x[key]):
            raise PlanFormatError(f"{where}.{key} must be a finite number (got {x[key]!r})")
    if x.get("foothold") is not None:
        _vector3(x["foothold"], f"{where}.foothold")
    if x.get("surface") is not None:
        _string(x["surface"], f"{where}.surface")
    return Interval(**x)


def validate_plan_dict(d) -> dict:
    """Check that ``d`` follows the ``plan.json`` contract (``docs/plan-format.md``) and
    return the arrays it holds, by key (``t``, ``q``, ``v``, ``tau``, ``contacts``, ...).

    Raises
    ------
    PlanFormatError
        ``not a valid plan: <what>``, naming the first offending key.
    """
    if not isinstance(d, dict):
        raise PlanFormatError(f"the file must hold a JSON object (got {_kind(d)})")
    missing = [k for k in REQUIRED_KEYS if k not in d]
    if missing:
        raise PlanFormatError(f"missing key{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
    version = d["schema_version"]
    if not isinstance(version, int) or isinstance(version, bool) or version != SCHEMA_VERSION:
        raise PlanFormatError(
            f"schema_version {version!r} is not supported (expected {SCHEMA_VERSION})"
        )
    for key in ("robot", "dynamics"):
        _string(d[key], key)
    transcription = _string(d.get("transcription", "backward_euler"), "transcription")
    if transcription not in TRANSCRIPTIONS:
        raise PlanFormatError(
            f"transcription {transcription!r} is unknown; valid: {', '.join(TRANSCRIPTIONS)}"
        )
    interpolation = _string(d.get("interpolation", TRANSCRIPTIONS[transcription]), "interpolation")
    if interpolation not in INTERPOLATIONS:
        raise PlanFormatError(
            f"interpolation {interpolation!r} is unknown; valid: {', '.join(INTERPOLATIONS)}"
        )
    joints = _strings(d["joint_names"], "joint_names")
    actuated = _strings(d["actuated_joints"], "actuated_joints")
    if not joints:
        raise PlanFormatError("joint_names is empty")
    stray = [j for j in actuated if j not in joints]
    if stray:
        raise PlanFormatError(f"actuated_joints {stray} are not in joint_names")
    h = _number(d, "h", minimum=0.0, strict=True)
    eps = _number(d, "eps", minimum=0.0)
    friction = _number(d, "friction", minimum=0.0)
    if not isinstance(d["initial_equilibrium"], bool):
        raise PlanFormatError(
            f"initial_equilibrium must be true or false (got {d['initial_equilibrium']!r})"
        )
    t = d["t"]
    if not isinstance(t, list) or len(t) < 2:
        raise PlanFormatError("t must be a list of at least 2 knot times")
    for k, x in enumerate(t):
        if not _is_number(x):
            raise PlanFormatError(f"t[{k}] must be a number (got {_kind(x)} {x!r})")
        if not math.isfinite(x):
            raise PlanFormatError(f"t[{k}] is {x!r}; only finite numbers are valid")
    t = np.array(t, dtype=float)
    n = len(t)
    if "N" in d and (not isinstance(d["N"], int) or isinstance(d["N"], bool) or d["N"] != n - 1):
        raise PlanFormatError(f"N = {d['N']!r} does not match len(t) - 1 = {n - 1}")
    v = _matrix(d["v"], "v", n, None)
    q = _matrix(d["q"], "q", n, None)
    if q.shape[1] < v.shape[1]:
        raise PlanFormatError(f"q has {q.shape[1]} columns, fewer than v's {v.shape[1]}")
    tau = _matrix(d["tau"], "tau", n, len(actuated), nan_ok=True) if actuated else np.zeros((n, 0))
    contacts = d["contacts"]
    if not isinstance(contacts, dict):
        raise PlanFormatError(f"contacts must be an object frame -> track (got {_kind(contacts)})")
    tracks = {}
    for frame, c in contacts.items():
        where = f"contacts.{frame}"
        if not isinstance(c, dict):
            raise PlanFormatError(f"{where} must be an object (got {_kind(c)})")
        for key in ("force", "position"):
            if key not in c:
                raise PlanFormatError(f"{where}.{key} is missing")
        unknown = sorted(set(c) - {"force", "position", "surface"})
        if unknown:
            raise PlanFormatError(f"{where} has unknown keys {unknown}")
        surface = c.get("surface")
        if surface is not None:
            if not isinstance(surface, list) or len(surface) != n:
                raise PlanFormatError(f"{where}.surface must be a list of {n} strings")
            bad = [i for i, s in enumerate(surface) if not isinstance(s, str)]
            if bad:
                raise PlanFormatError(f"{where}.surface[{bad[0]}] must be a string")
        tracks[frame] = ContactTrack(
            _matrix(c["force"], f"{where}.force", n, 3),
            _matrix(c["position"], f"{where}.position", n, 3),
            surface,
        )
    terrain = _terrain_dict(d["terrain"])
    for key, kind in (("task", dict), ("metrics", dict), ("solver", list)):
        if key in d and not isinstance(d[key], kind):
            raise PlanFormatError(f"{key} must be a{'n object' if kind is dict else ' list'}")
    if d.get("root_joint") is not None and d["root_joint"] != "free_flyer":
        raise PlanFormatError(f"root_joint must be null or 'free_flyer' (got {d['root_joint']!r})")
    seq = d.get("contact_sequence", [])
    if not isinstance(seq, list):
        raise PlanFormatError(f"contact_sequence must be a list (got {_kind(seq)})")
    intervals = [_interval(x, f"contact_sequence[{i}]", n - 1) for i, x in enumerate(seq)]
    return {
        "h": h,
        "eps": eps,
        "friction": friction,
        "t": t,
        "q": q,
        "v": v,
        "tau": tau,
        "contacts": tracks,
        "terrain": terrain,
        "contact_sequence": intervals,
    }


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
    #: how the knots are meant to be interpolated in time (:mod:`cimp.core.interpolate`);
    #: what :meth:`sample` and :meth:`resample_continuous` use when given no method
    interpolation: str = "hermite"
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
            "interpolation": self.interpolation,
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
        """Inverse of :meth:`to_dict`; validates ``d`` first (:func:`validate_plan_dict`,
        raises :class:`~cimp.core.errors.PlanFormatError`)."""
        a = validate_plan_dict(d)
        return cls(
            robot=d["robot"],
            joint_names=list(d["joint_names"]),
            actuated_joints=list(d["actuated_joints"]),
            h=a["h"],
            t=a["t"],
            q=a["q"],
            v=a["v"],
            tau=a["tau"],
            contacts=a["contacts"],
            terrain=a["terrain"],
            transcription=d.get("transcription", "backward_euler"),
            interpolation=d.get(
                "interpolation", TRANSCRIPTIONS[d.get("transcription", "backward_euler")]
            ),
            dynamics=d["dynamics"],
            task=d.get("task", {}),
            eps=a["eps"],
            friction=a["friction"],
            solver=d.get("solver", []),
            contact_sequence=a["contact_sequence"],
            metrics=d.get("metrics", {}),
            initial_equilibrium=d["initial_equilibrium"],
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
        """Read ``plan.json`` (a file, or a directory containing one).

        Raises :class:`~cimp.core.errors.PlanFormatError` (``not a valid plan: ...``) when
        there is no such file, it cannot be read or parsed as JSON (the message gives line
        and column), it repeats a key, or it breaks the contract (:meth:`from_dict`).
        """
        return cls.from_dict(read_plan_json(path))

    def sample(self, t: float, method: str | None = None) -> dict:
        """The plan at time ``t`` as a continuous trajectory: ``{q, v, tau, forces}``
        (see :mod:`cimp.core.interpolate`); ``method`` defaults to the plan's
        :attr:`interpolation`."""
        from cimp.core.interpolate import sample

        return sample(self, t, method)

    def resample_continuous(self, dt: float, method: str | None = None) -> dict:
        """The continuous trajectory sampled every ``dt`` s: a dict of arrays
        (see :func:`cimp.core.interpolate.resample`); ``method`` defaults to the plan's
        :attr:`interpolation`."""
        from cimp.core.interpolate import resample

        return resample(self, dt, method)


def read_plan_json(path: str | Path):
    """The parsed JSON of ``path`` (a ``plan.json`` or a directory holding one), with
    clean errors: :class:`~cimp.core.errors.PlanFormatError` for a missing, unreadable,
    empty, non-UTF-8 or malformed file and for a key given twice."""
    path = Path(path)
    if path.is_dir():
        path = path / "plan.json"
    if not path.exists():
        raise PlanFormatError(f"no plan file at {path}")
    if not path.is_file():
        raise PlanFormatError(f"{path} is not a file")
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise PlanFormatError(f"cannot read {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise PlanFormatError(f"{path} is not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise PlanFormatError(f"{path} is empty")

    def pairs(items):
        out = {}
        for key, value in items:
            if key in out:
                raise PlanFormatError(f"{path}: key {key!r} appears twice in one object")
            out[key] = value
        return out

    try:
        return json.loads(text, object_pairs_hook=pairs)
    except json.JSONDecodeError as exc:
        raise PlanFormatError(
            f"{path} is not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from None
    except RecursionError:
        raise PlanFormatError(f"{path} nests too deeply to be a plan") from None
