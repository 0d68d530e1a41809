"""Closed-loop, contact-implicit replanning in MuJoCo: the shrinking-horizon loop.

A nominal plan is made once (the preset's own pipeline, cold) and executed by the
:class:`~cimp.sim.simulate.Executor`. Every ``period`` (a multiple of the plan's knot
spacing ``h``; default one knot) at time ``t_i = k h`` the loop

1. reads the measured state ``(q, v)`` from the simulation (the foot lifted out of the
   soft MuJoCo contact by its penetration, see :func:`measured_state`, since the planner's
   gap rows forbid penetration);
2. replans the rest of the motion with :meth:`cimp.Planner.replan`: the same task over the
   remaining ``N_i = N - k`` intervals from the measured state (``moving_start``: no
   equilibrium at knot 0), warm-started primal-dual from the current plan shifted by the
   elapsed knots (:func:`cimp.mpc.shift.shift_iterate`); a measured state the NLP
   refuses (e.g. a foot inside the terrain, see
   :meth:`~cimp.core.nlp.NLPBuilder.take_constant_rows`) is a failed replan, status
   ``refused``;
3. keeps simulating the *old* plan for the replan's measured wall time ``L`` and applies
   the new plan at ``t_i + L`` (rounded up to the next MuJoCo step), its time 0 at
   ``t_i``: the new reference starts where the new plan says the robot is at the
   application time. A failed solve leaves the old plan in place (recorded).

Replans are sequential (one solver): the next starts at the first period boundary at or
after the previous result was applied. Replanning stops once fewer than ``stop_knots``
intervals remain (default ``rest_knots + 2``, the shortest horizon the jump task accepts:
the final rest knots are not replanned); the last plan then runs to its end and the
executor holds its final posture for ``settle`` seconds.

One :class:`~cimp.Planner` per horizon ``N_i`` (and terrain) is built before the loop and
kept in a per-process cache (:class:`HorizonPlanners`); each is warmed up with one solve
from the shifted nominal plan, so solver instances exist before the loop. Build and
warm-up times are reported, not counted as latency. A terrain update (``revealed``) is a
candidate map prepared the same way: its problems and its own nominal plan (the preset's
pipeline on that map, cold) are made before the loop. At the first period at or after the
reveal that stored plan is applied at once (``MPCOptions.switch_on_reveal``; a
``library`` entry of the replans, its lookup time its latency), and the next replan is
warm-started from it shifted to the current knot instead of from the current plan, whose
footholds are on the old map.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from cimp.core.errors import CimpError, ConfigError, SolveFailed
from cimp.mpc.shift import shift_iterate

#: replan statuses that count as a solved replan (``library``: the stored plan of a
#: revealed map, applied at a terrain update)
SOLVED = ("success", "acceptable", "library")


@dataclass
class MPCOptions:
    """Settings of the closed loop (SI units)."""

    period: float = 0.025
    """Replan period (s); a multiple of the plan's knot spacing ``h``."""
    stop_knots: int | None = None
    """No replan once fewer than this many intervals remain; default the task's
    ``rest_knots + 2``."""
    replan_until: float | None = None
    """No replan starts after this time (s); default: until ``stop_knots``."""
    latency_scale: float = 1.0
    """Factor on the measured compute time before a replan is applied (1: honest; a
    slower or faster computer)."""
    solver: dict | None = None
    """Solver spec of the replans (``{kind, params}``); default :data:`REPLAN_SOLVER`."""
    switch_on_reveal: bool = True
    """At a terrain update, first apply the revealed map's stored nominal plan (a lookup,
    its measured time the latency; status ``library``), then replan from the next period
    on; False: the first action after the update is a replan (warm-started from that
    plan)."""


