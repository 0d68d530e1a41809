"""The ``cimp`` command line.

``cimp plan CONFIG --out DIR`` plans and writes the plan files; ``cimp check DIR``
re-checks a plan independently; ``cimp robot NAME`` describes a robot; ``cimp plugins``
lists every registered plugin; ``cimp schema`` prints the config JSON schema;
``cimp presets`` lists the shipped configs.

Exit status of every command (:data:`EXIT_CODES`, docs/guarantees.md): 0 success; 1 the
plan exists but fails the physics check (or the simulation did not stand); 2 the input
was refused (one line on stderr naming the problem); 3 the solver failed (the last
iterate is still written, marked failed); 4 an internal error (a bug: the message asks
for a report, and ``cimp --debug ...`` prints the traceback).
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import traceback
from pathlib import Path

from cimp.core.errors import CimpError, SolveFailed

#: the meaning of each exit status of ``cimp``
EXIT_CODES = {
    0: "success",
    1: "the plan exists but fails the physics check (or the simulation did not stand)",
    2: "the input was refused",
    3: "the solver failed (the last iterate is still written, marked failed)",
    4: "internal error (a bug: please report it)",
}
OK, CHECK_FAILED, REFUSED, SOLVE_FAILED, INTERNAL = 0, 1, 2, 3, 4

#: modules adding subcommands through ``add_parsers(subparsers)``; each imports its heavy
#: (possibly optional) dependencies only when its command runs
EXTRA_COMMANDS: list[str] = [
    "cimp.bench.commands",
    "cimp.sim.commands",
    "cimp.baseline.commands",
    "cimp.sweep.commands",
    "cimp.cache",
    "cimp.library",
    "cimp.mpc.commands",
]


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
    from cimp.analysis import plot_worker as plotting

    if args.out and not args.no_plot:
        # a process that imports matplotlib while this one reads the config and solves
        plotting.prefetch()
    try:
        if args.library:
            from cimp.library import plan_command

            return plan_command(args)
        return _plan(args, plotting)
    finally:
        plotting.discard_worker()


def _plan(args, plotting) -> int:
    from cimp.core.config import apply_overrides, load_raw, parse, with_recipe
    from cimp.core.solver import allow_unsafe_solver_options
    from cimp.run import plan  # checks and locks --out before the solve

    data = load_raw(args.config)
    if args.recipe:
        data, note = with_recipe(data, args.recipe)
        if note:
            print(f"note: {note}", flush=True)
    if args.allow_unsafe_solver_options:
        print(
            "cimp: warning: --allow-unsafe-solver-options: solver options are not checked; "
            "this config may compile and run code, load libraries and write files",
            file=sys.stderr,
        )
    with allow_unsafe_solver_options(args.allow_unsafe_solver_options):
        setup = parse(apply_overrides(data, list(args.set or [])), source=str(args.config))
    log = None if args.quiet else (lambda s: print(s, flush=True))
    # the modules the plan's pickle needs, imported by the plot worker while this one solves
    plotting.preload([type(c).__module__ for c in (setup.robot, setup.task, setup.terrain)])
    outcome = plan(setup, args.out, log=log, plot=not args.no_plot)
    s = outcome.summary
    cost = f"{s['cost']:.6g}" if s["cost"] is not None else "none"
    print(
        f"status: {s['status']}; {s['iterations']} iterations; solve {s['solve_time']:.3f} s, "
        f"build {s['build_time']:.2f} s; cost {cost}; flight: {s['flight']}"
    )
    if s["metrics"]:
        print("metrics: " + ", ".join(f"{k} = {_fmt(v)}" for k, v in s["metrics"].items()))
    for note in s.get("notes", []):
        print(f"note: {note}")
    ff = s.get("final_foothold")
    if ff:
        print(
            f"final foothold: {ff['surface']} at x = {ff['foothold'][0]:.4f} m, "
            f"z = {ff['foothold'][2]:.4f} m"
        )
    if "check" in s:
        verdict = "PASS" if s["check"]["passed"] else "FAIL"
        if s["result"] == "solve_failed":
            print(f"independent check of the failed solve's last iterate: {verdict} (not a plan)")
        else:
            print(f"independent check: {verdict}")
    if args.out:
        print(f"wrote {', '.join(str(p) for p in outcome.files.values())}")
    if s["result"] == "solve_failed":
        print(f"cimp: solver failed: {outcome.error}", file=sys.stderr)
        return SOLVE_FAILED
    if not outcome.ok:
        print(f"cimp: check failed: {outcome.error}", file=sys.stderr)
        return CHECK_FAILED
    return OK


def _fmt(value) -> str:
    return f"{value:.4f}" if isinstance(value, float) else str(value)


def _cmd_check(args) -> int:
    from cimp.analysis.check import Tolerances, check_plan, load_checked
    from cimp.run import verify_files

    verify_files(Path(args.dir))  # a result whose files do not match summary.json's sha256: exit 2
    tolerances = Tolerances.parse(args.tol)  # the check's own limits, never the plan's
    plan, model = load_checked(args.dir)  # PlanFormatError / ModelError: the input is refused
    report = check_plan(plan, model, tolerances=tolerances)
    print(json.dumps(report.to_dict(), indent=1) if args.json else report.table())
    return 0 if report.passed else 1


#: the subcommands :func:`build_parser` defines itself (the others: :data:`EXTRA_COMMANDS`)
CORE_COMMANDS = ("robot", "plugins", "schema", "presets", "plan", "check")


def build_parser(extras: bool = True) -> argparse.ArgumentParser:
    """The argument parser of every ``cimp`` subcommand (with ``extras`` False, of the
    :data:`CORE_COMMANDS` only: the :data:`EXTRA_COMMANDS` modules stay unimported)."""
    p = argparse.ArgumentParser(
        prog="cimp",
        description="Contact-implicit trajectory optimization for legged robots.",
        epilog="exit status: "
        + "; ".join(f"{code} {meaning}" for code, meaning in EXIT_CODES.items()),
    )
    p.add_argument(
        "--debug", action="store_true", help="print the traceback of an error (for reports)"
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
    pl.add_argument(
        "--allow-unsafe-solver-options",
        action="store_true",
        help="pass solver options that are not on the allow-list of options known to be safe "
        "(they may compile and run code, load libraries, write files); only for configs you trust",
    )
    pl.add_argument(
        "--library", default=None, help="warm-start from the nearest entry of a motion library"
    )
    pl.set_defaults(fn=_cmd_plan)

    c = sub.add_parser("check", help="re-check a plan with pinocchio against the exact terrain")
    c.add_argument("dir", help="plan directory (or plan.json)")
    c.add_argument("--json", action="store_true")
    c.add_argument(
        "--tol",
        action="append",
        metavar="NAME=VALUE",
        help="override one limit of the check (a field of cimp.analysis.check.Tolerances, "
        "e.g. eps=1e-3 in body-weight metres; repeatable); the plan's own eps and friction "
        "can only tighten the limits",
    )
    c.set_defaults(fn=_cmd_check)

    for module in EXTRA_COMMANDS if extras else ():
        importlib.import_module(module).add_parsers(sub)
    return p


def _command(argv: list[str]) -> str | None:
    """The subcommand named in ``argv``: its first word that is not an option; ``None``
    when ``-h``/``--help`` comes first (the top-level help lists every subcommand)."""
    for a in argv:
        if a == "-h" or (len(a) > 2 and "--help".startswith(a)):  # argparse takes --he
            return None
        if not a.startswith("-"):
            return a
    return None


def main(argv: list[str] | None = None) -> int:
    """Run the ``cimp`` command line; return the exit status (:data:`EXIT_CODES`).

    A :class:`~cimp.core.errors.SolveFailed` is 3, any other
    :class:`~cimp.core.errors.CimpError` (a config, plugin, model, plan-format or output
    error), a missing or unreadable file and a command's refusal are 2, each printed as
    one line; anything else is a bug: 4, with a request to report it. ``--debug`` prints
    the traceback in every case.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    # a core command parses without importing the extra commands' modules (numpy among
    # them), so that `cimp plan` starts its plot worker sooner
    extras = _command(argv) not in CORE_COMMANDS
    args = build_parser(extras).parse_args(argv)  # usage errors: argparse exits with 2
    debug = getattr(args, "debug", False)
    try:
        return args.fn(args)
    except SolveFailed as exc:
        return _fail(SOLVE_FAILED, f"cimp: solver failed: {exc}", debug)
    except (CimpError, FileNotFoundError, PermissionError, IsADirectoryError) as exc:
        return _fail(REFUSED, f"cimp: error: {_one_line(exc)}", debug)
    except ModuleNotFoundError as exc:
        if not exc.name or exc.name.split(".")[0] == "cimp":
            return _internal(exc, debug)
        return _fail(
            REFUSED,
            f"cimp: error: this command needs the Python package {exc.name!r}, which is not "
            f"installed (pip install {exc.name.split('.')[0]})",
            debug,
        )
    except SystemExit as exc:
        if exc.code is None or isinstance(exc.code, int):
            raise
        return _fail(REFUSED, f"cimp: error: {_one_line(exc.code)}", debug)
    except KeyboardInterrupt:
        return _fail(130, "cimp: interrupted", debug)
    except BrokenPipeError:  # the reader of stdout went away (e.g. `| head`): not a bug
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except Exception as exc:
        return _internal(exc, debug)


def _internal(exc: BaseException, debug: bool) -> int:
    return _fail(
        INTERNAL,
        f"cimp: internal error: {type(exc).__name__}: {_one_line(exc)}. This is a bug in "
        "cimp or a plugin; please report it with the command line and the output of "
        "`cimp --debug ...` (which prints the traceback).",
        debug,
    )


def _one_line(msg) -> str:
    text = " ".join(str(msg).split())
    return text.removeprefix("cimp: error: ")


def _fail(code: int, message: str, debug: bool) -> int:
    if debug:
        traceback.print_exc()
    print(message, file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main())
