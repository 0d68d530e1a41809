"""Every HyL preset planned twice, IPOPT factorizing with MUMPS and with cimp's LDLᵀ
(``linear_solver: ldl`` in every IPOPT phase of the preset), one right after the other:
status, independent check, final surface, cost, iterations and solve time per run.

    PYTHONPATH=. python benchmarks/ldl_presets.py --out benchmarks/results/ldl_presets.json

A preset's IPOPT phases are those whose solver is ``ipopt`` or left out (IPOPT is the
default); other solvers (fatrop, sqpmethod) are kept as they are.
"""

from __future__ import annotations

import argparse
import copy
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

from cimp.bench.machine import machine_info

PRESETS = Path(__file__).resolve().parents[1] / "cimp" / "presets"


def with_ldl(config: dict) -> dict:
    """``config`` with ``linear_solver: ldl`` in every IPOPT solver spec."""
    c = copy.deepcopy(config)

    def ldl(spec):
        spec = dict(spec or {"kind": "ipopt"})
        if spec.get("kind", "ipopt") != "ipopt":
            return spec
        spec["params"] = {**spec.get("params", {}), "linear_solver": "ldl"}
        return spec

    for phase in c.get("pipeline", []):
        phase["solver"] = ldl(phase.get("solver"))
    if "recipe" in c:
        params = c["recipe"].setdefault("params", {})
        params["solver"] = ldl(params.get("solver"))
    return c


def run(config: dict, tmp: Path, name: str) -> dict:
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(config))
    out = tmp / name
    cmd = [sys.executable, "-m", "cimp.cli", "plan", str(path), "--no-plot", "--quiet"]
    r = subprocess.run(
        [*cmd, "--out", str(out)],
        capture_output=True,
        text=True,
    )
    try:
        s = json.loads((out / "summary.json").read_text())
    except OSError:
        return {"ok": False, "error": r.stderr[-400:]}
    return {
        "ok": bool(s.get("ok")),
        "check": bool(s.get("check", {}).get("passed")),
        "surface": (s.get("final_foothold") or {}).get("surface"),
        "cost": s.get("cost"),
        "iterations": [p["iterations"] for p in s["phases"]],
        "solve_time": s.get("solve_time"),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for p in sorted(PRESETS.glob("hyl-*.yaml")):
            config = yaml.safe_load(p.read_text())
            row = {"preset": p.stem}
            row["mumps"] = run(config, Path(tmp), f"{p.stem}-mumps")
            row["ldl"] = run(with_ldl(config), Path(tmp), f"{p.stem}-ldl")
            rows.append(row)
            print(p.stem, row["mumps"], row["ldl"], sep="\n  ", flush=True)
    Path(a.out).write_text(json.dumps({"machine": machine_info(), "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
