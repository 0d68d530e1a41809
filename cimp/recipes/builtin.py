"""Built-in recipes: ``single`` (the baseline), ``hierarchical`` (the paper's) and ``discovery``
(terrain-continuation exploration, then the exact terrain)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from cimp.core.component import Finite, NonNegative, Positive
from cimp.core.config import ComponentSpec, PhaseSpec
from cimp.core.recipe import Recipe
from cimp.core.relaxation import EpsSchedule


def _eps(value):
    return {"eps": value}


def _transcription():
    return ComponentSpec(kind="backward_euler")


class Single(Recipe):
    """One full-dynamics phase from the standing guess (the paper's baseline)."""

    class Config(Recipe.Config):
        eps: EpsSchedule = 1.0e-4
        """Relaxation eps (body-weight metres) or a continuation schedule."""
        relaxation: str = "scholtes"
        """Relaxation kind."""
        solver: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="ipopt"))
        """Solver of the phase."""
        transcription: ComponentSpec = Field(default_factory=lambda: _transcription())
        """Transcription of the phase (e.g. ``{kind: midpoint}``)."""

    def phases(self, terrain, context):
        c = self.config
        return [
            PhaseSpec(
                name="full",
                relaxation=ComponentSpec(kind=c.relaxation, params=_eps(c.eps)),
                solver=c.solver,
                transcription=c.transcription,
            )
        ]


class Hierarchical(Recipe):
    """The paper's scheme: a centroidal phase, then the full phase warm-started from it.

    The centroidal phase explores: it has no joint torques (only joint position and
    velocity limits), and — with ``relax_terrain`` — sees the terrain's relaxed variant
    (a step becomes a smooth ramp, :class:`~cimp.contacts.terrains.SmoothStepTerrain`)
    so that a foothold on a step top is reachable by sliding the foot up the ramp
    rather than by a combinatorial jump over an edge. The full phase then sees the
    exact terrain and starts from the centroidal plan (``centroidal_to_full``: q, v,
    forces; tau by inverse dynamics), solved with IPOPT's warm-start options.
    """

    class Config(Recipe.Config):
        centroidal_eps: EpsSchedule = 1.0e-4
        """eps (schedule) of the centroidal phase (body-weight metres)."""
        full_eps: EpsSchedule = 1.0e-4
        """eps (schedule) of the full phase."""
        relax_terrain: bool = True
        """Explore on the terrain's relaxed variant in the centroidal phase."""
        smoothing: Positive = 0.02
        """Edge smoothing of the relaxed terrain (m)."""
        solver: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="ipopt"))
        """Solver of both phases."""
        transcription: ComponentSpec = Field(default_factory=lambda: _transcription())
        """Transcription of the full phase (the centroidal phase stays backward Euler)."""

    def phases(self, terrain, context):
        c = self.config
        explore = None
        if c.relax_terrain:
            relaxed = terrain.exploration(c.smoothing)
            explore = ComponentSpec(**relaxed) if relaxed else None
        return [
            PhaseSpec(
                name="centroidal",
                dynamics=ComponentSpec(kind="centroidal"),
                relaxation=ComponentSpec(kind="scholtes", params=_eps(c.centroidal_eps)),
                solver=c.solver,
                terrain=explore,
            ),
            PhaseSpec(
                name="full",
                relaxation=ComponentSpec(kind="scholtes", params=_eps(c.full_eps)),
                solver=c.solver,
                warmstart=ComponentSpec(kind="centroidal_to_full"),
                transcription=c.transcription,
            ),
        ]


