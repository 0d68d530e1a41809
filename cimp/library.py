"""Motion libraries: checked plans over a grid of tasks, with their primal-dual iterates.

``cimp library build CONFIG --grid task.params.goal_height=0.75:0.95:0.01 --out LIB``
plans every grid point cold (a :class:`~cimp.planner.Planner` built once), checks each
plan independently and stores the checked ones, after refining them: a cold solve can end
in a local optimum of higher cost than its neighbours' (on the HyL jump the trunk apex of
the cold plans jumps by up to 2 cm between neighbouring goals), and a warm replan from
such a neighbour then lands elsewhere. Each refinement sweep (``--refine``, default 2, in
alternating order) re-solves every entry warm (primal-dual) from each of its nearest other
entries and keeps the result when it passes the check at a lower cost, so neighbouring
entries lie on one family of optima. Each entry records its ``source`` (``cold`` or the
entry it was re-solved from) and the cold plan's metrics (``cold_metrics``).
``cimp plan CONFIG --library LIB`` and
``Planner(config, library=LIB)`` then warm-start from the nearest entry (the distance of
:mod:`cimp.planner`: task parameters in their units, initial ``q``, ``0.1 s`` times the
initial ``v``).

Format (version 1)
------------------
``LIB/library.json``::

    {"format": "cimp-motion-library", "version": 1,
     "config": {...},                  # the validated config the entries were solved with
     "parameter_names": ["goal_height"],
     "nlp": {"nx": 510, "ng": 616, "signature": "..."},   # the last phase's NLP layout
     "grid": {"goal_height": [0.75, ...]},
     "entries": [{"id": "0000", "task_params": {"goal_height": 0.75},
                  "initial_state": {"q": [...], "v": [...]},
                  "status": "success", "iterations": 131, "solve_time": 0.41,
                  "check": true, "source": "cold", "metrics": {...},
                  "cold_metrics": {...}, "plan": "plans/0000"}],
     "skipped": [{"task_params": {...}, "reason": "..."}]}

``LIB/iterates.npz`` holds ``x_<id>``, ``lam_x_<id>`` and ``lam_g_<id>`` (the last phase's
scaled NLP iterate); ``LIB/plans/<id>/`` a ``plan.json`` and ``model.urdf`` that
``cimp check`` reads. Only plans that passed the check are entries. A library is data
people share: :meth:`Library.load` checks every key it reads (types, sizes against
``nlp``, finite numbers) and refuses a damaged one in one line.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cimp.core.errors import ConfigError

FORMAT = "cimp-motion-library"
VERSION = 1


#: the most entries a ``--grid`` may ask for (a typo in a step can ask for millions)
MAX_GRID_ENTRIES = 10_000


def parse_grid(items: list[str]) -> dict[str, list[float]]:
    """``task.params.NAME=start:stop:step`` (inclusive) or ``=a,b,c`` -> ``{NAME: values}``.

    Each item is read as a sweep axis (:func:`cimp.sweep.grid.parse_axis`: the same
    syntax and rounding as ``cimp sweep --grid``). Refused with a
    :class:`~cimp.core.errors.ConfigError`: a key outside ``task.params``, a parameter
    gridded twice, a value that is not a finite number, a value listed twice, and a grid
    of more than :data:`MAX_GRID_ENTRIES` entries (a range is counted before it is
    listed)."""
    from cimp.sweep.grid import parse_axis

    grid: dict[str, list[float]] = {}
    total = 1
    for item in items:
        axis = parse_axis(item, max_values=MAX_GRID_ENTRIES)
        key = axis.key
        if not key.startswith("task.params."):
            raise ConfigError("--grid", "only task parameters can be gridded", value=key)
        name = key.removeprefix("task.params.")
        if name in grid:
            raise ConfigError(f"--grid {key}", "is given twice; grid each parameter once")
        values = []
        for v in axis.values:
            if not _finite_number(v):
                raise ConfigError(f"--grid {key}", "needs finite numbers", value=v)
            if float(v) in values:
                raise ConfigError(f"--grid {key}", "lists a value twice", value=v)
            values.append(float(v))
        total *= len(values)
        if total > MAX_GRID_ENTRIES:
            raise ConfigError(
                f"--grid {key}",
                f"makes a library of {total:,} entries, more than {MAX_GRID_ENTRIES:,}; "
                "take a coarser step or a shorter range",
            )
        grid[name] = values
    return grid


@dataclass
class Library:
    """A loaded motion library (see the module docstring)."""

    meta: dict
    arrays: dict = field(default_factory=dict)
    path: Path | None = None

    @property
    def entries(self) -> list[dict]:
        """The entries' metadata."""
        return self.meta["entries"]

    @classmethod
    def load(cls, path) -> Library:
        """Read ``LIB/library.json`` and ``LIB/iterates.npz``."""
        path = Path(path)
        index = path / "library.json"
        if not index.is_file():
            raise FileNotFoundError(f"no motion library at {path} (library.json missing)")
        try:
            meta = json.loads(index.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise _damaged(path, f"library.json is not valid JSON ({exc})") from None
        if not isinstance(meta, dict):
            raise _damaged(path, "library.json does not hold an object")
        if meta.get("format") != FORMAT or meta.get("version") != VERSION:
            raise ConfigError(
                "library",
                f"unsupported library (expected format {FORMAT!r} version {VERSION})",
                value=f"{meta.get('format')} {meta.get('version')}",
            )
        try:
            with np.load(path / "iterates.npz", allow_pickle=False) as data:
                arrays = {k: np.array(data[k]) for k in data.files}
        except FileNotFoundError:
            raise _damaged(path, "iterates.npz is missing") from None
        except Exception as exc:  # noqa: BLE001 - a damaged zip raises many kinds
            raise _damaged(path, f"iterates.npz cannot be read ({exc})") from None
        _validate(meta, arrays, path)
        return cls(meta, arrays, path)

    def solutions(self):
        """The entries as :class:`~cimp.planner.Solution` objects."""
        from cimp.planner import Solution

        if not hasattr(self, "_solutions"):
            self._solutions = [
                Solution(
                    dict(e["task_params"]),
                    np.array(e["initial_state"]["q"], float),
                    np.array(e["initial_state"]["v"], float),
                    self.arrays[f"x_{e['id']}"],
                    self.arrays[f"lam_x_{e['id']}"],
                    self.arrays[f"lam_g_{e['id']}"],
                    None,
                )
                for e in self.entries
            ]
        return self._solutions

    def validate_for(self, planner) -> None:
        """Raise :class:`ConfigError` unless the library was built for ``planner``'s NLP
        (and its robot: the entries' initial states have the robot's ``nq`` and ``nv``)."""
        model = planner.robot.model
        for e in self.entries[:1]:  # Library.load checked that they all agree
            q, v = e["initial_state"]["q"], e["initial_state"]["v"]
            if (len(q), len(v)) != (model.nq, model.nv):
                raise ConfigError(
                    "library",
                    f"holds initial states of {len(q)} + {len(v)} numbers, the robot's have "
                    f"nq = {model.nq}, nv = {model.nv}; rebuild it with `cimp library build`",
                    value=str(self.path),
                )
        nlp = planner.last_problem.nlp
        sig = _signature(nlp)
        if self.meta["nlp"]["signature"] != sig or self.meta["parameter_names"] != (
            planner.parameter_names
        ):
            raise ConfigError(
                "library",
                "was built for another NLP (robot, task structure, transcription or terrain "
                "differ); rebuild it with `cimp library build`",
                value=str(self.path),
            )


def _finite_number(v) -> bool:
    """A JSON/YAML number (not a bool) that is finite."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and bool(np.isfinite(v))


def _damaged(path, what: str) -> ConfigError:
    return ConfigError(
        "library", f"is damaged: {what}; rebuild it with `cimp library build`", value=str(path)
    )


def _finite_vector(value, what: str, path, length: int | None = None) -> None:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise _damaged(path, f"{what} is not a list of numbers") from None
    if a.ndim != 1 or (length is not None and a.size != length):
        size = f"{length} numbers" if length is not None else "a flat list of numbers"
        raise _damaged(path, f"{what} has shape {a.shape}, expected {size}")
    if not np.all(np.isfinite(a)):
        raise _damaged(path, f"{what} holds a number that is not finite")


def _validate(meta: dict, arrays: dict, path) -> None:
    """Every key :class:`Library` reads, with its type, shape and finiteness: a library
    edited by hand or cut short is refused in one line, before any solve."""
    names = meta.get("parameter_names")
    nlp = meta.get("nlp")
    entries = meta.get("entries")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise _damaged(path, "parameter_names is not a list of names")
    if not isinstance(nlp, dict) or not all(
        isinstance(nlp.get(k), int) and not isinstance(nlp.get(k), bool) for k in ("nx", "ng")
    ):
        raise _damaged(path, "nlp has no integer nx and ng")
    if not isinstance(nlp.get("signature"), str):
        raise _damaged(path, "nlp has no signature")
    if not isinstance(entries, list):
        raise _damaged(path, "entries is not a list")
    sizes: dict[str, int] = {}
    for i, e in enumerate(entries):
        where = f"entries[{i}]"
        if not isinstance(e, dict) or not isinstance(e.get("id"), str):
            raise _damaged(path, f"{where} has no id")
        params = e.get("task_params")
        if not isinstance(params, dict) or sorted(params) != sorted(names):
            raise _damaged(path, f"{where}.task_params does not name {names}")
        for n in names:
            if not _finite_number(params[n]):
                raise _damaged(path, f"{where}.task_params.{n} is not a finite number")
        if not isinstance(e.get("status"), str) or type(e.get("iterations")) is not int:
            raise _damaged(path, f"{where} has no status and iteration count")
        for key, kind in (("metrics", dict), ("cold_metrics", dict), ("source", str)):
            if key in e and not isinstance(e[key], kind):  # written since the refinement
                raise _damaged(path, f"{where}.{key} is not a {kind.__name__}")
        state = e.get("initial_state")
        if not isinstance(state, dict):
            raise _damaged(path, f"{where}.initial_state is missing")
        for k in ("q", "v"):
            _finite_vector(state.get(k), f"{where}.initial_state.{k}", path, sizes.get(k))
            sizes[k] = len(state[k])
        for prefix, n in (("x", nlp["nx"]), ("lam_x", nlp["nx"]), ("lam_g", nlp["ng"])):
            key = f"{prefix}_{e['id']}"
            if key not in arrays:
                raise _damaged(path, f"iterates.npz has no {key} for {where}")
            _finite_vector(arrays[key], f"iterates.npz {key}", path, n)


def _signature(nlp) -> str:
    return json.dumps(nlp.signature())


def build(
    config, grid: dict[str, list[float]], out, *, overrides=None, log=None, refine: int = 2
) -> Library:
    """Plan every point of ``grid`` cold, check it, refine the entries (``refine`` sweeps,
    see the module docstring; 0: the cold plans) and write the library to ``out``.

    The library is written into a temporary folder beside ``out`` and takes its place only
    when complete (:class:`cimp.run.ResultFolder`: locked against a second build into the
    same folder; an interrupted build leaves ``out`` as it was)."""
    from cimp.planner import Planner
    from cimp.run import ResultFolder, check_out

    check_out(out, library=True)  # a bad --out is refused before anything is solved
    planner = Planner(config, overrides=overrides)
    bad = [n for n in grid if n not in planner.parameter_names]
    if bad:
        raise ConfigError(
            f"--grid task.params.{bad[0]}",
            "is not an NLP parameter of the task",
            choices=planner.parameter_names,
        )
    result = ResultFolder(out, library=True)  # written aside, in place of ``out`` when complete
    try:
        library = _build_into(planner, grid, result.tmp, log, refine)
        result.commit()
    finally:
        result.release()
    library.path = result.path
    return library


def _build_into(planner, grid, out: Path, log, refine: int = 2) -> Library:
    from cimp.core.errors import SolveFailed
    from cimp.run import _fault, write_model

    (out / "plans").mkdir(parents=True, exist_ok=True)
    names = list(grid)
    found, skipped, arrays = [], [], {}
    for values in itertools.product(*(grid[n] for n in names)):
        params = dict(zip(names, values))
        try:
            plan = planner.plan(**params)
        except SolveFailed as exc:
            skipped.append({"task_params": params, "reason": str(exc)})
            continue
        report = planner.check(plan)
        if not report.passed:
            skipped.append(
                {"task_params": params, "reason": "check failed: " + ", ".join(report.failed())}
            )
            continue
        found.append({"params": params, "plan": plan, "source": "cold", "cold": plan.metrics})
        if log:
            its = sum(s["iterations"] for s in plan.solver)
            log(f"cold {params}: {plan.solver[-1]['status']}, {its} it")
    for sweep in range(refine):
        order = range(len(found)) if sweep % 2 == 0 else reversed(range(len(found)))
        if not _refine_sweep(planner, found, order, log):
            break
    planner.forget()
    entries = []
    for item in found:
        plan, params = item["plan"], item["params"]
        eid = f"{len(entries):04d}"
        folder = out / "plans" / eid
        plan.save(folder)
        write_model(planner.robot, folder / "model.urdf")
        task = planner.task_for(params)
        q0, v0 = task.start_state(planner.robot)
        last = plan.solver[-1]
        for k in ("x", "lam_x", "lam_g"):
            arrays[f"{k}_{eid}"] = np.asarray(plan.iterate[k], float)
        entries.append(
            {
                "id": eid,
                "task_params": {**task.parameters()},
                "initial_state": {"q": q0.tolist(), "v": v0.tolist()},
                "status": last["status"],
                "iterations": sum(s["iterations"] for s in plan.solver),
                "solve_time": sum(s["solve_time"] for s in plan.solver),
                "check": True,
                "source": item["source"],
                "metrics": _numbers(plan.metrics),
                "cold_metrics": _numbers(item["cold"]),
                "plan": f"plans/{eid}",
            }
        )
        _fault("library-entry")
    nlp = planner.last_problem.nlp
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "config": planner.setup.config.model_dump(mode="json", exclude_none=True),
        "parameter_names": planner.parameter_names,
        "nlp": {"nx": nlp.nx, "ng": nlp.ng, "signature": _signature(nlp)},
        "grid": grid,
        "entries": entries,
        "skipped": skipped,
    }
    np.savez(out / "iterates.npz", **arrays)
    (out / "library.json").write_text(json.dumps(meta, indent=1))
    return Library(meta, arrays, out)


def _numbers(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if isinstance(v, (int, float, str))}


def _refine_sweep(planner, found, order, log) -> int:
    """One sweep of the refinement: each entry is re-solved warm (primal-dual) from each of
    its nearest other entries; a checked plan of lower cost replaces it. Returns how many
    entries improved."""
    from cimp.core.errors import SolveFailed
    from cimp.planner import Solution, point

    starts = [planner.task_for(item["params"]).start_state(planner.robot) for item in found]
    points = [point(planner.parameter_names, item["params"], *s) for item, s in zip(found, starts)]
    improved = 0
    for i in order:
        d = [
            np.inf if j == i else float(np.linalg.norm(p - points[i])) for j, p in enumerate(points)
        ]
        closest = min(d)
        if not np.isfinite(closest):  # the only entry
            continue
        for j in [j for j, dj in enumerate(d) if dj <= closest * (1 + 1e-9)]:
            planner.forget()
            planner.remember(Solution.of(found[j]["params"], *starts[j], found[j]["plan"].iterate))
            try:
                plan = planner.replan(**found[i]["params"])
            except SolveFailed:
                continue
            if plan.solver[-1]["status"] not in ("success", "acceptable"):
                continue
            best = found[i]["plan"].metrics["cost"]
            if plan.metrics["cost"] >= best - 1e-9 * max(1.0, abs(best)):
                continue
            if not planner.check(plan).passed:
                continue
            if log:
                log(
                    f"refined {found[i]['params']}: cost {best:.6g} -> "
                    f"{plan.metrics['cost']:.6g} (warm from {found[j]['params']})"
                )
            found[i] = {**found[i], "plan": plan, "source": f"warm from {found[j]['params']}"}
            improved += 1
    return improved


# -- command line ----------------------------------------------------------------------------
def add_parsers(sub) -> None:
    """Register the ``library`` subcommand."""
    lib = sub.add_parser("library", help="motion libraries (checked plans over a task grid)")
    lsub = lib.add_subparsers(dest="library", required=True)
    b = lsub.add_parser("build", help="plan a grid of tasks and store the checked plans")
    b.add_argument("config", help="config file or preset name")
    b.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="task.params.NAME=START:STOP:STEP",
        help="a task parameter's values (inclusive range, or a,b,c); repeatable",
    )
    b.add_argument("--out", required=True, help="library folder")
    b.add_argument(
        "--refine",
        type=int,
        default=2,
        metavar="SWEEPS",
        help="sweeps re-solving each entry warm from its nearest others, keeping a checked "
        "plan of lower cost (default 2; 0 keeps the cold plans)",
    )
    b.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a config entry")
    b.add_argument("--quiet", action="store_true")
    b.set_defaults(fn=_cmd_build)
    i = lsub.add_parser("info", help="describe a library")
    i.add_argument("lib")
    i.set_defaults(fn=_cmd_info)


def _cmd_build(args) -> int:
    log = None if args.quiet else (lambda s: print(s, flush=True))
    if args.refine < 0:
        raise ConfigError("--refine", "must be 0 or more sweeps", value=str(args.refine))
    lib = build(
        args.config,
        parse_grid(args.grid),
        args.out,
        overrides=args.set or [],
        log=log,
        refine=args.refine,
    )
    print(
        f"wrote {args.out}: {len(lib.entries)} entries, {len(lib.meta['skipped'])} skipped "
        "(failed or not passing the check)"
    )
    return 0


def _cmd_info(args) -> int:
    lib = Library.load(args.lib)
    m = lib.meta
    print(f"{args.lib}: {FORMAT} v{m['version']}, {len(m['entries'])} entries")
    print(f"  parameters: {', '.join(m['parameter_names'])}; NLP {m['nlp']['nx']} variables")
    for e in m["entries"]:
        cost = e.get("metrics", {}).get("cost")
        cold = e.get("cold_metrics", {}).get("cost")
        line = f"  {e['id']} {e['task_params']} {e['status']} {e['iterations']} it"
        if isinstance(cost, (int, float)):
            line += f", cost {cost:.6g}"
        if e.get("source", "cold") != "cold":
            was = f"; cold plan {cold:.6g}" if isinstance(cold, (int, float)) else ""
            line += f" ({e['source']}{was})"
        print(line)
    return 0


def plan_command(args) -> int:
    """``cimp plan CONFIG --library LIB``: a warm replan from the nearest library entry,
    written like ``cimp plan`` writes: ``--out`` is checked and locked before the solve and
    replaced as a whole once ``plan.json``, ``model.urdf``, ``plot.png`` (unless
    ``--no-plot``) and ``summary.json`` (with every file's sha256) are written
    (:class:`cimp.run.ResultFolder`); a folder inside the library, or holding it, is
    refused. Exit status as ``cimp plan``'s: 3 when the replan failed (its last iterate is
    written, ``result: solve_failed``), 1 when its plan fails the check."""
    import sys

    from cimp.analysis import plot_worker
    from cimp.core.errors import SolveFailed
    from cimp.planner import Planner
    from cimp.run import (
        ResultFolder,
        check_failure,
        check_out,
        json_default,
        plan_json,
        write_model,
    )

    if args.recipe:
        raise ConfigError(
            "--recipe",
            "does not apply with --library: the replan solves the library's last phase; "
            "build the library with the recipe's config instead",
            value=args.recipe,
        )
    if args.out is not None:
        out, lib = check_out(args.out), Path(args.library).expanduser().resolve()
        if out == lib or lib in out.parents or out in lib.parents:
            raise ConfigError(
                "--out",
                f"lies in the library {lib} or holds it, which a result would replace; give "
                "a folder outside it",
                value=args.out,
            )
    folder = ResultFolder(args.out) if args.out is not None else None
    try:
        planner = Planner(args.config, library=args.library, overrides=list(args.set or []))
        parts = (planner.robot, planner.task, planner.terrain)
        plot_worker.preload([type(c).__module__ for c in parts])
        error = None
        try:
            plan = planner.replan(**planner.task.parameters())
        except SolveFailed as exc:  # the last iterate is still written, marked failed
            if exc.plan is None or not exc.plan.solver:
                raise
            plan, error = exc.plan, str(exc)
        report = planner.check(plan)
        s = plan.solver[-1]
        result = "solve_failed" if error else ("ok" if report.passed else "check_failed")
        summary = {
            "result": result,
            "status": s["status"],
            "warm_start": s.get("warm_start"),
            "warm_distance": s.get("warm_distance"),
            "iterations": s["iterations"],
            "solve_time": s["solve_time"],
            "metrics": {k: v for k, v in plan.metrics.items() if isinstance(v, (int, float, str))},
            "check": report.to_dict(),
            "ok": result == "ok",
            "notes": (
                planner.task.notes(planner.robot, plan, plan.metrics) if result == "ok" else []
            ),
        }
        if "diagnosis" in plan.metrics:
            summary["diagnosis"] = plan.metrics["diagnosis"]
        if error:
            summary["error"] = error
        elif not report.passed:
            summary["error"] = check_failure(report)
        print(
            f"status: {s['status']}; warm start from the {s.get('warm_start')} entry at "
            f"distance {s.get('warm_distance', float('nan')):.4f}; {s['iterations']} "
            f"iterations; solve {s['solve_time']:.3f} s"
        )
        for note in summary["notes"]:
            print(f"note: {note}")
        verdict = "PASS" if report.passed else "FAIL"
        if error:
            print(f"independent check of the failed solve's last iterate: {verdict} (not a plan)")
        else:
            print(f"independent check: {verdict}")
        if folder is not None:
            job = None
            if not args.no_plot:  # drawn by the plot worker while the files are written
                job = plot_worker.plot_async(
                    plan, folder.tmp / "plot.png", task=planner.task, robot=planner.robot
                )
            try:
                folder.add("model.urdf", lambda p: write_model(planner.robot, p))
                folder.add("plan.json", lambda p: p.write_text(plan_json(plan)))
                if job is not None:
                    folder.add("plot.png", lambda p: job.wait())
            finally:
                if job is not None:
                    job.cancel()
            summary["files"] = dict(folder.files)
            folder.add(
                "summary.json",
                lambda p: p.write_text(json.dumps(summary, indent=1, default=json_default)),
            )
            folder.commit()
            print(f"wrote {', '.join(str(folder.path / n) for n in folder.files)}")
    finally:
        if folder is not None:
            folder.release()
    # cimp.cli.EXIT_CODES (the command line is imported by nothing): 3 solver failed,
    # 1 check failed
    if error:
        print(f"cimp: solver failed: {error}", file=sys.stderr)
        return 3
    if not report.passed:
        print(f"cimp: check failed: {summary['error']}", file=sys.stderr)
        return 1
    return 0
