"""Pseudo-dynamic worst cases (section 4): closed-form swings against the equations
they solve, symmetry of the lab crane, and the choices documented in the module."""

import math

import numpy as np
import pytest

from crane_gym.configio import ConfigError
from crane_gym.stability import Circular, Luff, Slew, Straight, make_motion, max_payload, worst_case
from crane_gym.stability.cable import double_pendulum_accelerations, payload_acceleration
from crane_gym.stability.pseudo_dynamic import STATIC
from crane_gym.stability.swing import (
    bang_coast_bang_swing,
    circular_swing,
    double_pendulum_modes,
    luff_swing,
    slew_swing,
    swing_components,
)

G = 9.81


def linear_pendulum_max_swing(accel, cable, n=1, dt=1e-4):
    """RK4 of phi'' = -(g/l) phi - a(t)/l, bang-coast-bang timed in phase:
    +M for (n + 1/2) periods, coast n periods, -M for (n + 1/2) periods, then free."""
    w = math.sqrt(G / cable)
    period = 2 * math.pi / w
    t1 = (n + 0.5) * period
    t2, t3 = t1 + n * period, 2 * t1 + n * period

    def a(t):
        return accel if t < t1 else 0.0 if t < t2 else -accel if t < t3 else 0.0

    def rhs(t, y):
        return np.array([y[1], -(w**2) * y[0] - a(t) / cable])

    y, t, peak = np.zeros(2), 0.0, 0.0
    while t < t3 + 2 * period:
        k1 = rhs(t, y)
        k2 = rhs(t + dt / 2, y + dt / 2 * k1)
        k3 = rhs(t + dt / 2, y + dt / 2 * k2)
        k4 = rhs(t + dt, y + dt * k3)
        y, t = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + dt
        peak = max(peak, abs(y[0]))
    return peak


def test_bang_coast_bang_worst_swing_is_four_m_over_g():
    assert bang_coast_bang_swing(1.0, G) == pytest.approx(4.0 / G)
    # the linear pendulum driven by the in-phase profile reaches the closed form
    assert linear_pendulum_max_swing(1.0, 1.0, n=1, dt=2e-3) == pytest.approx(4.0 / G, rel=5e-3)


def test_slew_swing_solves_the_steady_state_equation_for_small_angles():
    cable, radius = 1.0, 1.98
    for rate in (0.1, 0.2, 0.3):
        phi = slew_swing(rate, radius, cable, G)
        # exact root of g sin p = R w^2 cos p + l w^2 sin p cos p, by bisection
        lo, hi = 0.0, 1.0
        for _ in range(60):
            p = (lo + hi) / 2
            below = G * math.sin(p) < rate**2 * math.cos(p) * (radius + cable * math.sin(p))
            lo, hi = (p, hi) if below else (lo, p)
        assert phi == pytest.approx(lo, rel=3 * lo**2 + 1e-9)  # small-angle error is O(phi^2)
    with pytest.raises(ValueError, match="rate"):
        slew_swing(math.sqrt(G / cable), radius, cable, G)


def test_luff_swing_value():
    rate, l_b, cable = 0.59, 1.70, 1.0
    expected = l_b * rate**2 / (G - cable * rate**2) * (rate / math.sqrt(G / cable) + 1)
    assert luff_swing(rate, l_b, cable, G) == pytest.approx(expected)
    assert luff_swing(-rate, l_b, cable, G) == pytest.approx(expected)  # only |a'| enters


def test_circular_swing_balances_centrifugal_force_and_gravity():
    omega, r_p = 0.5, 3.2
    phi = circular_swing(omega, r_p, G)
    assert math.tan(phi) == pytest.approx(omega**2 * r_p / G)


def test_swing_components_reproduce_the_deflection():
    angle, direction = 0.3, math.radians(40)
    phi, theta = swing_components(angle, math.cos(direction), math.sin(direction))
    d = np.array([math.sin(phi) * math.cos(theta), math.sin(theta), -math.cos(phi) * math.cos(theta)])
    np.testing.assert_allclose(
        d, [math.sin(angle) * math.cos(direction), math.sin(angle) * math.sin(direction), -math.cos(angle)]
    )


def test_straight_swing_points_toward_the_nearer_axis(model):
    swing = 4.0 / G
    front_left = worst_case(model, 0.2, math.radians(60), Straight(1.0))
    assert (front_left.phi, front_left.theta) == (pytest.approx(swing), pytest.approx(swing))
    rear_right = worst_case(model, 0.2, math.radians(-150), Straight(1.0))
    assert (rear_right.phi, rear_right.theta) == (pytest.approx(-swing), pytest.approx(-swing))
    assert all(a == (-1.0, 0.0, 0.0) for a in front_left.accelerations)  # braking: inertia forward


