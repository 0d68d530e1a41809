"""Wall time of ``cimp plan hyl-jump``: the plot drawn by the plot worker or in-process.

Runs the whole command in a fresh process per run, the variants interleaved run by run
(this VM drifts within minutes), and reports medians:

* ``worker``: ``cimp plan hyl-jump --out DIR`` as shipped: a second process imports
  matplotlib while this one builds and solves, then draws ``plot.png``
  (:class:`cimp.analysis.plot_worker.PlotWorker`);
* ``in-process``: the same command with the worker switched off, so the plot is drawn
  after the solve in the same process (what a plain call of ``cimp.run.plan`` does);
* ``no-plot``: ``--no-plot``, the floor the plot adds to;
* ``baseline`` (with ``--baseline-tree PATH``): the command from another checkout of cimp
  (e.g. ``git worktree add /tmp/base REV``), run with ``PYTHONPATH=PATH``.

Each run also records the NLP build and solve times the command prints.

    PYTHONPATH=. python benchmarks/plan_wall.py [--repeats 7] [--baseline-tree PATH]
        [--out benchmarks/results/plan_wall.json]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

IN_PROCESS = (
    "import sys, cimp.analysis.plot_worker as p; p.prefetch = lambda *a: None; "
    "from cimp.cli import main; sys.exit(main(sys.argv[1:]))"
)


def _commands(baseline: str | None) -> dict:
    here = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = {
        "worker": ([sys.executable, "-m", "cimp.cli"], here, []),
        "in-process": ([sys.executable, "-c", IN_PROCESS], here, []),
        "no-plot": ([sys.executable, "-m", "cimp.cli"], here, ["--no-plot"]),
    }
    if baseline:
        env = {**os.environ, "PYTHONPATH": str(Path(baseline).resolve())}
        out["baseline"] = ([sys.executable, "-m", "cimp.cli"], env, [])
    return out


def _run(cmd, env, extra, out: Path) -> dict:
    t = time.perf_counter()
    r = subprocess.run(
        [*cmd, "plan", "hyl-jump", "--out", str(out), *extra],
        env=env,
        capture_output=True,
        text=True,
        cwd=tempfile.gettempdir(),
    )
    wall = time.perf_counter() - t
    m = re.search(r"solve ([\d.]+) s, build ([\d.]+) s", r.stdout)
    b = re.search(r"built in ([\d.]+) s", r.stdout)
    return {
        "wall": wall,
        "returncode": r.returncode,
        "solve": float(m.group(1)) if m else None,
        "build": float(m.group(2)) if m else None,
        "transcription": float(b.group(1)) if b else None,
        "plot": (out / "plot.png").is_file(),
        "stderr": r.stderr[-300:] if r.returncode else "",
    }


def main(argv=None) -> dict:
    from cimp.bench.machine import machine_info

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--baseline-tree", default=None)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    variants = _commands(args.baseline_tree)
    runs = {name: [] for name in variants}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats + 1):  # the first round warms the file cache
            for name, (cmd, env, extra) in variants.items():
                r = _run(cmd, env, extra, Path(tmp) / f"{name}-{i}")
                if r["returncode"] != 0:
                    raise SystemExit(f"{name}: exit {r['returncode']}: {r['stderr']}")
                if i > 0:
                    runs[name].append(r)
            print(
                f"round {i}: "
                + ", ".join(f"{n} {runs[n][-1]['wall']:.2f} s" for n in runs if runs[n] and i),
                flush=True,
            )
    rows = {}
    for name, rs in runs.items():
        rows[name] = {
            k: statistics.median(r[k] for r in rs)
            for k in ("wall", "solve", "build", "transcription")
        }
        rows[name]["walls"] = [r["wall"] for r in rs]
        rows[name]["plot"] = all(r["plot"] for r in rs)
    result = {"machine": machine_info(), "repeats": args.repeats, "variants": rows}
    print("| variant | wall (median) | transcription | build | solve |")
    print("|---|---|---|---|---|")
    for name, r in rows.items():
        print(
            f"| {name} | {r['wall']:.2f} s | {r['transcription']:.2f} s | {r['build']:.2f} s "
            f"| {r['solve']:.2f} s |"
        )
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()