@dataclass
class Replan:
    """One replan: when it started (state measured) and was applied (s, simulation time),
    the remaining horizon, IPOPT iterations, measured wall latency (s) and status."""

    t_start: float
    t_apply: float
    knot: int
    N: int
    iterations: int
    latency: float
    status: str
    applied: bool
    cost: float | None = None
    terrain: str = "map"


#: IPOPT settings of the replans: an iteration cap bounds a replan's latency; a replan
#: that reaches it fails and the previous plan stays. (A wall-time cap would make the
#: outcome depend on the machine's load: at a few periods it abandons nearly every
#: replan on a loaded 2-core machine.) The optimality tolerance is 1e-5, not the offline
#: 1e-8: a replan is superseded one period later, and the last digits of optimality cost
#: most of its iterations (8 -> 2-3 median on the flat scenarios, 22 -> 8 on a step;
#: docs/mpc.md). Feasibility is not loosened: ``constr_viol_tol`` stays at the offline
#: 1e-9, and every applied replan is re-checked independently. The linear solver is cimp's
#: LDL^T (:mod:`cimp.solvers.ldl`; MUMPS, with one warning, where no C compiler is): on
#: the step scenarios it halves the replans' median latency against MUMPS.
REPLAN_SOLVER = {
    "kind": "ipopt",
    "params": {"max_iter": 100, "tol": 1.0e-5, "linear_solver": "ldl"},
}


def _with(data: dict, N: int, *, terrain: dict | None = None, solver=None) -> dict:
    """The config ``data`` for a replan over ``N`` intervals from a moving start: one
    full-dynamics phase (``single`` recipe, ``solver``, default :data:`REPLAN_SOLVER`, the
    recipe's ``transcription`` if it names one) at the task's ``h``."""
    out = {k: v for k, v in data.items() if k not in ("description", "recipe")}
    task = dict(out["task"])
    task["params"] = {**task.get("params", {}), "N": int(N), "moving_start": True}
    out["task"] = task
    params = {"solver": solver or REPLAN_SOLVER}
    transcription = (data.get("recipe") or {}).get("params", {}).get("transcription")
    if transcription is not None:  # the replans keep the config's transcription
        params["transcription"] = transcription
    out["recipe"] = {"kind": "single", "params": params}
    if terrain is not None:
        out["terrain"] = terrain
    return out


class HorizonPlanners:
    """One :class:`~cimp.Planner` per remaining horizon ``N`` of one config (and terrain),
    built on first use and kept for the life of the process (:func:`planners_for`)."""

    def __init__(self, data: dict, solver: dict | None = None):
        self.data = data
        self.solver = solver or REPLAN_SOLVER
        self.planners: dict[int, object] = {}
        self.build_time: dict[int, float] = {}
        self._nominal_planner = None
        self._nominal = None

    def nominal_planner(self):
        """The planner of the config itself (its own recipe and horizon)."""
        from cimp.core.config import parse
        from cimp.planner import Planner

        if self._nominal_planner is None:
            self._nominal_planner = Planner(parse(self.data, source="mpc nominal"))
        return self._nominal_planner

    def nominal(self):
        """The nominal plan: the config's own pipeline, cold (made once; raises
        :class:`~cimp.core.errors.SolveFailed` when it fails)."""
        if self._nominal is None:
            self._nominal = self.nominal_planner().plan()
        return self._nominal

    def get(self, N: int):
        """The planner of horizon ``N`` (built now if new; its time in :attr:`build_time`)."""
        from cimp.core.config import parse
        from cimp.planner import Planner

        if N not in self.planners:
            t0 = time.perf_counter()
            self.planners[N] = Planner(
                parse(_with(self.data, N, solver=self.solver), source=f"mpc N={N}")
            )
            self.build_time[N] = time.perf_counter() - t0
        return self.planners[N]


_CACHE: dict[str, HorizonPlanners] = {}


