"""Maximum payload: moment balance about the tipping edge, monotonicity, edge cases,
and the figures the model doc quotes for the lab crane."""

import math

import numpy as np
import pytest

from crane_gym.stability import Circular, Slew, Straight, max_payload, worst_beta_max_payload
from crane_gym.stability.geometry import configuration

BETAS = np.radians(np.arange(0.0, 360.0, 5.0))


def test_side_limit_is_the_moment_balance_about_the_left_edge(model, lab):
    # boom to the left, horizontal: every weight's arm about the left edge y = b_c/2
    edge = lab.b_c / 2
    boom_y = lab.l_a2 + lab.l_bcom
    payload_y = lab.l_a2 + lab.l_b
    expected = (lab.m_c * (edge - lab.b_com) - lab.m_b * (boom_y - edge)) / (payload_y - edge)
    res = max_payload(model, 0.0, math.pi / 2)
    assert res.max_payload_kg == pytest.approx(expected, abs=2e-6)
    assert res.critical_axis == 0  # left edge
    assert expected == pytest.approx(1.76, abs=0.005)  # "under 2 kg" (environment issue), "1.8" (doc s.6)


def test_result_sits_on_the_sign_change(model):
    res = max_payload(model, 0.3, BETAS, Straight(0.8))

    def margin(m):
        return model.margin(0.3, BETAS, m, res.phi, res.theta, accelerations=[(-0.8, 0.0, 0.0)] * 3).margin

    finite = ~res.capped
    assert np.all(margin(res.max_payload_kg)[finite] > 0)
    assert np.all(margin(res.max_payload_kg + 2e-6)[finite] < 0)


def test_monotone_in_motion_magnitude(model):
    for motions in (
        [Straight(a) for a in (0.25, 0.5, 1.0, 1.5)],
        [Circular(v) for v in (0.5, 1.0, 2.0, 3.0)],
        [Slew(w) for w in (0.3, 0.6, 0.9, 1.2)],
    ):
        kg = np.array([max_payload(model, 0.5, BETAS, m).max_payload_kg for m in motions])
        # circular at the inner side can gain; check where it tips: the outer half
        outer = math.pi < BETAS if isinstance(motions[0], Circular) else np.ones_like(BETAS, bool)
        assert np.all(np.diff(kg[:, outer], axis=0) <= 1e-6), motions[0]


def test_static_limit_grows_with_luff_toward_the_side(model):
    kg = max_payload(model, np.radians(np.arange(0, 81, 5)), math.pi / 2).max_payload_kg
    assert np.all(np.diff(kg) > 0)


def test_zero_when_the_empty_crane_tips(model):
    res = max_payload(model, math.radians(45), math.radians(270), Circular(3.0))
    assert res.max_payload_kg == 0.0 and not res.capped


def test_cap_when_it_never_tips(model):
    res = max_payload(model, math.radians(80), math.pi, cap=500.0)
    assert res.capped and res.max_payload_kg == 500.0
    tip = configuration(model.params, math.radians(80), math.pi).tip
    assert -model.params.l_c / 2 < tip[0] < model.params.l_c / 2  # payload above the support


def test_double_pendulum_static_limit_is_single_minus_hook(model, double_model, lab):
    single = max_payload(model, 0.3, BETAS).max_payload_kg
    double = max_payload(double_model, 0.3, BETAS).max_payload_kg
    np.testing.assert_allclose(double, np.maximum(single - lab.m1, 0.0), atol=1e-5)


def test_worst_beta_is_the_minimum_of_the_three(model):
    alphas = np.radians([0.0, 20.0, 50.0])
    worst = worst_beta_max_payload(model, alphas, Slew(0.73))
    each = [max_payload(model, alphas, math.radians(b), Slew(0.73)).max_payload_kg for b in (0, 90, 270)]
    np.testing.assert_allclose(worst.max_payload_kg, np.min(each, axis=0))


def test_empty_crane_on_three_wheels_still_carries_1_8_to_5_kg(model, lab):
    """Doc section 6: at low luff, the boom slewed toward a side or a front wheel alone
    puts the centre of mass outside the rhombus (one wheel unloads), "while the edge
    limit still allows 1.8-5 kg of payload"."""
    betas = np.radians(np.arange(0.0, 181.0, 1.0))
    config = configuration(lab, 0.0, betas, xp=np)
    (cx, cy, _), (bx, by, _) = config.positions[0], config.positions[1]
    x_c = (lab.m_c * cx + lab.m_b * bx) / (lab.m_c + lab.m_b)
    y_c = (lab.m_c * cy + lab.m_b * by) / (lab.m_c + lab.m_b)
    outside = 2 * np.abs(x_c) / lab.l_c + 2 * np.abs(y_c) / lab.b_c > 1.0
    front_wheel = math.atan2(lab.b_c / 2, lab.l_c / 2 - lab.l_a)
    assert outside[90] and outside[round(math.degrees(front_wheel))] and not outside[0] and not outside[180]
    kg = max_payload(model, 0.0, betas[outside]).max_payload_kg
    assert round(kg.min(), 1) == 1.8 and round(kg.max()) == 5  # the doc's rounded figures


def test_bad_inputs(model):
    with pytest.raises(ValueError, match="alpha"):
        max_payload(model, float("nan"), 0.0)
    with pytest.raises(ValueError, match="rate"):
        max_payload(model, 0.0, 0.0, Slew(4.0))
    with pytest.raises(ValueError, match="cap"):
        max_payload(model, 0.0, 0.0, cap=-1.0)


def test_margin_and_max_payload_disagree_in_trend_toward_the_rear(model):
    """Doc section 3: luffing up with the boom over the rear lowers the margin (about
    the side axes) while the maximum payload still grows."""
    alphas = np.radians([0.0, 30.0, 60.0, 80.0])
    margin = model.margin(alphas, math.pi, 3.0).margin
    kg = max_payload(model, alphas, math.pi).max_payload_kg
    assert np.all(np.diff(margin) < 0) and np.all(np.diff(kg) > 0)
