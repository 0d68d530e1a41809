"""HyL's data: mass, postures, limits, static torques (the paper-era hyl-description values)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest


def test_hyl_summary_matches_paper_era_data(hyl):
    s = hyl.summary()
    assert abs(s["mass"] - 10.862) < 1e-3
    assert abs(s["weight"] - 106.555) < 1e-3
    assert abs(s["nominal_trunk_height"] - 0.5827) < 1e-3
    from cimp.tasks.jump import max_stance_trunk_height

    assert abs(max_stance_trunk_height(hyl) - 0.762) < 1e-3
    assert s["joint_names"] == ["slider", "hfe", "kfe"] and s["actuated_joints"] == ["hfe", "kfe"]
    np.testing.assert_allclose(s["position_limits"]["lower"][1:], [-0.872665, -2.443461], atol=1e-9)
    np.testing.assert_allclose(s["velocity_limits"][1:], [12.0, 12.0], atol=0)
    np.testing.assert_allclose(s["effort_limits"], [150.0, 150.0], atol=0)
    np.testing.assert_allclose(s["nominal_q"][1:], [0.6, -1.5], atol=0)


def test_highest_stance_of_a_coarse_grid_is_the_fine_grid_s(hyl):
    """The grid only seeds the refinement: 31 points per joint (the default) find the
    same highest stance as 121, on the ground and on a 10 cm step."""
    from cimp.tasks.jump import _max_stance_search, max_stance_trunk_height

    for ground in (0.0, 0.1):
        fine = _max_stance_search(hyl, ground, 121)
        assert max_stance_trunk_height(hyl, ground=ground) == pytest.approx(fine, abs=1e-12)


def test_nominal_foot_on_ground_and_ahead_of_hip(hyl):
    p = hyl.frame_position(hyl.nominal_q, "foot")
    assert abs(p[2]) < 1e-12
    assert abs(p[0] - 0.0687) < 1e-3


def test_static_stance_torques(hyl):
    """At the nominal posture, carrying m g at the foot needs (9.330, 27.600) N m."""
    sym = __import__("cimp.dynamics.symbolic", fromlist=["x"]).SymbolicRobot(hyl)
    f = np.array([[0.0], [0.0], [hyl.weight]])
    gen = np.array(sym.rnea(hyl.nominal_q, np.zeros(3), np.zeros(3), f)).reshape(-1)
    assert abs(gen[0]) < 1e-9  # the rail needs no force: lambda_n = m g balances the weight
    np.testing.assert_allclose(gen[1:], [9.330, 27.600], atol=2e-3)


def test_limit_override_changes_model():
    from cimp.robots.hyl import HyL

    weak = HyL(effort_limits={"hfe": 1.0, "kfe": 1.0})
    np.testing.assert_allclose(weak.limits()["tau_max"], [1.0, 1.0])


def test_cli_robot_json():
    r = subprocess.run(
        [sys.executable, "-m", "cimp.cli", "robot", "hyl", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    for key in (
        "name",
        "urdf",
        "mass",
        "nq",
        "nv",
        "joint_names",
        "actuated_joints",
        "contact_frames",
        "position_limits",
        "velocity_limits",
        "effort_limits",
        "nominal_q",
        "nominal_trunk_height",
        "max_stance_trunk_height",
    ):
        assert key in s
    assert s["urdf"].startswith("/") and s["urdf"].endswith("hyl.urdf")


def test_hyl_passes_robot_conformance(hyl):
    from cimp.testing import check_robot

    errors = check_robot(hyl, n_samples=100, seed=3)
    assert max(errors.values()) < 1e-9


def test_robot_conformance_catches_a_bad_nominal_posture(tmp_path):
    import pytest

    from cimp.robots.hyl import HERE
    from cimp.robots.urdf import UrdfRobot
    from cimp.testing import check_robot

    (tmp_path / "bad.yaml").write_text(
        (HERE / "hyl.yaml").read_text().replace("kfe: -1.5", "kfe: -0.1")
    )
    robot = UrdfRobot(urdf=HERE / "hyl.urdf", metadata=tmp_path / "bad.yaml")
    with pytest.raises(AssertionError, match="outside the limits"):
        check_robot(robot, n_samples=2)


def test_frame_positions_of_many_configurations_match_one_at_a_time(hyl):
    rng = np.random.default_rng(3)
    qs = hyl.nominal_q + 0.3 * rng.standard_normal((5, hyl.model.nq))
    many = hyl.frame_positions(qs, "foot")
    assert many.shape == (5, 3)
    for q, p in zip(qs, many):
        np.testing.assert_array_equal(p, hyl.frame_position(q, "foot"))
