"""Geometry of section 2 and the D'Alembert wrench."""

import math

import numpy as np
import pytest

from crane_gym.stability import net_wrench
from crane_gym.stability.geometry import cable_direction, configuration, gravity_vector, support_polygon


def test_wheels_clockwise_from_rear_left(lab):
    w = np.array(support_polygon(lab))
    np.testing.assert_allclose(w, [[-0.55, 0.35, 0], [0.55, 0.35, 0], [0.55, -0.35, 0], [-0.55, -0.35, 0]])


def test_boom_straight_up_and_forward(lab):
    up = configuration(lab, math.pi / 2, 0.0)
    np.testing.assert_allclose(up.tip, [0.30 + 0.28, 0.0, 0.28 + 0.14 + 1.70], atol=1e-12)
    left = configuration(lab, 0.0, math.pi / 2)
    np.testing.assert_allclose(left.tip, [0.30, 0.28 + 1.70, 0.42], atol=1e-12)
    np.testing.assert_allclose(left.position("boom"), [0.30, 0.28 + 0.80, 0.42], atol=1e-12)
    np.testing.assert_allclose(left.position("payload"), [0.30, 1.98, 0.42 - 1.0], atol=1e-12)
    np.testing.assert_allclose(left.position("cart"), [0.12, 0.0, 0.28])


def test_cable_direction_is_the_doc_rotation():
    phi, theta = 0.3, -0.2
    ry = np.array([[math.cos(-phi), 0, math.sin(-phi)], [0, 1, 0], [-math.sin(-phi), 0, math.cos(-phi)]])
    rx = np.array([[1, 0, 0], [0, math.cos(theta), -math.sin(theta)], [0, math.sin(theta), math.cos(theta)]])
    np.testing.assert_allclose(cable_direction(phi, theta, math), ry @ rx @ [0, 0, -1], atol=1e-15)
    assert cable_direction(0.3, 0.0, math)[0] > 0  # positive phi: forward
    assert cable_direction(0.0, 0.3, math)[1] > 0  # positive theta: left


def test_double_pendulum_in_line_puts_payload_where_the_single_one_hangs(lab):
    single = configuration(lab, 0.4, 1.0, 0.2, -0.1)
    double = configuration(lab.replace(pendulum="double"), 0.4, 1.0, 0.2, -0.1)
    np.testing.assert_allclose(double.position("payload"), single.position("payload"), atol=1e-12)
    hook = np.array(double.position("hook"))
    np.testing.assert_allclose(np.linalg.norm(hook - np.array(double.tip)), lab.l1)
    bent = configuration(lab.replace(pendulum="double"), 0.4, 1.0, 0.2, -0.1, 0.3, 0.2)
    seg2 = np.array(bent.position("payload")) - np.array(bent.position("hook"))
    seg1 = hook - np.array(double.tip)
    assert np.linalg.norm(seg2) == pytest.approx(lab.l2)
    cos = seg1 @ seg2 / (np.linalg.norm(seg1) * np.linalg.norm(seg2))
    assert math.acos(cos) == pytest.approx(math.acos(math.cos(0.3) * math.cos(0.2)))  # relative bend


def test_gravity_on_a_slope(lab):
    assert gravity_vector(lab) == (-0.0, -0.0, -lab.g)
    gx, gy, _ = gravity_vector(lab, slope_pitch=0.1)
    assert gx < 0 and gy == 0  # front up: gravity pulls toward the rear
    _, gy, _ = gravity_vector(lab, slope_roll=0.1)
    assert gy < 0  # left up: gravity pulls to the right
    assert math.hypot(*gravity_vector(lab, 0.2, -0.3)) == pytest.approx(lab.g)


def test_uniform_acceleration_gives_no_moment():
    masses = (2.0, 3.0, 5.0)
    pos = ((0, 0, 1.0), (1.0, 2.0, 0.5), (-1.0, 0.5, 2.0))
    acc = ((1.5, -0.5, 0.0),) * 3
    p_c, f_r, n_r = net_wrench(masses, pos, (0, 0, -9.81), acc)
    np.testing.assert_allclose(p_c, [-0.2, 0.85, 1.35])  # (sum m r) / 10 kg
    np.testing.assert_allclose(f_r, [-15.0, 5.0, -98.1])
    np.testing.assert_allclose(n_r, 0.0, atol=1e-12)


def test_single_accelerated_body_moment():
    masses = (1.0, 1.0)
    pos = ((0, 0, 0), (2.0, 0, 0))
    _, f_r, n_r = net_wrench(masses, pos, (0, 0, 0), ((0, 0, 0), (0, -3.0, 0)))
    # body 2 at +1 m from P_c feels the D'Alembert force +3 N along y: moment +3 N m about z
    np.testing.assert_allclose(n_r, [0, 0, 3.0])
    np.testing.assert_allclose(f_r, [0, 3.0, 0])
