"""The ``cimp`` command line.

``cimp plan CONFIG --out DIR`` plans and writes the plan files; ``cimp check DIR``
re-checks a plan independently; ``cimp robot NAME`` describes a robot; ``cimp plugins``
lists every registered plugin; ``cimp schema`` prints the config JSON schema;
``cimp presets`` lists the shipped configs.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

from cimp.core.errors import CimpError

#: modules adding subcommands through ``add_parsers(subparsers)``; each imports its heavy
#: (possibly optional) dependencies only when its command runs
EXTRA_COMMANDS: list[str] = ["cimp.bench.commands", "cimp.sim.commands", "cimp.baseline.commands"]


def _cmd_robot(args) -> int:
    from cimp.core.config import build

    robot = build("robots", {"kind": args.name}, "robot")
    s = robot.summary()
    if robot.nu <= 3:  # the grid search of the jump task's stance limit
        from cimp.tasks.jump import max_stance_trunk_height

        s["max_stance_trunk_height"] = max_stance_trunk_height(robot)
    if args.json:
        print(json.dumps(s, indent=1))
        return 0
    print(f"robot {s['name']}: {s['urdf']}")
    print(
        f"  mass {s['mass']:.4f} kg (m g = {s['weight']:.3f} N); "
        f"nq={s['nq']} nv={s['nv']} nu={s['nu']}"
    )
    print(
        f"  joints (v order): {', '.join(s['joint_names'])}; "
        f"actuated: {', '.join(s['actuated_joints'])}"
    )
    print(
        f"  contact frames: {', '.join(s['contact_frames'])} (foot radius {s['foot_radius']} m); "
        f"friction {s['friction']}; free base axes: {', '.join(s['base_axes'])}"
    )
    lo, hi = s["position_limits"]["lower"], s["position_limits"]["upper"]
    oq, ov = (7, 6) if s.get("root_joint") == "free_flyer" else (0, 0)
    for i, name in enumerate(s["joint_names"][1:] if oq else s["joint_names"]):
        print(
            f"  {name:<10} q in [{lo[oq + i]}, {hi[oq + i]}]  |v| <= {s['velocity_limits'][ov + i]}"
        )
    print(f"  effort limits: {s['effort_limits']}")
    print(
        f"  nominal q: {[round(x, 4) for x in s['nominal_q']]}; "
        f"trunk height {s['nominal_trunk_height']:.4f} m"
    )
    if "max_stance_trunk_height" in s:
        print(
            f"  highest trunk height standing on the ground: {s['max_stance_trunk_height']:.4f} m"
        )
    return 0


def _cmd_plugins(args) -> int:
    from cimp.core import registry

    rows = []
    for e in registry.entries(args.group):
        try:
            cls = e.load()
            ok, why = cls.available() if hasattr(cls, "available") else (True, "")
        except Exception as exc:  # a broken plugin is listed, not fatal
            ok, why = False, f"import failed: {exc}"
        rows.append((e.group, e.name, e.distribution, "yes" if ok else f"no ({why})", e.value))
    if args.json:
        print(
            json.dumps(
                [
                    dict(zip(("group", "name", "distribution", "available", "target"), r))
                    for r in rows
                ],
                indent=1,
            )
        )
        return 0
    widths = [
        max(len(r[i]) for r in rows + [("group", "name", "distribution", "available", "")])
        for i in range(4)
    ]
    print(
        "  ".join(
            h.ljust(w) for h, w in zip(("group", "name", "distribution", "available"), widths)
        )
    )
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))
    return 0


def _cmd_schema(args) -> int:
    from cimp.core.config import json_schema

    print(json.dumps(json_schema(), indent=1))
    return 0


def _cmd_presets(args) -> int:
    from cimp.core.config import PRESETS, load_raw, presets

    for name in presets():
        desc = load_raw(PRESETS / f"{name}.yaml").get("description", "")
        print(f"{name:<16} {desc}")
    return 0


def _cmd_plan(args) -> int:
    from cimp.core.config import load
    from cimp.run import plan

    overrides = list(args.set or [])
    if args.recipe:
        overrides.append(f"recipe={{kind: {args.recipe}}}")  # a recipe brings its own params
    setup = load(args.config, overrides)
    if args.recipe and setup.config.pipeline is not None:
        raise CimpError(
            "--recipe cannot be combined with a config that writes its pipeline by hand"
        )
    log = None if args.quiet else (lambda s: print(s, flush=True))
    outcome = plan(setup, args.out, log=log, plot=not args.no_plot)
    s = outcome.summary
    print(
        f"status: {s['status']}; {s['iterations']} iterations; solve {s['solve_time']:.3f} s, "
        f"build {s['build_time']:.2f} s; cost {s['cost']:.6g}; flight: {s['flight']}"
    )
    if s["metrics"]:
        print("metrics: " + ", ".join(f"{k} = {_fmt(v)}" for k, v in s["metrics"].items()))
    ff = s.get("final_foothold")
    if ff:
        print(
            f"final foothold: {ff['surface']} at x = {ff['foothold'][0]:.4f} m, "
            f"z = {ff['foothold'][2]:.4f} m"
        )
    if "check" in s:
        print(f"independent check: {'PASS' if s['check']['passed'] else 'FAIL'}")
    if args.out:
        print(f"wrote {', '.join(str(p) for p in outcome.files.values())}")
    if not outcome.ok:
        print(f"error: {outcome.error}", file=sys.stderr)
        return 2
    return 0


def _fmt(value) -> str:
    return f"{value:.4f}" if isinstance(value, float) else str(value)


def _cmd_check(args) -> int:
    from cimp.analysis.check import check_plan
    from cimp.core.plan import Plan

    path = Path(args.dir)
    plan = Plan.load(path)
    model = path / "model.urdf" if path.is_dir() else path.parent / "model.urdf"
    if not model.is_file():
        raise CimpError(
            f"{model} is missing: the check needs the exact model written beside plan.json"
        )
    report = check_plan(plan, model)
    print(json.dumps(report.to_dict(), indent=1) if args.json else report.table())
    return 0 if report.passed else 1


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every ``cimp`` subcommand."""
    p = argparse.ArgumentParser(
        prog="cimp", description="Contact-implicit trajectory optimization for legged robots."
    )
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("robot", help="describe a registered robot")
    r.add_argument("name")
    r.add_argument("--json", action="store_true", help="print JSON")
    r.set_defaults(fn=_cmd_robot)

    g = sub.add_parser("plugins", help="list registered plugins")
    g.add_argument("--group", default=None)
    g.add_argument("--json", action="store_true")
    g.set_defaults(fn=_cmd_plugins)

    s = sub.add_parser("schema", help="print the config JSON schema")
    s.set_defaults(fn=_cmd_schema)

    pr = sub.add_parser("presets", help="list shipped configs")
    pr.set_defaults(fn=_cmd_presets)

    pl = sub.add_parser("plan", help="plan a motion")
    pl.add_argument("config", help="config file (YAML/TOML) or preset name (see `cimp presets`)")
    pl.add_argument(
        "--out", default=None, help="directory for plan.json, model.urdf, summary.json, plot.png"
    )
    pl.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a config entry (repeatable)"
    )
    pl.add_argument(
        "--recipe", default=None, help="recipe name (see `cimp plugins --group recipes`)"
    )
    pl.add_argument("--quiet", action="store_true", help="no progress output")
    pl.add_argument("--no-plot", action="store_true", help="skip plot.png")
    pl.set_defaults(fn=_cmd_plan)

    c = sub.add_parser("check", help="re-check a plan with pinocchio against the exact terrain")
    c.add_argument("dir", help="plan directory (or plan.json)")
    c.add_argument("--json", action="store_true")
    c.set_defaults(fn=_cmd_check)

    for module in EXTRA_COMMANDS:
        importlib.import_module(module).add_parsers(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the ``cimp`` command line; return the exit status (0 ok, 1 check failed, 2 error)."""
    args = build_parser().parse_args(argv)
    try:
        return args.fn(args)
    except (CimpError, FileNotFoundError) as exc:
        print(f"cimp: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