def planners_for(data: dict, solver: dict | None = None) -> HorizonPlanners:
    """The process-wide :class:`HorizonPlanners` of config ``data`` (a plain mapping) and
    replan ``solver`` spec (default :data:`REPLAN_SOLVER`)."""
    import json

    key = json.dumps([data, solver or REPLAN_SOLVER], sort_keys=True)
    if key not in _CACHE:
        _CACHE[key] = HorizonPlanners(data, solver)
    return _CACHE[key]


def measured_state(robot, q, v, terrain) -> tuple[np.ndarray, np.ndarray]:
    """The measured ``(q, v)`` made admissible for the planner: coordinates a hair past
    their position limits are put back on them (MuJoCo's joint stops are soft; the plan's
    knot 0 is this state, and the check holds every knot to the limits), actuated joint
    speeds past their velocity limits likewise (the planned torques keep a joint within
    them only at the knots: between knots, or after a disturbance, the executed joint may
    pass them), then a contact
    point below the exact terrain (MuJoCo's contacts are soft, the planner's gap rows
    hard) is lifted out by raising the base along its vertical axis by the deepest
    penetration."""
    from cimp.core.geometry import terrain_distance

    model = robot.model
    q = np.clip(
        np.array(q, float),
        np.asarray(model.lowerPositionLimit, float),
        np.asarray(model.upperPositionLimit, float),
    )
    v = np.array(v, float)
    act = list(robot.actuated_v_indices)
    vmax = np.asarray(model.velocityLimit, float)[act]
    limited = vmax > 0  # 0: no limit
    idx = np.asarray(act)[limited]
    v[idx] = np.clip(v[idx], -vmax[limited], vmax[limited])
    depth = 0.0
    for f in robot.contact_frames:
        d, _, _ = terrain_distance(terrain, robot.frame_position(q, f))
        depth = max(depth, -float(d))
    if depth > 0.0:
        q[robot.meta.base_height_index] += depth + 1e-7
    return q, v


@dataclass
class MPCResult:
    """A closed-loop run: the nominal plan, the simulation, every replan, the plans that
    were applied (with their start time) and the build times."""

    nominal: object
    sim: object
    replans: list[Replan]
    applied: list[tuple[float, object]]
    build_time: dict = field(default_factory=dict)
    options: MPCOptions = field(default_factory=MPCOptions)

    def check_applied(self, model_path) -> dict:
        """Re-check every applied replan independently (:func:`cimp.analysis.check.
        check_plan`: pinocchio's algorithms on its knots, the exact terrain it was planned
        on), after the run, so the check's time is not part of any latency. Returns
        ``{"checked", "passed", "failures": [{"t_start", "failed"}]}``."""
        from cimp.analysis.check import check_plan

        failures, checked = [], 0
        for t_start, plan in self.applied[1:]:  # the first is the nominal, checked apart
            report = check_plan(plan, model_path)
            checked += 1
            if not report.passed:
                failures.append({"t_start": float(t_start), "failed": report.failed()})
        return {"checked": checked, "passed": checked - len(failures), "failures": failures}

    def solves(self) -> list[Replan]:
        """The replans that solved an NLP (not the ``library`` switches of a terrain
        update)."""
        return [r for r in self.replans if r.status != "library"]

    def latencies(self) -> np.ndarray:
        """Measured wall latency (s) of every replan that solved an NLP."""
        return np.array([r.latency for r in self.solves()])

    def summary(self) -> dict:
        """Replan counts and latency / iteration statistics (JSON-friendly; the
        ``library`` switches are counted apart and are not in the statistics)."""
        solves = self.solves()
        lat = self.latencies()
        its = np.array([r.iterations for r in solves])
        ok = [r for r in solves if r.status in SOLVED]
        return {
            "replans": len(solves),
            "library_switches": len(self.replans) - len(solves),
            "solved": len(ok),
            "failed": len(solves) - len(ok),
            "latency_median": float(np.median(lat)) if len(lat) else None,
            "latency_p90": float(np.percentile(lat, 90)) if len(lat) else None,
            "latency_max": float(lat.max()) if len(lat) else None,
            "iterations_median": float(np.median(its)) if len(its) else None,
            "iterations_max": int(its.max()) if len(its) else None,
            "build_time_total": float(sum(self.build_time.values())),
            "options": asdict(self.options),
        }


