"""Scenarios of ``cimp mpc`` and ``cimp bench closed-loop``: how the simulated world differs
from the planner's model. Each is data (a frozen dataclass in :data:`SCENARIOS`): the
preset it runs, the kind of disturbance, its magnitude (the default of ``cimp mpc`` and
the range the benchmark draws from) and its timing.

Kinds
-----
``push``
    A vertical force on the trunk body (N, negative: downwards) over ``duration`` seconds
    starting at ``start`` (s), during the push-off. HyL's base is a vertical rail: a
    horizontal push is carried by the rail and does nothing to the motion, so only the
    vertical push is offered.
``payload``
    The trunk body's mass and inertia scaled by ``1 + magnitude`` in MuJoCo only (an
    unmodelled payload; ``0.15`` is +15 %).
``weak``
    Every actuator's torque clipped at ``(1 - magnitude)`` times its limit in MuJoCo only
    (joints weaker than modelled; ``0.10`` is 10 % weaker).
``step_higher`` / ``step_further``
    The step is ``magnitude`` metres higher / its edge ``magnitude`` metres further than
    the map the nominal plan was made on. The robot learns it at ``reveal`` seconds (a
    terrain update): replans from then on plan on the true terrain.

A sample of the benchmark draws the magnitude uniformly from ``magnitude_range`` (rounded
to ``resolution`` if set: the step scenarios draw whole centimetres, so that each distinct
terrain's replan problems are built once) and, for pushes, the start uniformly from
``start_range`` (``numpy.random.default_rng(seed)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cimp.core.errors import ConfigError

KINDS = ("push", "payload", "weak", "step_higher", "step_further")


@dataclass(frozen=True)
class Scenario:
    """One scenario (see the module docstring); times in s, forces in N, lengths in m."""

    name: str
    description: str
    preset: str
    kind: str
    magnitude: float
    magnitude_range: tuple[float, float]
    unit: str
    start: float = 0.0
    start_range: tuple[float, float] | None = None
    duration: float = 0.0
    reveal: float = 0.0
    overrides: tuple[str, ...] = ()
    """``--set`` overrides of the preset (e.g. a single 25 ms phase for a step preset)."""
    resolution: float | None = None
    """Benchmark draws are rounded to this step (a terrain scenario: each distinct
    terrain needs its own replan problems, built before the loop)."""

    def check_magnitude(self, value: float) -> float:
        """``value`` if it lies in the documented range, else a :class:`ConfigError`."""
        lo, hi = self.magnitude_range
        if not (np.isfinite(value) and lo <= value <= hi):
            raise ConfigError(
                "--magnitude",
                f"must lie in [{lo}, {hi}] {self.unit} for scenario {self.name!r}",
                value=value,
            )
        return float(value)

    def draw(self, rng) -> dict:
        """One benchmark sample: ``{"magnitude": ..., "start": ...}``."""
        lo, hi = self.magnitude_range
        m = float(rng.uniform(lo, hi))
        if self.resolution:
            m = float(np.clip(round(m / self.resolution) * self.resolution, lo, hi))
        out = {"magnitude": round(m, 4), "start": self.start}
        if self.start_range is not None:
            out["start"] = round(float(rng.uniform(*self.start_range)), 4)
        return out

    def world(self, plan_terrain: dict, *, magnitude: float | None = None, start=None):
        """The simulated :class:`~cimp.sim.simulate.World` at ``magnitude``."""
        from cimp.sim.simulate import World

        m = self.magnitude if magnitude is None else magnitude
        start = self.start if start is None else start
        if self.kind == "push":
            return World(pushes=[(float(start), self.duration, (0.0, 0.0, float(m)))])
        if self.kind == "payload":
            return World(trunk_mass_scale=1.0 + m)
        if self.kind == "weak":
            return World(effort_scale=1.0 - m)
        return World(terrain=self.true_terrain(plan_terrain, m))

    def true_terrain(self, plan_terrain: dict, magnitude: float) -> dict:
        """The real terrain geometry of a step scenario (the map moved by ``magnitude``)."""
        import copy

        t = copy.deepcopy(plan_terrain)
        for box in t.get("boxes", []):
            if self.kind == "step_higher":
                box["max"][2] += magnitude
            elif self.kind == "step_further":
                box["min"][0] += magnitude
        return t

    def terrain_spec(self, spec: dict, magnitude: float) -> dict | None:
        """The config ``terrain`` mapping of the true terrain (the replans' map after the
        reveal), or None for a scenario that does not change the terrain."""
        if self.kind not in ("step_higher", "step_further"):
            return None
        params = dict(spec.get("params", {}))
        key = "height" if self.kind == "step_higher" else "edge_x"
        params[key] = round(float(params[key]) + magnitude, 6)
        return {**spec, "params": params}


#: the shipped scenarios, by name
SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in (
        Scenario(
            name="push-down",
            description="a downward push on the trunk during the push-off",
            preset="hyl-jump",
            kind="push",
            magnitude=-150.0,
            magnitude_range=(-200.0, -100.0),
            unit="N",
            start=0.05,
            start_range=(0.025, 0.1),
            duration=0.05,
        ),
        Scenario(
            name="payload",
            description="an unmodelled payload on the trunk (+15 % trunk mass)",
            preset="hyl-jump",
            kind="payload",
            magnitude=0.15,
            magnitude_range=(0.10, 0.20),
            unit="(fraction of the trunk mass)",
        ),
        Scenario(
            name="weak-joints",
            description="joints 10 % weaker than modelled (torques clipped at 0.9 x limit)",
            preset="hyl-jump",
            kind="weak",
            magnitude=0.10,
            magnitude_range=(0.05, 0.15),
            unit="(fraction of the effort limit)",
        ),
        Scenario(
            name="step-higher",
            description="the step is 2-4 cm higher than mapped, revealed at 25 ms",
            preset="hyl-step10",
            kind="step_higher",
            magnitude=0.03,
            magnitude_range=(0.02, 0.04),
            unit="m",
            reveal=0.025,
            overrides=("recipe.params.refine_h=null", "task.params.goal_height=0.85"),
            resolution=0.01,
        ),
        Scenario(
            name="step-further",
            description="the step edge is 3 cm further than mapped, revealed at 25 ms",
            preset="hyl-step10",
            kind="step_further",
            magnitude=0.03,
            magnitude_range=(0.03, 0.03),
            unit="m",
            reveal=0.025,
            overrides=("recipe.params.refine_h=null", "task.params.goal_height=0.85"),
            resolution=0.01,
        ),
        # the midpoint step plan lands open loop on a step 2 cm higher or 3 cm further, and
        # also 7 cm further (its foothold, 0.28 m, is still on the top and its swing clears
        # that edge): these ranges are where it fails open loop
        Scenario(
            name="step-higher-midpoint",
            description="the step is 3-4 cm higher than mapped, revealed at 25 ms, on the "
            "midpoint-transcribed 25 ms step plan",
            preset="hyl-step10-midpoint",
            kind="step_higher",
            magnitude=0.03,
            magnitude_range=(0.03, 0.04),
            unit="m",
            reveal=0.025,
            resolution=0.01,
        ),
        Scenario(
            name="step-further-midpoint",
            description="the step edge is 5-6 cm further than mapped, revealed at 25 ms, on "
            "the midpoint-transcribed 25 ms step plan",
            preset="hyl-step10-midpoint",
            kind="step_further",
            magnitude=0.05,
            magnitude_range=(0.05, 0.06),
            unit="m",
            reveal=0.025,
            resolution=0.01,
        ),
        # the flat-ground disturbances on the step plan, where they make open loop fail
        Scenario(
            name="push-down-step",
            description="a downward push on the trunk during the push-off of the midpoint "
            "step plan",
            preset="hyl-step10-midpoint",
            kind="push",
            magnitude=-100.0,
            magnitude_range=(-150.0, -80.0),
            unit="N",
            start=0.025,
            start_range=(0.0, 0.025),
            duration=0.05,
        ),
        Scenario(
            name="payload-step",
            description="an unmodelled payload on the trunk (+30 % trunk mass) during the "
            "midpoint step plan",
            preset="hyl-step10-midpoint",
            kind="payload",
            magnitude=0.30,
            magnitude_range=(0.25, 0.35),
            unit="(fraction of the trunk mass)",
        ),
    )
}


def get(name: str) -> Scenario:
    """The scenario ``name``, or a :class:`ConfigError` naming the valid ones."""
    if name not in SCENARIOS:
        raise ConfigError("--scenario", "is not a known scenario", value=name, choices=SCENARIOS)
    return SCENARIOS[name]
