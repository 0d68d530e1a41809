"""One scenario, open loop and closed loop: what ``cimp mpc`` and the benchmark run.

Both runs start from the same nominal plan (the scenario's preset with its overrides,
planned once per process) in the same simulated world. *Open loop* executes the nominal
plan blind (:func:`~cimp.sim.simulate.simulate`); *closed loop* replans
(:func:`~cimp.mpc.loop.run_mpc`). Both are judged by :func:`~cimp.sim.simulate.evaluate`
against the nominal plan on the *true* terrain: success means the foot ends on the
intended surface (the nominal plan's final stance surface) and the robot stands.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from cimp.mpc.scenarios import Scenario


@dataclass
class ScenarioRun:
    """Open-loop and closed-loop results of one scenario sample."""

    scenario: Scenario
    magnitude: float
    start: float
    open_loop: object  # SimResult with metrics
    closed: object  # MPCResult; closed.sim.metrics set
    terrain: dict  # the true terrain geometry

    @property
    def open_success(self) -> bool:
        """Open loop ended on the intended surface, standing."""
        return bool(self.open_loop.metrics["standing"])

    @property
    def closed_success(self) -> bool:
        """Closed loop ended on the intended surface, standing."""
        return bool(self.closed.sim.metrics["standing"])


def scenario_config(scenario: Scenario) -> dict:
    """The config mapping of the scenario's nominal plan (preset plus overrides)."""
    from cimp.core.config import apply_overrides, load_raw

    return apply_overrides(load_raw(scenario.preset), list(scenario.overrides))


def run_scenario(
    scenario: Scenario,
    *,
    magnitude: float | None = None,
    start: float | None = None,
    options=None,
    sim_options=None,
    log=None,
) -> ScenarioRun:
    """Run ``scenario`` at ``magnitude`` (default the scenario's), open and closed loop."""
    import pinocchio as pin

    from cimp.mpc.loop import planners_for, run_mpc
    from cimp.sim.simulate import SimOptions, evaluate, simulate

    mag = scenario.magnitude if magnitude is None else scenario.check_magnitude(magnitude)
    start = scenario.start if start is None else float(start)
    sim_opt = sim_options or SimOptions()
    data = scenario_config(scenario)
    hp = planners_for(data)
    nominal = hp.nominal()
    model_path = hp.nominal_planner().model_path()
    world = scenario.world(nominal.terrain, magnitude=mag, start=start)
    terrain = world.terrain if world.terrain is not None else nominal.terrain
    judged = replace(nominal, terrain=terrain)
    open_loop = simulate(nominal, model_path, sim_opt, world)
    revealed = None
    spec = scenario.terrain_spec(data["terrain"], mag)
    if spec is not None:
        revealed = (scenario.reveal, spec)
    closed = run_mpc(
        data,
        model_path,
        world=world,
        options=options,
        sim_options=sim_opt,
        nominal=nominal,
        revealed=revealed,
        log=log,
    )
    model = pin.buildModelFromUrdf(str(model_path))
    gains = open_loop.metrics["options"]["gains"]
    closed.sim.metrics = evaluate(judged, model, closed.sim, gains)
    return ScenarioRun(scenario, mag, start, open_loop, closed, terrain)
