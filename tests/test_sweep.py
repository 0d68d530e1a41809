"""Sweeps: grids, resumable jobs, Dask local clusters (loopback only), worker deaths,
identical tables serial vs cluster vs resumed, and the robustness statistics."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from cimp.core.errors import ConfigError
from cimp.sweep.engine import run_sweep
from cimp.sweep.grid import expand, parse_axis
from cimp.sweep.jobs import VOLATILE, resolve_jobs

SHORT = ["task.params.N=20"]


def _stable(rows):
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]


def _csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


# -- grids ---------------------------------------------------------------------------
def test_ranges_lists_and_zip():
    assert parse_axis("a.b=0.75:0.95:0.01").values[-1] == 0.95
    assert len(parse_axis("a.b=0.75:0.95:0.01").values) == 21
    assert parse_axis("a.b=0.1:0.3:0.1").values == (0.1, 0.2, 0.3)
    assert parse_axis("x=0.8,0.85,true,{kind: uno}").values == (0.8, 0.85, True, {"kind": "uno"})
    axes = [parse_axis("a=1,2"), parse_axis("b=3,4")]
    assert expand(axes) == [["a=1", "b=3"], ["a=1", "b=4"], ["a=2", "b=3"], ["a=2", "b=4"]]
    assert expand(axes, zip_axes=True) == [["a=1", "b=3"], ["a=2", "b=4"]]


@pytest.mark.parametrize(
    "item, match",
    [
        ("goal", "KEY=VALUES"),
        ("a=", "KEY=VALUES"),
        ("a=1:0:0.1", "start <= stop"),
        ("a=0:1:0", "step must be > 0"),
        ("a=0:x:1", "not a number"),
        ("a=0:inf:1", "not finite"),
        ("a=0:1e9:1e-3", "at most"),
    ],
)
def test_bad_axes_are_refused(item, match):
    with pytest.raises(ConfigError, match=match):
        parse_axis(item)


def test_zip_needs_equal_lengths_and_keys_once():
    with pytest.raises(ConfigError, match="same number"):
        expand([parse_axis("a=1,2"), parse_axis("b=1")], zip_axes=True)
    with pytest.raises(ConfigError, match="given twice"):
        expand([parse_axis("a=1,2"), parse_axis("a=3")])


def test_two_points_of_one_config_are_refused():
    """Two points that resolve to the same config would share one job key (one folder,
    one row for two): refused, naming --repeats; `0.8` and `0.80` are the same point."""
    points = [["task.params.goal_height=0.8"], ["task.params.goal_height=0.80"]]
    with pytest.raises(ConfigError, match="same config.*--repeats"):
        resolve_jobs("hyl-jump", SHORT, points)
    assert len(resolve_jobs("hyl-jump", SHORT, points[:1], repeats=2)) == 2


def test_a_bad_key_fails_before_anything_runs(tmp_path):
    with pytest.raises(ConfigError, match="goal_hieght"):
        resolve_jobs("hyl-jump", SHORT, [["task.params.goal_hieght=0.8"]])
    assert not list(tmp_path.iterdir())


def test_job_keys_follow_the_resolved_config():
    a = [
        resolve_jobs("hyl-jump", SHORT, [[f"task.params.goal_height={v}"]])[0]
        for v in ("0.8", "0.80")
    ]
    assert a[0].key == a[1].key  # the same config, however written
    b = resolve_jobs("hyl-jump", SHORT, [["task.params.goal_height=0.8"]], repeats=2)
    assert b[0].key != b[1].key and a[0].key == b[0].key


# -- running ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def jobs():
    points = expand([parse_axis("task.params.goal_height=0.80,0.84,0.88")])
    return resolve_jobs("hyl-jump", SHORT, points)


@pytest.fixture(scope="module")
def serial(jobs, tmp_path_factory):
    root = tmp_path_factory.mktemp("serial")
    return run_sweep(jobs, root, workers=0, progress=False), root


def test_serial_sweep_writes_a_row_and_a_folder_per_job(serial, jobs):
    rows, root = serial
    assert [r["index"] for r in rows] == [0, 1, 2]
    assert all(r["ok"] and r["check"] and r["status"] == "success" for r in rows)
    table = _csv(root / "results.csv")
    assert [t["key"] for t in table] == [j.key for j in jobs]
    assert {"metrics.apex_trunk_height", "cimp_version", "casadi_version", "worker"} <= set(
        table[0]
    )
    for j in jobs:
        assert (root / "jobs" / j.key / "result" / "plan.json").is_file()
        assert json.loads((root / "jobs" / j.key / "row.json").read_text())["key"] == j.key


def test_a_rerun_skips_finished_jobs(serial, jobs):
    rows, root = serial
    again = run_sweep(jobs, root, workers=0, progress=False)
    assert [r["started"] for r in again] == [r["started"] for r in rows]  # nothing ran again
    assert len(_csv(root / "results.csv")) == len(jobs)  # no duplicate rows


def test_local_cluster_gives_the_serial_table(serial, jobs, tmp_path):
    """A LocalCluster of two worker processes on loopback gives the same rows (timings and
    worker names aside)."""
    rows = run_sweep(jobs, tmp_path, workers=2, progress=False)
    assert _stable(rows) == _stable(serial[0])


def test_a_killed_worker_is_replaced_and_the_sweep_completes(jobs, tmp_path):
    from cimp.sweep.cluster import local_cluster

    more = resolve_jobs(
        "hyl-jump",
        ["task.params.N=30"],
        expand([parse_axis("task.params.goal_height=0.80,0.82,0.84,0.86")]),
    )
    with local_cluster(2, dashboard=False) as client:
        pids = client.run(os.getpid)  # worker address -> process id
        out = {}
        thread = threading.Thread(
            target=lambda: out.update(rows=run_sweep(more, tmp_path, client=client, progress=False))
        )
        thread.start()
        deadline = time.time() + 60
        while not client.processing() or not any(client.processing().values()):
            assert time.time() < deadline
            time.sleep(0.05)
        busy = next(addr for addr, keys in client.processing().items() if keys)
        os.kill(pids[busy], signal.SIGKILL)  # mid-sweep, a worker that is running a job
        thread.join(timeout=300)
    rows = out["rows"]
    assert len(rows) == len(more) and all(r["ok"] for r in rows), [r.get("error") for r in rows]


def _parsed(value):
    from dask.utils import parse_timedelta

    return parse_timedelta(value) if isinstance(value, str) else value


def _quiet_config() -> dict:
    """The quieted settings as a worker process sees them."""
    import dask

    from cimp.sweep.cluster import QUIET_SETTINGS

    return {k: _parsed(dask.config.get(k)) for k in QUIET_SETTINGS}


def test_the_documented_worker_configuration_is_the_local_clusters():
    """docs/sweeps.md's worker file sets what cimp's local clusters set on their workers."""
    import re

    import yaml

    from cimp.sweep.cluster import DASK_SETTINGS

    text = (Path(__file__).parents[1] / "docs" / "sweeps.md").read_text()
    block = re.search(r"```yaml\n(distributed:.*?)```", text, re.S).group(1)

    def flat(tree, prefix):
        for key, value in tree.items():
            if isinstance(value, dict):
                yield from flat(value, f"{prefix}{key}.")
            else:
                yield f"{prefix}{key}", value

    documented = dict(flat(yaml.safe_load(block), ""))
    workers = {k: v for k, v in DASK_SETTINGS.items() if not k.startswith("distributed.scheduler")}
    assert documented == workers


def test_cimp_workers_run_without_the_nanny_malloc_trim_and_dask_defaults_are_named():
    """Dask's nanny default (MALLOC_TRIM_THRESHOLD_=65536, IPOPT solves 20-35 % slower) is
    flagged on a plain LocalCluster; cimp's clusters start without it, leave the driver's
    environment as it was and give a worker one job at a time."""
    from distributed import Client, LocalCluster

    from cimp.sweep.cluster import (
        QUIET_SETTINGS,
        TRIM_VARIABLE,
        kept_environment,
        local_cluster,
        warn_slow_workers,
    )

    before = os.environ.get(TRIM_VARIABLE)
    said = []
    with (
        kept_environment(),
        LocalCluster(
            n_workers=1,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        assert len(warn_slow_workers(client, said.append)) == 1
    assert len(said) == 1 and TRIM_VARIABLE in said[0] and "docs/sweeps.md" in said[0]
    assert "profiler" in said[0]
    assert os.environ.get(TRIM_VARIABLE) == before
    # only the profiler left on: still named, and only that
    with local_cluster(
        1, dashboard=False, settings={"distributed.worker.profile.enabled": True}
    ) as client:
        assert len(warn_slow_workers(client, said.append)) == 1
    assert "profiler" in said[1] and TRIM_VARIABLE not in said[1]
    with local_cluster(1, dashboard=False) as client:
        assert warn_slow_workers(client, said.append) == []
        assert set(client.run(lambda: os.environ.get(TRIM_VARIABLE)).values()) == {None}
        # the worker processes run with Dask's bookkeeping quieted (no profiler thread)
        seen_by_workers = client.run(_quiet_config)
        assert list(seen_by_workers.values()) == [
            {k: _parsed(v) for k, v in QUIET_SETTINGS.items()}
        ]
        # one job at a time per worker (worker-saturation 1.0): the others wait at the
        # scheduler, free for whichever worker finishes first
        futures = client.map(time.sleep, [0.5] * 3, pure=False)  # one batch, as cimp submits
        seen = 0
        while not all(f.done() for f in futures):
            seen = max(seen, *(len(k) for k in client.processing().values()))
            time.sleep(0.05)
        assert seen == 1
    assert os.environ.get(TRIM_VARIABLE) == before and len(said) == 2


def test_a_solver_failure_is_a_row_not_a_crash(tmp_path):
    failing = resolve_jobs(
        "hyl-jump", SHORT + ["recipe.params.solver={kind: ipopt, params: {max_iter: 2}}"], [[]]
    )
    rows = run_sweep(failing, tmp_path, workers=0, progress=False)
    assert rows[0]["status"] == "max_iter" and not rows[0]["ok"] and "max_iter" in rows[0]["error"]


def test_two_drivers_on_one_folder_refuse(tmp_path, jobs):
    from cimp.core.errors import CimpError
    from cimp.sweep.engine import _lock

    held = _lock(tmp_path)
    try:
        with pytest.raises(CimpError, match="another sweep"):
            run_sweep(jobs[:1], tmp_path, workers=0, progress=False)
    finally:
        held.close()


def test_cli_sweep_serial(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "cimp.cli",
            "sweep",
            "hyl-jump",
            "--grid",
            "task.params.goal_height=0.8",
            "--set",
            "task.params.N=20",
            "--workers",
            "0",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    assert "1 jobs: 1 ok" in r.stdout and "1/1: 1 done" in r.stderr


# -- robustness ----------------------------------------------------------------------------
def test_wilson_interval_known_values():
    from cimp.sweep.robustness import wilson

    lo, hi = wilson(95, 100)
    assert lo == pytest.approx(0.8882, abs=1e-4) and hi == pytest.approx(0.9785, abs=1e-4)
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == pytest.approx(1.0)


def test_samples_are_seeded_and_inside_the_documented_ranges():
    from cimp.core.config import load
    from cimp.sweep.robustness import STEP_SPACE, draw_samples

    setup = load("hyl-step10")
    space, a = draw_samples(setup, 20, 7)
    assert (
        space == "step"
        and a == draw_samples(setup, 20, 7)[1]
        and a != draw_samples(setup, 20, 8)[1]
    )
    h = np.array([p["terrain.params.height"] for p in a])
    assert np.all(
        (h >= STEP_SPACE["terrain.params.height"][0])
        & (h <= STEP_SPACE["terrain.params.height"][1])
    )
    goal = np.array([p["task.params.goal_height"] for p in a])
    assert np.all(goal >= 0.772 - 1e-4)  # above every standing posture on the ground (0.762 m)
    floor = np.isclose(goal, 0.772, atol=1e-4)
    off = goal - h
    assert np.all(floor | ((off >= 0.67 - 1e-4) & (off <= 0.72 + 1e-4)))


def test_perturbed_initial_postures_stand_on_the_ground_within_the_offsets():
    """Each sample's initial posture: joints within 0.1 rad of nominal (and their limits),
    the foot exactly on the ground, accepted by the task as its knot 0; refused for a
    contact set that cannot all touch the ground."""
    from cimp.core.config import load
    from cimp.sweep.robustness import POSTURE_RANGE, draw_samples, perturbed_posture

    setup = load("hyl-step10")
    robot = setup.robot
    _, points = draw_samples(setup, 10, 3)
    act = [robot.model.joints[robot.model.getJointId(j)].idx_q for j in robot.meta.actuated_joints]
    moved = []
    for p in points:
        q = np.array(p["task.params.initial_state"]["q"])
        moved.append(np.abs(q[act] - robot.nominal_q[act]).max())
        assert moved[-1] <= POSTURE_RANGE + 1e-12
        assert abs(robot.frame_position(q, "foot")[2]) < 1e-12
    assert max(moved) > 0.05  # the postures really differ from the nominal one
    start = load(
        "hyl-step10",
        [f"task.params.initial_state={{q: {points[0]['task.params.initial_state']['q']}}}"],
    )
    q0, _ = start.task.start_state(start.robot)
    assert np.allclose(q0, points[0]["task.params.initial_state"]["q"], atol=0, rtol=0)

    class TwoFeet:  # two contact points that a joint offset moves apart in height
        def __init__(self, r):
            self.r, self.meta, self.model = r, r.meta, r.model
            self.nominal_q, self.contact_frames = r.nominal_q, ["foot", r.meta.trunk_frame]

        def frame_position(self, q, f):
            return self.r.frame_position(q, f)

    assert perturbed_posture(TwoFeet(robot), [0.05, -0.05]) is None


def test_outcome_by_range_counts_each_quarter_of_a_perturbation():
    from cimp.sweep.robustness import outcome_by_range

    points = [
        {"terrain.params.edge_x": x, "terrain.params.height": 0.1, "task.params.goal_height": 0.8}
        for x in (0.10, 0.12, 0.16, 0.20, 0.19)
    ]
    rows = [{"ok": True, "final_surface": s} for s in ("box0.top", "box0.top", "ground", "ground")]
    rows.append({"ok": False, "final_surface": "box0.top"})  # unsolved: not a discovery
    edge = outcome_by_range("step", points, rows)["keys"]["terrain.params.edge_x"]
    assert [(b["count"], b["n"]) for b in edge] == [(2, 2), (0, 0), (0, 1), (0, 2)]
    assert edge[0]["low"] == pytest.approx(0.10) and edge[-1]["high"] == pytest.approx(0.20)


def test_a_small_jump_study_reports_rates_and_reproducible_failures(tmp_path):
    from cimp.sweep.robustness import run_study

    report = run_study(
        "hyl-jump", tmp_path, samples=3, seed=1, workers=0, overrides=SHORT, progress=False
    )
    assert report["samples"] == 3 and set(report["rates"]) == {"success", "check"}
    assert (tmp_path / "robustness.png").is_file() and (tmp_path / "robustness.md").is_file()
    for f in report["failures"]:
        assert f["command"].startswith("cimp plan hyl-jump")
