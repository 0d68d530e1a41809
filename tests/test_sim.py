"""MuJoCo execution of plans (cimp.sim): the generated model matches pinocchio, a standing
plan stays standing, a plan executed without torques or feedback falls, and the CLI."""

from __future__ import annotations

import argparse
import builtins

import numpy as np
import pytest


@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def standing(tmp_path_factory):
    """HyL held in its nominal posture for 0.4 s (equilibrium torques), with its model file."""
    from cimp.analysis.sequence import contact_sequence
    from cimp.core.config import build
    from cimp.run import write_model
    from cimp.warmstarts.builtin import standing_plan

    robot = build("robots", {"kind": "hyl"}, "robot")
    task = build(
        "tasks",
        {"kind": "jump", "params": {"N": 20, "h": 0.02, "goal_height": 0.5827148544304133}},
        "task",
    )
    terrain = build("terrains", {"kind": "flat"}, "terrain")
    plan = standing_plan(robot, task, terrain.geometry())
    plan.friction = robot.friction
    plan.contact_sequence = contact_sequence(plan, force_tol=0.01 * robot.weight)
    out = tmp_path_factory.mktemp("standing")
    write_model(robot, out / "model.urdf")
    plan.save(out)
    return plan, out


def test_the_package_re_exports_resolve_in_a_fresh_interpreter():
    """``from cimp.sim import SimOptions`` (and the other lazy names) work before any
    submodule is imported; an unknown name is an AttributeError naming it."""
    import subprocess
    import sys

    code = (
        "from cimp.sim import SimOptions, Executor, World, SimResult, build_mjcf\n"
        "import cimp.sim, cimp.sim.simulate as m\n"
        "assert SimOptions is m.SimOptions and callable(m.simulate)\n"
        "try:\n    cimp.sim.nope\nexcept AttributeError as e:\n    assert 'nope' in str(e)\n"
        "else:\n    raise SystemExit('no AttributeError')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]


@pytest.mark.parametrize(
    "flag, value, needle",
    [
        ("--timestep", "-1", "--timestep: must be a number > 0.0"),
        ("--control-period", "0.0001", "--control-period: must be at least the timestep"),
        ("--gain-scale", "nan", "--gain-scale: must be a number >= 0.0"),
        ("--trunk-gain-scale", "-1", "--trunk-gain-scale: must be a number >= 0.0"),
        ("--settle", "-0.5", "--settle: must be a number >= 0.0"),
    ],
)
def test_simulate_refuses_bad_settings_with_exit_2(
    mujoco, standing, flag, value, needle, capsys, tmp_path
):
    """A bad numeric option is refused by name before anything is simulated or written."""
    from cimp.cli import main

    _, out = standing
    argv = ["simulate", str(out), "--out", str(tmp_path / "sim"), "--no-gif", flag, value]
    assert main(argv) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "sim").exists()


def test_missing_mujoco_names_the_extra(monkeypatch):
    from cimp.sim import SimulatorMissing, require_mujoco

    real = builtins.__import__

    def fake(name, *a, **k):
        if name == "mujoco":
            raise ImportError("No module named 'mujoco'")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(SimulatorMissing, match=r"pip install 'cimp\[sim\]'"):
        require_mujoco()


def test_mjcf_matches_pinocchio(mujoco, standing):
    import pinocchio as pin

    from cimp.sim.mjcf import build_mjcf

    plan, out = standing
    model = pin.buildModelFromUrdf(str(out / "model.urdf"))
    m = mujoco.MjModel.from_xml_string(build_mjcf(model, plan.terrain, ["foot"]))
    d, data = mujoco.MjData(m), model.createData()
    q, v = np.array([0.7, 0.3, -1.0]), np.array([0.3, 1.0, -2.0])
    d.qpos[:], d.qvel[:] = q, v
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    np.testing.assert_allclose(M, pin.crba(model, data, q), atol=1e-12)
    np.testing.assert_allclose(d.qfrc_bias, pin.rnea(model, data, q, v, np.zeros(3)), atol=1e-12)
    pin.framesForwardKinematics(model, data, q)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "foot")
    np.testing.assert_allclose(
        d.site_xpos[site], data.oMf[model.getFrameId("foot")].translation, atol=1e-12
    )


def test_mjcf_escapes_names_from_the_urdf(mujoco, standing):
    """Joint and frame names are data from a shared URDF: quotes, angle brackets and
    ampersands stay names, not XML."""
    import pinocchio as pin

    from cimp.sim.mjcf import build_mjcf

    plan, out = standing
    model = pin.buildModelFromUrdf(str(out / "model.urdf"))
    odd = 'knee" range="0 0"/><include file="x.xml"/><joint name="&'
    model.names[model.njoints - 1] = odd
    foot = model.getFrameId("foot")
    model.frames[foot].name = "foot<&>"
    m = mujoco.MjModel.from_xml_string(build_mjcf(model, plan.terrain, ["foot<&>"], name='a"b'))
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, odd) >= 0
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "foot<&>") >= 0
    assert m.njnt == model.njoints - 1