def run_mpc(
    config,
    model_path,
    *,
    world=None,
    options: MPCOptions | None = None,
    sim_options=None,
    nominal=None,
    revealed=None,
    log=None,
) -> MPCResult:
    """Run the closed loop (see the module docstring).

    ``config`` is a config mapping (as read from a preset); ``world`` the simulated world
    (:class:`~cimp.sim.simulate.World`); ``nominal`` the nominal plan if already made;
    ``revealed`` an optional ``(t_reveal, terrain_spec)``: from ``t_reveal`` on the replans
    plan on that terrain (the map update) with planners built before the loop.
    """
    from cimp.planner import Solution
    from cimp.sim.simulate import Executor, SimOptions

    opt = options or MPCOptions()
    sim_opt = sim_options or SimOptions()
    say = log or (lambda s: None)
    data = dict(config)
    planners = {"map": planners_for(data, opt.solver)}
    if revealed is not None:
        planners["revealed"] = planners_for({**data, "terrain": revealed[1]}, opt.solver)
    if nominal is None:
        nominal = planners["map"].nominal()
    N, h = nominal.N, nominal.h
    k_period = int(round(opt.period / h))
    if k_period < 1 or abs(k_period * h - opt.period) > 1e-9:
        raise CimpError(
            f"--period {opt.period} s is not a positive multiple of the plan's knot spacing "
            f"h = {h} s"
        )
    first = planners["map"].get(N - k_period)
    rest = int(getattr(first.task.config, "rest_knots", 0))
    stop = opt.stop_knots if opt.stop_knots is not None else rest + 2
    until = opt.replan_until if opt.replan_until is not None else math.inf
    starts = [k for k in range(k_period, N + 1, k_period) if N - k >= stop and k * h <= until]

    # -- build (and warm up) every planner before the loop --------------------------------
    build = {}
    src_nlp = planners["map"].nominal_planner().last_problem.nlp
    # the nominal plan of each map: the revealed map's is prepared ahead with its problems
    # (a motion library of the candidate maps) and is the warm start of the first replan
    # after the reveal
    sources = {"map": (nominal, src_nlp)}
    if revealed is not None:
        t0 = time.perf_counter()
        hp = planners["revealed"]
        sources["revealed"] = (hp.nominal(), hp.nominal_planner().last_problem.nlp)
        build["revealed:nominal"] = time.perf_counter() - t0
    for name, hp in planners.items():
        src_plan, src = sources[name]
        it0 = src_plan.iterate
        for k in starts:
            if name == "revealed" and k * h < revealed[0] - 1e-9:
                continue
            p = hp.get(N - k)
            if not getattr(p, "_mpc_warm", False):
                t0 = time.perf_counter()
                dst = p.last_problem.nlp
                x, lx, lg = shift_iterate(src, it0["x"], it0["lam_x"], it0["lam_g"], dst, k)
                q0, v0 = src_plan.q[k], src_plan.v[k]
                p.forget()
                p.remember(Solution(dict(p.task.parameters()), q0, v0, x, lx, lg, dst.signature()))
                try:
                    p.replan(initial_state=(q0, v0))
                except (SolveFailed, ConfigError):
                    pass
                p.forget()
                p._mpc_warm = True
                hp.build_time[N - k] = hp.build_time.get(N - k, 0.0) + time.perf_counter() - t0
            build[f"{name}:N={N - k}"] = hp.build_time[N - k]
    say(f"built {len(build)} replan problems in {sum(build.values()):.1f} s")

    # -- the loop ----------------------------------------------------------------------
    ex = Executor(nominal, model_path, sim_opt, world)
    robot = planners["map"].get(N - k_period).robot
    cur = {"plan": nominal, "knot": 0, "nlp": src_nlp, "iterate": nominal.iterate}
    switched = False
    applied = [(0.0, nominal)]
    replans: list[Replan] = []
    dt = sim_opt.timestep
    k = k_period
    while k in starts or (starts and k < starts[-1]):
        if k not in starts:
            k += k_period
            continue
        t_i = k * h
        ex.step_until(t_i)
        which = "revealed" if revealed is not None and t_i >= revealed[0] - 1e-9 else "map"
        library = False
        if which == "revealed" and not switched:  # the map changed: start from its plan
            t0 = time.perf_counter()
            plan_r, nlp_r = sources["revealed"]
            cur = {"plan": plan_r, "knot": 0, "nlp": nlp_r, "iterate": plan_r.iterate}
            switched = True
            library = opt.switch_on_reveal  # apply the stored plan of the new map now
        if library:
            new, dst, status, iters, cost = plan_r, nlp_r, "library", 0, None
            t_ref, knot_ref = 0.0, 0
        else:
            p = planners[which].get(N - k)
            t0 = time.perf_counter()  # the latency counts the state read and the shift too
            q, v = measured_state(robot, *ex.state(), p.terrain.geometry())
            dst = p.last_problem.nlp
            it = cur["iterate"]
            shift = k - cur["knot"]
            x, lx, lg = shift_iterate(cur["nlp"], it["x"], it["lam_x"], it["lam_g"], dst, shift)
            p.forget()
            p.remember(Solution(dict(p.task.parameters()), q, v, x, lx, lg, dst.signature()))
            try:
                new = p.replan(initial_state=(q, v))
                stats = new.solver[-1]
                status, iters, cost = stats["status"], int(stats["iterations"]), stats.get("cost")
            except SolveFailed as exc:
                (status, iters), new, cost = _failure(exc), None, None
            except ConfigError as exc:  # a measured state the NLP refuses (a foot in the terrain)
                status, iters, new, cost = "refused", 0, None, None
                say(f"t = {t_i:.3f} s: the measured state was refused: {exc}")
            t_ref, knot_ref = t_i, k
        latency = time.perf_counter() - t0
        t_apply = t_i + math.ceil(opt.latency_scale * latency / dt - 1e-9) * dt
        ok = new is not None and status in SOLVED
        ex.step_until(t_apply)
        if ok:
            ex.set_reference(new, t_ref)
            cur = {"plan": new, "knot": knot_ref, "nlp": dst, "iterate": new.iterate}
            applied.append((t_ref, new))
        replans.append(
            Replan(
                t_start=float(t_i),
                t_apply=float(t_apply),
                knot=int(k),
                N=int(N - k),
                iterations=iters,
                latency=float(latency),
                status=status,
                applied=bool(ok),
                cost=None if cost is None else float(cost),
                terrain=which,
            )
        )
        if library:
            say(f"t = {t_i:.3f} s: terrain update, applied the stored plan of the new map")
        else:
            say(
                f"t = {t_i:.3f} s: N = {N - k}, {status}, {iters} it, {1e3 * latency:.1f} ms"
                + ("" if ok else " (kept the previous plan)")
            )
        k += k_period
        while k * h < t_apply - 1e-9:
            k += k_period
    ex.step_until(nominal.t[-1] + sim_opt.settle)
    res = ex.result()
    return MPCResult(nominal, res, replans, applied, build, opt)


def _failure(exc) -> tuple[str, int]:
    """``(status, iterations)`` of a failed replan from its exception's partial plan
    (``("failed", -1)`` when it carries none)."""
    plan = getattr(exc, "plan", None)
    try:
        s = plan.solver[-1]
        return str(s["status"]), int(s["iterations"])
    except (AttributeError, IndexError, KeyError, TypeError):
        return "failed", -1
