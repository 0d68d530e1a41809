"""The ``cimp simulate DIR`` subcommand (registered through ``cimp.cli.EXTRA_COMMANDS``).

Runs the plan in ``DIR`` (``plan.json`` + ``model.urdf``) in MuJoCo and writes ``sim.json``,
``sim.png``, ``sim.xml`` and ``sim.gif`` to ``--out`` (default ``DIR``). A plan that breaks
the ``plan.json`` contract is refused (exit 2, :class:`~cimp.core.errors.PlanFormatError`);
a plan that fails the independent physics check (:func:`cimp.analysis.check.check_plan`,
default limits) is refused with exit 1 unless ``--force``, which simulates it with a
warning. Exit status 0 when the robot ends standing, 1 when it does not, 2 on errors
(MuJoCo missing included).
"""

from __future__ import annotations

from pathlib import Path


def _gains(items):
    out = {}
    for item in items or []:
        try:
            joint, vals = item.split("=", 1)
            p, d = (float(x) for x in vals.split(","))
        except ValueError:
            raise SystemExit(f"cimp simulate: --gain expects JOINT=P,D (got {item!r})") from None
        out[joint] = (p, d)
    return out


def _cmd_simulate(args) -> int:
    import sys

    from cimp.analysis.check import check_plan, load_checked
    from cimp.sim import require_mujoco

    path = Path(args.dir)
    plan, model = load_checked(path)  # a damaged plan is refused before anything runs
    base = model.parent
    report = check_plan(plan, model)
    if not report.passed:
        failed = ", ".join(report.failed())
        if not args.force:
            print(
                f"cimp simulate: the plan fails the physics check ({failed}); see `cimp check "
                f"{args.dir}`, or pass --force to simulate it anyway",
                file=sys.stderr,
            )
            return 1
        print(
            f"cimp simulate: warning: the plan fails the physics check ({failed}); "
            "simulating it because of --force",
            file=sys.stderr,
        )
    require_mujoco()
    from cimp.core.errors import ConfigError
    from cimp.sim.report import write_all
    from cimp.sim.simulate import SimOptions, resolve_gains, simulate

    try:
        opts = SimOptions(
            timestep=args.timestep,
            control_period=args.control_period,
            reference=args.reference,
            ff_scale=args.ff_scale,
            gain_scale=args.gain_scale,
            trunk_gain_scale=args.trunk_gain_scale,
            settle=args.settle,
            foot_radius=args.foot_radius,
        )
    except ConfigError as exc:  # name the flag, not the field
        flag = "--" + exc.location.replace("_", "-")
        print(f"cimp simulate: {flag}{str(exc)[len(exc.location) :]}", file=sys.stderr)
        return 2
    gains = _gains(args.gain)
    if gains:
        opts.gains = {**resolve_gains(plan, SimOptions()), **gains}
    res = simulate(plan, model, opts)
    files = write_all(plan, model, res, Path(args.out) if args.out else base, gif=not args.no_gif)
    m = res.metrics
    a = m["apex"]
    print(
        f"apex trunk height: plan {a['planned']:.4f} m at {a['planned_time']:.3f} s, simulation "
        f"{a['simulated']:.4f} m at {a['simulated_time']:.3f} s ({a['error']:+.4f} m)"
    )
    for f, e in m["events"].items():
        print(
            f"{f}: liftoff {_times(e['liftoff'])} (plan {_times(e['planned_liftoff'])}), "
            f"touchdown {_times(e['touchdown'])} (plan {_times(e['planned_touchdown'])})"
        )
    print("tracking RMS: " + ", ".join(f"{j} {v:.4f}" for j, v in m["tracking_rms"].items()))
    print(
        "peak |v|: "
        + ", ".join(
            f"{j} {v['max_abs']:.2f} (limit {v['limit']:.1f}, plan {v['planned_max_abs']:.2f})"
            for j, v in m["velocity"].items()
        )
    )
    for f, ff in m["final_foothold"].items():
        print(
            f"final foothold {f}: {ff['surface']} at x = {ff['position'][0]:.4f} m, "
            f"z = {ff['position'][2]:.4f} m "
            f"(intended {ff['intended_surface']}, normal force {ff['normal_force']:.1f} N)"
        )
    h = m["final_trunk_height"]
    print(
        f"final trunk height {h['simulated']:.4f} m (plan {h['planned']:.4f} m, "
        f"threshold {h['threshold']:.4f} m): "
        f"{'standing' if m['standing'] else 'NOT standing'}"
    )
    print(f"wrote {', '.join(str(p) for p in files.values())}")
    return 0 if m["standing"] else 1


def _times(ts):
    return "[" + ", ".join(f"{t:.3f}" for t in ts) + "]"


def add_parsers(subparsers) -> None:
    """Add ``simulate`` to the ``cimp`` command line."""
    s = subparsers.add_parser(
        "simulate",
        help="execute a plan in MuJoCo (PD + feed-forward) and measure it",
        description="Execute a plan in MuJoCo with PD on the actuated joints plus the "
        "planned torques as feed-forward; needs pip install 'cimp[sim]'.",
    )
    s.add_argument("dir", help="plan directory (plan.json + model.urdf) or plan.json")
    s.add_argument(
        "--out",
        default=None,
        help="directory for sim.json, sim.png, sim.xml, sim.gif (default: DIR)",
    )
    s.add_argument("--no-gif", action="store_true", help="skip the animation")
    s.add_argument(
        "--force",
        action="store_true",
        help="simulate a plan that fails the physics check (with a warning) instead of refusing it",
    )
    s.add_argument(
        "--reference",
        default="trapezoid",
        choices=["trapezoid", "hermite", "hermite_mean"],
        help="interpolation of the PD reference (default trapezoid; see docs/simulation.md)",
    )
    s.add_argument(
        "--gain", action="append", metavar="JOINT=P,D", help="override one joint's PD gains"
    )
    s.add_argument("--gain-scale", type=float, default=1.0, help="factor on all PD gains")
    s.add_argument("--ff-scale", type=float, default=1.0, help="factor on the feed-forward torques")
    s.add_argument(
        "--trunk-gain-scale",
        type=float,
        default=1.0,
        help="factor on the trunk feedback gains of a free-flying robot (robot metadata "
        "trunk_gains; 0 switches it off: joint PD + feed-forward only)",
    )
    s.add_argument("--timestep", type=float, default=1e-3, help="MuJoCo step in s (default 1e-3)")
    s.add_argument(
        "--control-period", type=float, default=4e-3, help="controller period in s (default 4e-3)"
    )
    s.add_argument(
        "--settle", type=float, default=0.5, help="time simulated after the plan's end in s"
    )
    s.add_argument(
        "--foot-radius", type=float, default=1e-3, help="simulated foot sphere radius in m"
    )
    s.set_defaults(fn=_cmd_simulate)
