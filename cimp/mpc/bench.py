"""``cimp bench closed-loop``: open loop vs closed-loop replanning over seeded samples.

For every scenario of :data:`cimp.mpc.scenarios.SCENARIOS` (or a chosen subset) it draws
``samples`` disturbances (magnitude uniform in the scenario's documented range, a push's
start uniform in its range; ``numpy.random.default_rng([seed, i])`` for the ``i``-th
scenario), runs each open loop and closed loop (:func:`cimp.mpc.run.run_scenario`) and
reports the success rates with 95 % Wilson intervals and the distribution of the replan
latencies measured in the loop (median, p90, over every replan of every sample). After
each run every applied replan is re-checked independently
(:meth:`~cimp.mpc.loop.MPCResult.check_applied`, not part of any latency); the counts are
in ``replan_check``.

With ``ideal`` every sample is also run closed loop with ``latency_scale = 0``: each
replan applied the moment its state was measured, as if the solver took no time. This
separates what replanning can do from what its latency on this machine allows; it is a
reference, not a result of a real controller.

The samples run in this process, one after another (the replan problems are built once
per scenario preset and reused across samples; their build time is reported apart).
Writes ``closed-loop.json`` (every sample, the aggregates and the machine) and
``closed-loop.md`` (the table).
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

from cimp.core.files import write_text_atomic


def _row(name, scenario, samples: list[dict], key: str) -> dict:
    from cimp.sweep.robustness import wilson

    n = len(samples)
    ok = sum(1 for s in samples if s[key])
    lo, hi = wilson(ok, n)
    return {"successes": ok, "n": n, "rate": ok / n if n else None, "wilson95": [lo, hi]}


def _latency(samples: list[dict], key: str = "latencies") -> dict:
    lat = np.array([x for s in samples for x in s.get(key, [])])
    if not len(lat):
        return {"count": 0, "median": None, "p90": None, "max": None}
    return {
        "count": int(len(lat)),
        "median": float(np.median(lat)),
        "p90": float(np.percentile(lat, 90)),
        "max": float(lat.max()),
    }


def main(
    out,
    *,
    samples: int = 10,
    seed: int = 0,
    scenarios: list[str] | None = None,
    ideal: bool = False,
    log=None,
) -> dict:
    """Run the benchmark and write ``closed-loop.json`` and ``closed-loop.md`` to ``out``;
    return the JSON content."""
    import pinocchio as pin

    from cimp.mpc.loop import MPCOptions, planners_for, run_mpc
    from cimp.mpc.run import run_scenario, scenario_config
    from cimp.mpc.scenarios import SCENARIOS, get
    from cimp.sim.simulate import evaluate

    say = log or (lambda s: None)
    names = list(scenarios or SCENARIOS)
    chosen = [get(n) for n in names]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()
    load_start = os.getloadavg()
    rows, all_samples = [], []
    for i, sc in enumerate(chosen):
        rng = np.random.default_rng([seed, i])
        draws = [sc.draw(rng) for _ in range(samples)]
        done = []
        data = scenario_config(sc)
        hp = planners_for(data)
        model_path = hp.nominal_planner().model_path()
        for j, d in enumerate(draws):
            run = run_scenario(sc, magnitude=d["magnitude"], start=d["start"])
            solves = run.closed.solves()
            check = run.closed.check_applied(model_path)  # after the run: not in any latency
            rec = {
                "scenario": sc.name,
                "sample": j,
                **d,
                "open_loop": run.open_success,
                "closed_loop": run.closed_success,
                "latencies": run.closed.latencies().tolist(),
                "iterations": [r.iterations for r in solves],
                "replans": len(solves),
                "failed_replans": sum(1 for r in solves if not r.applied),
                "replan_check": {"checked": check["checked"], "passed": check["passed"]},
                "closed_final_surface": run.closed.sim.metrics["final_foothold"],
                "open_final_surface": run.open_loop.metrics["final_foothold"],
            }
            if ideal:
                spec = sc.terrain_spec(data["terrain"], run.magnitude)
                world = sc.world(
                    run.closed.nominal.terrain, magnitude=run.magnitude, start=run.start
                )
                res = run_mpc(
                    data,
                    model_path,
                    world=world,
                    options=MPCOptions(latency_scale=0.0),
                    nominal=run.closed.nominal,
                    revealed=None if spec is None else (sc.reveal, spec),
                )
                from dataclasses import replace

                judged = replace(run.closed.nominal, terrain=run.terrain)
                model = pin.buildModelFromUrdf(str(model_path))
                m = evaluate(judged, model, res.sim, run.open_loop.metrics["options"]["gains"])
                rec["ideal_closed_loop"] = bool(m["standing"])
                rec["ideal_latencies"] = res.latencies().tolist()
                rec["ideal_failed_replans"] = sum(1 for r in res.solves() if not r.applied)
            done.append(rec)
            say(
                f"{sc.name} sample {j}: magnitude {d['magnitude']:g} {sc.unit}: open loop "
                f"{'ok' if rec['open_loop'] else 'FAIL'}, closed loop "
                f"{'ok' if rec['closed_loop'] else 'FAIL'}"
                + (
                    f", zero-latency {'ok' if rec['ideal_closed_loop'] else 'FAIL'}"
                    if ideal
                    else ""
                )
                + f"; {rec['replans']} replans, median latency "
                + (f"{1e3 * np.median(rec['latencies']):.0f} ms" if rec["latencies"] else "-")
                + f"; applied replans passing the check {check['passed']}/{check['checked']}"
            )
        from cimp.sim.simulate import simulate

        undisturbed = simulate(hp.nominal(), model_path)
        row = {
            "scenario": sc.name,
            "description": sc.description,
            "preset": sc.preset,
            "overrides": list(sc.overrides),
            "magnitude_range": list(sc.magnitude_range),
            "unit": sc.unit,
            "undisturbed_open_loop": bool(undisturbed.metrics["standing"]),
            "open_loop": _row("open", sc, done, "open_loop"),
            "closed_loop": _row("closed", sc, done, "closed_loop"),
            "latency": _latency(done),
            "iterations_median": _median([x for s in done for x in s["iterations"] if x >= 0]),
            "failed_replans": int(sum(s["failed_replans"] for s in done)),
            "replans": int(sum(s["replans"] for s in done)),
            "replan_check": {
                k: int(sum(s["replan_check"][k] for s in done)) for k in ("checked", "passed")
            },
            "build_time": float(sum(hp.build_time.values())),
        }
        if ideal:
            row["ideal_closed_loop"] = _row("ideal", sc, done, "ideal_closed_loop")
            row["ideal_latency"] = _latency(done, "ideal_latencies")
        rows.append(row)
        all_samples += done
    from cimp.mpc.commands import machine

    result = {
        "samples": samples,
        "seed": seed,
        "ideal": ideal,
        "rows": rows,
        "latency": _latency(all_samples),
        "wall_time": time.perf_counter() - t_all,
        "machine": {**machine(), "load_average": load_start},
        "load_average_end": os.getloadavg(),
        "records": all_samples,
    }
    write_text_atomic(out / "closed-loop.json", json.dumps(result, indent=1))
    write_text_atomic(out / "closed-loop.md", table(result))
    return result


def _median(values) -> float | None:
    return float(np.median(values)) if len(values) else None


def _pct(r: dict) -> str:
    lo, hi = r["wilson95"]
    return f"{r['successes']}/{r['n']} ({100 * lo:.0f}-{100 * hi:.0f} %)"


def _range(lo, hi) -> str:
    return f"{lo:g}" if lo == hi else f"{lo:g} to {hi:g}"


def _ms(x) -> str:
    return "-" if x is None else f"{1e3 * x:.0f}"


def table(result: dict) -> str:
    """The Markdown table of a ``closed-loop.json`` ("undisturbed": the nominal plan
    executed open loop without the disturbance)."""
    ideal = result.get("ideal")
    head = (
        "| scenario | magnitude | undisturbed | open loop | closed loop "
        + ("| closed loop, zero latency " if ideal else "")
        + "| replans (failed) | latency md / p90 ms | iterations md |"
    )
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in result["rows"]:
        lo, hi = r["magnitude_range"]
        lines.append(
            f"| {r['scenario']} | {_range(lo, hi)} {r['unit']} "
            f"| {'ok' if r['undisturbed_open_loop'] else 'FAILS'} | {_pct(r['open_loop'])} "
            f"| {_pct(r['closed_loop'])} "
            + (f"| {_pct(r['ideal_closed_loop'])} " if ideal else "")
            + f"| {r['replans']} ({r['failed_replans']}) "
            f"| {_ms(r['latency']['median'])} / {_ms(r['latency']['p90'])} "
            f"| {r['iterations_median'] if r['iterations_median'] is not None else '-'} |"
        )
    checks = [r["replan_check"] for r in result["rows"] if "replan_check" in r]
    if checks:  # results written before the check was recorded have none
        passed, checked = (sum(c[k] for c in checks) for k in ("passed", "checked"))
        lines += [
            "",
            f"Applied replans passing the independent check (pinocchio on their knots, the "
            f"exact terrain they were planned on): {passed}/{checked}.",
        ]
    return "\n".join(lines) + "\n"


#: the success columns :func:`compare` reads, with their table names
_RATES = (
    ("open_loop", "open loop"),
    ("closed_loop", "closed loop"),
    ("ideal_closed_loop", "zero latency"),
)


def compare(old: dict, new: dict) -> dict:
    """What changed between two ``closed-loop.json`` results (e.g. a stored run and a new
    one): per scenario in both, every success column whose count moved, flagged
    ``significant`` when the two 95 % Wilson intervals do not overlap, and the ratio of
    the latency medians. Scenarios in only one of them are listed. Differing samples or
    seeds, and a scenario whose magnitude range, preset or overrides changed, are reported
    (the draws or the plans then differ, so its counts compare less directly).

    Returns ``{"notes", "rows", "latency", "only_old", "only_new"}``; :func:`compare_table`
    renders it."""
    for name, r in (("old", old), ("new", new)):
        if not isinstance(r, dict) or "rows" not in r or "samples" not in r:
            raise ValueError(f"the {name} result is not a closed-loop.json (no 'rows'/'samples')")
    notes = [
        f"{key} differs: {old.get(key)} -> {new.get(key)}"
        for key in ("samples", "seed")
        if old.get(key) != new.get(key)
    ]
    a = {r["scenario"]: r for r in old["rows"]}
    b = {r["scenario"]: r for r in new["rows"]}
    rows, latency = [], []
    for name in [s for s in b if s in a]:
        for key in ("magnitude_range", "preset", "overrides"):
            if a[name].get(key) != b[name].get(key):
                notes.append(
                    f"{name}: {key} {a[name].get(key)} -> {b[name].get(key)} (another "
                    "disturbance or plan: its counts compare different things)"
                )
        for key, label in _RATES:
            x, y = a[name].get(key), b[name].get(key)
            if x is None or y is None or (x["successes"], x["n"]) == (y["successes"], y["n"]):
                continue
            (xl, xh), (yl, yh) = x["wilson95"], y["wilson95"]
            rows.append(
                {
                    "scenario": name,
                    "column": label,
                    "old": f"{x['successes']}/{x['n']}",
                    "new": f"{y['successes']}/{y['n']}",
                    "significant": yh < xl or xh < yl,
                }
            )
        mo, mn = a[name]["latency"]["median"], b[name]["latency"]["median"]
        if mo and mn:
            latency.append({"scenario": name, "old": mo, "new": mn, "ratio": mn / mo})
    return {
        "notes": notes,
        "rows": rows,
        "latency": latency,
        "only_old": [s for s in a if s not in b],
        "only_new": [s for s in b if s not in a],
    }


def compare_table(diff: dict) -> str:
    """Markdown of :func:`compare`'s result."""
    lines = [f"- {n}" for n in diff["notes"]]
    for key, what in (("only_old", "only in the old result"), ("only_new", "only in the new")):
        if diff[key]:
            lines.append(f"- {what}: {', '.join(diff[key])}")
    if diff["rows"]:
        lines += [
            "",
            "| scenario | success | old | new | intervals overlap |",
            "|---|---|---|---|---|",
        ]
        lines += [
            f"| {r['scenario']} | {r['column']} | {r['old']} | {r['new']} "
            f"| {'**no: a real change**' if r['significant'] else 'yes'} |"
            for r in diff["rows"]
        ]
    else:
        lines += ["", "No success count changed."]
    if diff["latency"]:
        lines += [
            "",
            "| scenario | latency median, old ms | new ms | new / old |",
            "|---|---|---|---|",
        ]
        lines += [
            f"| {r['scenario']} | {1e3 * r['old']:.0f} | {1e3 * r['new']:.0f} | {r['ratio']:.2f} |"
            for r in diff["latency"]
        ]
    return "\n".join(lines).lstrip("\n") + "\n"
