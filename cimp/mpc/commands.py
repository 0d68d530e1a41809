"""The ``cimp mpc PRESET --scenario NAME --out DIR`` subcommand (registered through
``cimp.cli.EXTRA_COMMANDS``).

Runs the scenario's nominal plan open loop and closed loop (shrinking-horizon replanning,
:mod:`cimp.mpc.loop`) in MuJoCo and writes to ``--out``: ``trajectory.npz`` (closed loop)
and ``open_loop.npz``, ``replans.json``, ``mpc.png``, ``mpc.gif`` (unless ``--no-gif``)
and ``summary.json``. Exit status 0 when the closed loop succeeds (lands on the intended
surface and stands), 1 when it does not, 2 on refused input (unknown preset or scenario,
a magnitude out of range, MuJoCo missing), 3 when the nominal plan's solve fails.
"""

from __future__ import annotations

from pathlib import Path


def _cmd_mpc(args) -> int:
    import time

    from cimp.core.config import presets
    from cimp.core.errors import ConfigError
    from cimp.mpc import report
    from cimp.mpc.loop import MPCOptions
    from cimp.mpc.run import run_scenario
    from cimp.mpc.scenarios import get
    from cimp.run import check_out
    from cimp.sim import require_mujoco

    scenario = get(args.scenario)
    if args.preset not in presets():
        raise ConfigError("PRESET", "is not a shipped preset", value=args.preset, choices=presets())
    if args.preset != scenario.preset:
        raise ConfigError(
            "PRESET",
            f"scenario {scenario.name!r} is defined on preset {scenario.preset!r}",
            value=args.preset,
            choices=[scenario.preset],
        )
    if args.period <= 0:
        raise ConfigError("--period", "must be > 0 s", value=args.period)
    if args.magnitude is not None:
        scenario.check_magnitude(args.magnitude)
    require_mujoco()
    out = check_out(args.out, replace=False)
    opts = MPCOptions(
        period=args.period,
        replan_until=args.replan_until,
        switch_on_reveal=not args.no_switch,
    )
    t0 = time.perf_counter()
    run = run_scenario(
        scenario,
        magnitude=args.magnitude,
        start=args.start,
        options=opts,
        log=lambda s: print(s, flush=True),
    )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    import pinocchio as pin

    from cimp.mpc.loop import planners_for
    from cimp.mpc.run import scenario_config

    model_path = planners_for(scenario_config(scenario)).nominal_planner().model_path()
    model = pin.buildModelFromUrdf(str(model_path))
    nominal = run.closed.nominal
    files = {
        "trajectory": report.write_trajectory(run.closed.sim, out / "trajectory.npz"),
        "open_loop": report.write_trajectory(run.open_loop, out / "open_loop.npz"),
        "replans": report.write_json(report.replans_json(run.closed), out / "replans.json"),
    }
    title = (
        f"{scenario.name} ({run.magnitude:g} {scenario.unit}): open loop "
        f"{'succeeds' if run.open_success else 'fails'}, closed loop "
        f"{'succeeds' if run.closed_success else 'fails'}"
    )
    files["plot"] = report.plot(
        nominal, model, run.closed, run.open_loop, out / "mpc.png", title=title
    )
    if not args.no_gif:
        files["gif"] = report.animate(
            nominal, model, run.closed, run.open_loop, out / "mpc.gif", run.terrain
        )
    s = run.closed.summary()
    s["check"] = run.closed.check_applied(model_path)
    summary = {
        "preset": scenario.preset,
        "scenario": {**_public(scenario), "magnitude": run.magnitude, "start": run.start},
        "success": run.closed_success,
        "open_loop_success": run.open_success,
        "closed_loop": _judged(run.closed.sim.metrics),
        "open_loop": _judged(run.open_loop.metrics),
        "replans": s,
        "wall_time": time.perf_counter() - t0,
    }
    summary["machine"] = machine()
    files["summary"] = report.write_json(summary, out / "summary.json")
    lat = s["latency_median"]
    print(
        f"{scenario.name} at {run.magnitude:g} {scenario.unit}: open loop "
        f"{'succeeds' if run.open_success else 'fails'}, closed loop "
        f"{'succeeds' if run.closed_success else 'fails'}; {s['replans']} replans "
        f"({s['failed']} failed), latency median "
        + ("-" if lat is None else f"{1e3 * lat:.1f} ms")
        + f"; applied replans passing the independent check: {s['check']['passed']}"
        f"/{s['check']['checked']}"
    )
    print(f"wrote {', '.join(str(p) for p in files.values())}")
    return 0 if run.closed_success else 1


def machine() -> dict:
    """The machine and library versions (with MuJoCo's) and the load average now."""
    import os

    import mujoco

    from cimp.bench.machine import machine_info

    return {**machine_info(), "mujoco": mujoco.__version__, "load_average": os.getloadavg()}


def _public(scenario) -> dict:
    from dataclasses import asdict

    return asdict(scenario)


def _judged(m: dict) -> dict:
    """The parts of the metrics that decide success."""
    return {
        "standing": m["standing"],
        "final_foothold": m["final_foothold"],
        "final_trunk_height": m["final_trunk_height"],
        "apex": m["apex"],
    }


def add_parsers(subparsers) -> None:
    """Add ``mpc`` to the ``cimp`` command line."""
    from cimp.mpc.scenarios import SCENARIOS

    s = subparsers.add_parser(
        "mpc",
        help="closed-loop replanning of a preset in MuJoCo under a scenario",
        description="Execute a preset's plan in MuJoCo under a disturbance scenario, open loop "
        "and with shrinking-horizon replanning from the measured state (see docs/mpc.md).",
    )
    s.add_argument("preset", help="the scenario's preset (e.g. hyl-step10)")
    s.add_argument(
        "--scenario", required=True, help=f"one of: {', '.join(SCENARIOS)} (see docs/mpc.md)"
    )
    s.add_argument("--out", required=True, help="output directory (must not exist)")
    s.add_argument(
        "--magnitude", type=float, default=None, help="the disturbance's size (default: documented)"
    )
    s.add_argument("--start", type=float, default=None, help="a push's start time in s")
    s.add_argument(
        "--period", type=float, default=0.025, help="replan period in s (a multiple of h)"
    )
    s.add_argument(
        "--replan-until", type=float, default=None, help="no replan starts after this time (s)"
    )
    s.add_argument(
        "--no-switch",
        action="store_true",
        help="at a terrain update, replan at once instead of first applying the stored plan "
        "of the new map",
    )
    s.add_argument("--no-gif", action="store_true", help="skip the animation")
    s.set_defaults(fn=_cmd_mpc)