def test_standing_plan_stays_standing(mujoco, standing):
    from cimp.sim.simulate import SimOptions, simulate

    plan, out = standing
    m = simulate(plan, out / "model.urdf", SimOptions(settle=0.3)).metrics
    assert m["standing"]
    assert abs(m["apex"]["error"]) < 5e-3
    assert all(r < 5e-3 for r in m["tracking_rms"].values())
    assert m["final_foothold"]["foot"]["surface"] == "ground"
    assert m["events"]["foot"]["liftoff"] == [] and m["events"]["foot"]["touchdown"] == []
    assert m["options"]["gains"] == {"hfe": (300.0, 10.0), "kfe": (200.0, 6.0)}


def test_plan_without_torques_or_feedback_falls(mujoco, standing):
    from cimp.sim.simulate import SimOptions, simulate

    plan, out = standing
    m = simulate(
        plan, out / "model.urdf", SimOptions(settle=0.3, ff_scale=0.0, gain_scale=0.0)
    ).metrics
    assert not m["standing"]
    assert m["final_trunk_height"]["simulated"] < m["final_trunk_height"]["threshold"]


def test_simulate_command(mujoco, standing, tmp_path):
    from cimp.sim.commands import add_parsers

    plan, out = standing
    p = argparse.ArgumentParser()
    add_parsers(p.add_subparsers(dest="command", required=True))
    args = p.parse_args(
        ["simulate", str(out), "--out", str(tmp_path), "--no-gif", "--settle", "0.2"]
    )
    assert args.fn(args) == 0
    assert (tmp_path / "sim.json").is_file() and (tmp_path / "sim.png").is_file()
    assert not (tmp_path / "sim.gif").exists()
    args = p.parse_args(
        [
            "simulate",
            str(out),
            "--out",
            str(tmp_path),
            "--no-gif",
            "--settle",
            "0.2",
            "--ff-scale",
            "0",
            "--gain-scale",
            "0",
        ]
    )
    assert args.fn(args) == 1


def test_standing_on_a_box_top(mujoco, standing, tmp_path):
    """The same posture 10 cm up, the foot on a box top: the box is simulated where the plan
    has it."""
    import shutil
    from dataclasses import replace

    from cimp.analysis.sequence import contact_sequence
    from cimp.core.plan import ContactTrack
    from cimp.sim.simulate import SimOptions, simulate

    plan, out = standing
    up = np.array([0.1, 0.0, 0.0])
    c = plan.contacts["foot"]
    box = replace(
        plan,
        q=plan.q + up,
        terrain={
            "ground_height": 0.0,
            "boxes": [{"min": [0.0, -1.0, 0.0], "max": [1.0, 1.0, 0.1]}],
        },
        contacts={"foot": ContactTrack(c.force, c.position + [0.0, 0.0, 0.1])},
        contact_sequence=[],
    )
    box.contact_sequence = contact_sequence(box, force_tol=1.0)
    shutil.copy(out / "model.urdf", tmp_path / "model.urdf")
    m = simulate(box, tmp_path / "model.urdf", SimOptions(settle=0.2)).metrics
    ff = m["final_foothold"]["foot"]
    assert ff["intended_surface"] == "box0.top" and ff["surface"] == "box0.top"
    assert abs(ff["distance"]) < 1e-3 and m["standing"]
    assert abs(m["apex"]["error"]) < 5e-3


@pytest.mark.parametrize(
    "preset",
    [
        "hyl-step10-midpoint",
        pytest.param(
            "hyl-step10",
            marks=pytest.mark.xfail(
                strict=True,
                reason="the 5 ms backward-Euler plan's foot path cuts the box between knots "
                "and, executed, meets the front face and falls back to the ground "
                "(docs/transcriptions.md; hyl-step10-midpoint keeps 1 cm clearance)",
            ),
        ),
    ],
)
def test_step_jump_plan_lands_on_the_step_top_in_simulation(mujoco, tmp_path, preset):
    """A 10 cm step-jump executed with PD + feed-forward in MuJoCo ends standing on the
    step top, its apex within 3 cm of the plan's."""
    import json

    from conftest import run_preset

    from cimp.sim.commands import add_parsers

    outcome = run_preset(preset, out=tmp_path / "plan")
    assert outcome.ok and outcome.summary["final_foothold"]["surface"] == "box0.top"
    p = argparse.ArgumentParser()
    add_parsers(p.add_subparsers(dest="command", required=True))
    args = p.parse_args(
        ["simulate", str(tmp_path / "plan"), "--out", str(tmp_path / "sim"), "--no-gif"]
    )
    assert args.fn(args) == 0
    sim = json.loads((tmp_path / "sim" / "sim.json").read_text())
    foot = sim["final_foothold"]["foot"]
    assert foot["surface"] == "box0.top" and foot["on_intended_surface"] and sim["standing"] is True
    assert abs(sim["apex"]["error"]) < 0.03