def test_slew_and_circular_accelerations(model, lab):
    rate = 0.8
    slew = worst_case(model, 0.3, math.pi / 2, Slew(rate))
    assert slew.accelerations[0] == (0.0, 0.0, 0.0)  # the cart does not rotate
    boom = slew.configuration.position("boom")
    np.testing.assert_allclose(slew.accelerations[1][:2], [-(rate**2) * (boom[0] - lab.l_a), -(rate**2) * boom[1]])
    circ = worst_case(model, 0.3, 0.0, Circular(2.0))
    omega2 = (2.0 * math.tan(lab.gamma_max) / lab.l_c) ** 2
    cart = circ.configuration.position("cart")
    centre = (-lab.l_c / 2, lab.l_c / math.tan(lab.gamma_max))
    np.testing.assert_allclose(
        circ.accelerations[0][:2], [-omega2 * (cart[0] - centre[0]), -omega2 * (cart[1] - centre[1])]
    )
    assert circ.theta < 0  # left turn: the payload swings out to the right


@pytest.mark.parametrize(
    "motion", [STATIC, Straight(1.0), Slew(0.9), Luff(0.5)], ids=["static", "straight", "slew", "luff"]
)
def test_lab_crane_is_symmetric_in_beta(model, motion):
    betas = np.radians([10.0, 35.0, 90.0, 120.0, 160.0])
    plus = max_payload(model, 0.4, betas, motion)
    minus = max_payload(model, 0.4, -betas, motion)
    np.testing.assert_allclose(plus.max_payload_kg, minus.max_payload_kg, rtol=1e-6)
    np.testing.assert_allclose(plus.theta, -minus.theta, atol=1e-12)


def test_left_turn_mirrors_right_turn(model, lab):
    betas = np.radians([0.0, 45.0, 90.0, 200.0, 300.0])
    left = max_payload(model, 0.6, betas, Circular(2.0, lab.gamma_max))
    right = max_payload(model, 0.6, -betas, Circular(2.0, -lab.gamma_max))
    np.testing.assert_allclose(left.max_payload_kg, right.max_payload_kg, rtol=1e-6)


def test_make_motion_validates():
    assert make_motion("straight", accel=1.0) == Straight(1.0)
    assert make_motion("circular", speed=2.0) == Circular(2.0)
    with pytest.raises(ConfigError, match="accel"):
        make_motion("straight")
    with pytest.raises(ConfigError, match="rate"):
        make_motion("static", rate=1.0)
    with pytest.raises(ConfigError, match="speed"):
        make_motion("circular", speed=-1.0)
    with pytest.raises(ConfigError, match="steer"):
        make_motion("circular", speed=1.0, steer=0.0)
    with pytest.raises(ConfigError, match="motion"):
        make_motion("hover")
    with pytest.raises(ConfigError, match="accel"):
        make_motion("straight", accel=float("nan"))


def test_double_pendulum_modes_match_the_absolute_angle_model():
    l1, l2, m1, m2 = 0.5, 0.5, 1.0, 2.0
    omegas, shapes = double_pendulum_modes(l1, l2, m1, m2, G)
    # textbook linearization in absolute angles: M q'' + K q = 0
    mass = np.array([[(m1 + m2) * l1**2, m2 * l1 * l2], [m2 * l1 * l2, m2 * l2**2]])
    stiff = np.diag([(m1 + m2) * G * l1, m2 * G * l2])
    expected = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real))
    np.testing.assert_allclose(omegas, expected, rtol=1e-10)
    assert shapes.shape == (2, 2)


def test_cable_tension_gives_the_conical_pendulum_acceleration():
    """Tip at rest, payload on a horizontal circle: acceleration is centripetal only."""
    cable, cone = 1.0, 0.3
    rho = cable * math.sin(cone)
    omega = math.sqrt(G * math.tan(cone) / rho)
    tip = (0.0, 0.0, 2.0)
    payload = (rho, 0.0, 2.0 - cable * math.cos(cone))
    acc = payload_acceleration((0.0, 0.0, -G), (0.0, 0.0, 0.0), tip, payload, (0.0, 0.0, 0.0), (0.0, omega * rho, 0.0))
    np.testing.assert_allclose(acc, (-(omega**2) * rho, 0.0, 0.0), atol=1e-12)


def test_cable_tensions_at_rest_cancel_gravity():
    g = (0.0, 0.0, -G)
    zero = (0.0, 0.0, 0.0)
    a_hook, a_payload = double_pendulum_accelerations(
        g, zero, (0, 0, 2.0), (0, 0, 1.5), (0, 0, 1.0), zero, zero, zero, 1.0, 2.0
    )
    np.testing.assert_allclose(a_hook, zero, atol=1e-12)
    np.testing.assert_allclose(a_payload, zero, atol=1e-12)
    # a tip accelerating upward drags both masses with it
    a_hook, a_payload = double_pendulum_accelerations(
        g, (0, 0, 1.0), (0, 0, 2.0), (0, 0, 1.5), (0, 0, 1.0), zero, zero, zero, 1.0, 2.0
    )
    np.testing.assert_allclose(a_hook, (0, 0, 1.0), atol=1e-12)
    np.testing.assert_allclose(a_payload, (0, 0, 1.0), atol=1e-12)