class ExplorationStage(BaseModel):
    """One centroidal exploration phase of :class:`Discovery`: the relaxed terrain it sees
    (``smooth_step`` parameters) and its eps schedule."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    smoothing: Positive = 0.1
    """Ramp width of the relaxed terrain (m); the narrowest width (see ``widen``)."""
    widen: NonNegative = 2.5
    """``logistic`` with an anchor: widen the ramp to ``widen`` times the distance from the
    anchor to the ramp centre when that is more than ``smoothing``. A logistic ramp's slope
    at the anchor (where an in-place exploring jump lands) falls off as ``exp(-4 d / w)``
    with that distance ``d``: a step further away pulls the exploring jump towards it only
    as strongly as a near one if the ramp widens with the distance. The default 2.5 leaves
    the 0.1 m ramp of the paper's steps (edge 0.125 m, ramp centre 3.6 cm in front of the
    standing foot) as it is and widens it for edges beyond ~0.13 m (measured on
    ``cimp robustness hyl-step10``, docs/sweeps.md). 0 keeps ``smoothing``."""
    shift: Finite = -0.02
    """Ramp centre relative to the edge (m)."""
    profile: Literal["smoothstep", "logistic"] = "logistic"
    """Ramp profile (see :class:`~cimp.contacts.terrains.SmoothStepTerrain`)."""
    anchor_x: Finite | None = None
    """``logistic``: x where the relaxed surface meets the ground (m); ``None`` takes the
    recipe's ``anchor_x``."""
    force_frame: Literal["surface", "vertical"] = "surface"
    """The contact force's frame on the relaxed surface (see
    :class:`~cimp.contacts.terrains.SmoothStepTerrain`): ``vertical`` holds the exploring
    push-off to the force bound and the cone of the exact ground."""
    eps: EpsSchedule = 1.0e-4
    """eps (schedule) of this phase (body-weight metres)."""
    posture_weight: NonNegative = 0.1
    """Running posture term of this phase's task (its ``posture_weight``, 1/(rad^2 s); only
    for a task that has one, e.g. ``jump``): a light pull towards the nominal posture at
    every knot while exploring. It raises the cost of standing tall on the ground, the
    local minimum next to the step top; the full phase then plans without it. 0 turns it
    off."""


