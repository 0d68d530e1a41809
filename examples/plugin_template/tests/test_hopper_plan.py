"""The shipped config: the hopper hops forward onto the box and stands on it."""

from __future__ import annotations

import json

import pytest

from cimp.core.config import load
from cimp.run import plan
from cimp_hopper import CONFIGS


@pytest.fixture(scope="module")
def hop(tmp_path_factory):
    out = tmp_path_factory.mktemp("hopper-box")
    return plan(load(CONFIGS / "hopper-box.yaml"), out, plot=False), out


def test_hopper_lands_on_the_box_and_passes_the_check(hop):
    outcome, out = hop
    s = outcome.summary
    assert outcome.ok, s.get("error")
    # IPOPT ends at its acceptable tolerance on this plan (the check is what judges it)
    assert s["status"] in ("success", "acceptable") and s["check"]["passed"]
    support = s["metrics"]["final_support_min"], s["metrics"]["final_support_max"]
    assert 0.9 <= support[0] and support[1] <= 1.1, support  # ends standing still on the box
    assert [p["phase"] for p in s["phases"]] == ["centroidal", "full"]
    assert s["flight"]
    foothold = s["final_foothold"]
    assert foothold["surface"] == "box0.top"
    assert 0.15 < foothold["foothold"][0] < 1.15 and foothold["foothold"][2] == pytest.approx(
        0.2, abs=1e-3
    )
    # Standing on the ground the trunk cannot rise above 0.70 m; on the box it ends higher.
    m = s["metrics"]
    assert m["final_trunk_height"] > m["max_stance_trunk_height"]
    # The hop task reports its own forward goal and the distance reached.
    assert m["goal_x"] == pytest.approx(0.45, abs=1e-12)
    assert abs(m["final_trunk_x"] - m["goal_x"]) < 0.05
    assert json.loads((out / "summary.json").read_text())["ok"]
