"""Clean endings: a plan that ends at rest in stance carries the body weight steadily
through its last knots (no drop into a crouch, no near lift-off, no force spike)."""

from __future__ import annotations

import pytest

from cimp.core.config import load, presets
from cimp.run import plan
from cimp.tasks.jump import SUPPORT_KNOTS, final_support

#: the band the total vertical contact force must stay in over the last knots (body weights)
BAND = (0.9, 1.1)

HYL_PRESETS = [p for p in presets() if p.startswith("hyl-")]
#: the HyQ presets that plan in well under a minute; hyq-box10 (a few minutes) is covered
#: by benchmarks/endings.py (which covers every preset)
HYQ_PRESETS = ["hyq-jump", "hyq-jump-midpoint", "hyq-forward"]


def _planned(preset, overrides=()):
    """The final plan of ``preset`` and its ``(min, max)`` final support."""
    s = load(preset, list(overrides))
    result = plan(s, log=None, plot=False)
    assert result.ok, result.error
    return result.plan, final_support(s.robot, result.plan)


def _hyq(preset):
    from cimp.robots.hyq import hyq_available

    reason = "example-robot-data is not installed (pip install 'cimp[robots]')"
    return pytest.param(
        preset, marks=pytest.mark.skipif(not hyq_available(), reason=reason), id=preset
    )


@pytest.mark.parametrize("preset", HYL_PRESETS + [_hyq(p) for p in HYQ_PRESETS])
def test_the_presets_end_carrying_their_weight_steadily(preset):
    p, (lo, hi) = _planned(preset)
    assert BAND[0] <= lo and hi <= BAND[1], (
        f"{preset}: vertical force over the last {SUPPORT_KNOTS} knots spans "
        f"{lo:.2f}-{hi:.2f} body weights"
    )
    m = p.metrics
    assert m["final_support_min"] == pytest.approx(lo) and m["final_support_max"] == hi


def test_the_terminal_posture_term_makes_the_jump_drop_at_its_end():
    """The criterion discriminates: the paper's terminal posture term (weight 0.1) brings
    the drop back, a near lift-off followed by a spike of several body weights."""
    _, (lo, hi) = _planned("hyl-jump", ["task.params.terminal_weight=0.1"])
    assert lo < 0.5 and hi > 2.0


def test_discovery_explores_with_a_posture_term_the_full_phase_does_not_carry():
    s = load("hyl-step15")
    weights = {p.name: p.task_for(s.task).config.posture_weight for p in s.pipeline.phases}
    assert weights == {"centroidal": 0.1, "full": 0.0, "refined": 0.0}


def test_a_phase_task_param_the_task_lacks_is_refused_naming_the_valid_ones():
    from cimp.core.errors import ConfigError

    bad = [
        "pipeline=[{name: full, task_params: {posture_wieght: 0.1}}]",
        "recipe=null",
    ]
    with pytest.raises(ConfigError, match="posture_wieght") as err:
        load("hyl-jump", bad)
    assert "posture_weight" in str(err.value)