class FullContinuation(BaseModel):
    """A second pass of the full phase through a relaxed terrain (:class:`Discovery`'s
    ``continuation``): the full-dynamics plan is re-solved on the terrain's relaxed variant
    (a ``smooth_step`` ramp of its own), then on the exact terrain again, both warm-started
    from the plan before them (``resample``) and with their own task parameters.

    On a box, the full phase can end with feet pressed against the box's front face: on
    the exact terrain a foot there has no gradient upwards. On the ramp, moving forward
    also moves up, so a task term that pulls the feet forward (e.g. the trunk task's
    terminal posture, ``task_params: {terminal_weight: 10}``) carries them onto the
    top; the exact pass then settles them on it."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    smoothing: Positive = 0.08
    """Ramp width of the relaxed terrain (m)."""
    shift: Finite = -0.02
    """Ramp centre relative to the edge (m)."""
    profile: Literal["smoothstep", "logistic"] = "smoothstep"
    """Ramp profile (see :class:`~cimp.contacts.terrains.SmoothStepTerrain`)."""
    task_params: dict[str, Any] = Field(default_factory=dict)
    """Task parameters of both passes (checked against the task's config when they run)."""


class Discovery(Recipe):
    """Foothold discovery: a sequence of centroidal phases on relaxed terrains, then the
    full phase on the exact terrain.

    Each exploration stage is a centroidal phase on the terrain's relaxed variant with
    its own ramp (width, position, profile) and eps schedule; the first starts from the
    standing guess, each later one from the previous plan (``same_structure``: the
    relaxed terrains share one NLP layout, so the primal-dual iterate carries over —
    terrain continuation). The full phase sees the exact terrain and starts from the last
    centroidal plan (``centroidal_to_full``). On a terrain without a relaxed variant the
    stages run on the exact terrain.

    The default is one stage on a ``logistic`` ramp 0.1 m wide centred 2 cm in front of
    the edge, anchored at the standing foot: the relaxed surface meets the ground exactly
    under the initial foot, lies slightly below it behind and rises everywhere in front,
    so wherever the exploring jump lands (an in-place jump lands behind the initial foot)
    a landing further forward is higher and the cost has a gradient towards the step
    top. A compact ramp (``smoothstep``, flat away from the edge) gives no such gradient
    at the landing point of an in-place jump.
    """

    class Config(Recipe.Config):
        stages: list[ExplorationStage] = Field(
            default_factory=lambda: [ExplorationStage()], min_length=1
        )
        """The centroidal exploration phases, in order."""
        anchor_x: Finite | None = None
        """x (m) where a ``logistic`` relaxed surface meets the ground exactly; ``None`` takes
        the initial contact point (the front-most one), since the initial knot is fixed and
        in contact. When the initial contacts differ in x (a quadruped) the relaxed surface
        is also clamped to the ground behind the anchor (``clamp``), so every initial
        contact starts exactly on it: the hind feet would otherwise stand above it, their
        fixed first knot unable to carry weight."""
        stage_warmstart: Literal["same_structure", "resample"] = "same_structure"
        """Warm start between exploration stages."""
        full_eps: EpsSchedule = 1.0e-4
        """eps (schedule) of the full phase (body-weight metres). A schedule such as
        ``[1.0e-4, 1.0e-5, 1.0e-6]`` shrinks the small forces the relaxation lets act at a
        distance in flight (about eps / gap), at ~80 more iterations."""
        solver: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="ipopt"))
        """Solver of every phase."""
        transcription: ComponentSpec = Field(default_factory=lambda: _transcription())
        """Transcription of the full phases (e.g. ``{kind: midpoint, params:
        {clearance_samples: 1}}``); the centroidal exploration stays backward Euler."""
        continuation: FullContinuation | None = None
        """If set, after the full phase: the full plan re-solved on a relaxed terrain, then
        on the exact one (:class:`FullContinuation`)."""
        refine_h: Positive | None = None
        """If set, a last full phase on a fine grid of this step (s) over the same horizon,
        warm-started by ``resample``: contact constraints then hold every ``refine_h``, so
        the foot cannot cut a box corner between coarse knots."""

    def phases(self, terrain, context):
        c = self.config
        out = []
        for i, st in enumerate(c.stages):
            relaxed = terrain.exploration(st.smoothing)
            explore = None
            if relaxed:
                anchor = st.anchor_x if st.anchor_x is not None else c.anchor_x
                xs = [p[0] for p in context.initial_contacts.values()]
                if anchor is None and xs:
                    anchor = max(xs)
                logistic = st.profile == "logistic"
                if logistic and anchor is not None and st.widen > 0:
                    distance = relaxed["params"].get("edge_x", anchor) + st.shift - anchor
                    relaxed = {
                        **relaxed,
                        "params": {
                            **relaxed["params"],
                            "smoothing": max(st.smoothing, st.widen * distance),
                        },
                    }
                extra = {
                    "shift": st.shift,
                    "profile": st.profile,
                    "anchor_x": anchor if logistic else None,
                    "clamp": bool(logistic and xs and max(xs) - min(xs) > 1e-6),
                }
                if st.force_frame != "surface":  # the default is the terrain's own
                    extra["force_frame"] = st.force_frame
                explore = ComponentSpec(kind=relaxed["kind"], params={**relaxed["params"], **extra})
            warm = ComponentSpec(kind="standing" if i == 0 else c.stage_warmstart)
            out.append(
                PhaseSpec(
                    name=f"centroidal{i}" if len(c.stages) > 1 else "centroidal",
                    dynamics=ComponentSpec(kind="centroidal"),
                    relaxation=ComponentSpec(kind="scholtes", params=_eps(st.eps)),
                    solver=c.solver,
                    terrain=explore,
                    warmstart=warm,
                    task_params={"posture_weight": st.posture_weight}
                    if "posture_weight" in context.task_parameters
                    else {},
                )
            )
        out.append(
            PhaseSpec(
                name="full",
                relaxation=ComponentSpec(kind="scholtes", params=_eps(c.full_eps)),
                solver=c.solver,
                warmstart=ComponentSpec(kind="centroidal_to_full"),
                transcription=c.transcription,
            )
        )
        if c.continuation is not None:
            out += _continuation(c, terrain)
        if c.refine_h is not None:
            horizon = context.horizon
            if horizon is None:
                raise ValueError("refine_h needs the task's horizon in the recipe context")
            n = int(round(horizon / c.refine_h))
            if n < 1:
                raise ValueError(
                    f"refine_h = {c.refine_h} s is longer than the {horizon} s horizon; "
                    "use a step below the task's h"
                )
            out.append(
                PhaseSpec(
                    name="refined",
                    relaxation=ComponentSpec(kind="scholtes", params=_eps(c.full_eps)),
                    solver=c.solver,
                    warmstart=ComponentSpec(kind="resample"),
                    transcription=c.transcription,
                    N=n,
                    h=horizon / n,
                )
            )
        return out


def _continuation(c, terrain) -> list:
    """The two phases of :class:`FullContinuation` (Discovery config ``c``)."""
    k = c.continuation
    relaxed = terrain.exploration(k.smoothing)
    if not relaxed:
        raise ValueError(
            "continuation needs a terrain with a relaxed variant (e.g. kind: step); "
            "this terrain has none: remove continuation"
        )
    ramp = ComponentSpec(
        kind=relaxed["kind"], params={**relaxed["params"], "shift": k.shift, "profile": k.profile}
    )
    common = {
        "relaxation": ComponentSpec(kind="scholtes", params=_eps(c.full_eps)),
        "solver": c.solver,
        "warmstart": ComponentSpec(kind="resample"),
        "transcription": c.transcription,
        "task_params": dict(k.task_params),
    }
    return [
        PhaseSpec(name="full_relaxed", terrain=ramp, **common),
        PhaseSpec(name="full_exact", **common),
    ]
