"""The nonlinear driven pendulum against closed forms: period, energy, steady states."""

import math

import numpy as np
import pytest

from crane_gym.dynamics import Pendulum
from crane_gym.dynamics.pendulum import energy
from crane_gym.stability.swing import double_pendulum_modes

G = 9.81
GRAVITY = (0.0, 0.0, -G)
H = 1.0 / 240.0
STILL = (np.zeros(1), np.zeros(1), np.zeros(1))


def swung(pendulum: Pendulum, angles, rates=None, n=1) -> np.ndarray:
    """State with each segment deflected by its angle in the x-z plane (absolute angles)."""
    y = pendulum.at_rest(n)
    rates = rates or [0.0] * len(angles)
    for k, (a, w) in enumerate(zip(angles, rates, strict=True)):
        y[6 * k : 6 * k + 3] = np.array([math.sin(a), 0.0, -math.cos(a)])[:, None]
        y[6 * k + 3 : 6 * k + 6] = w * np.array([math.cos(a), 0.0, math.sin(a)])[:, None]
    return y


def period(pendulum: Pendulum, y: np.ndarray, seconds: float, m_p: float = 1.0) -> float:
    """Mean period from the upward zero crossings of the top segment's x component."""
    xs, ts = [], []
    for k in range(round(seconds / H)):
        y = pendulum.step(y, STILL, m_p, H)
        xs.append(y[0, 0])
        ts.append((k + 1) * H)
    xs = np.array(xs)
    up = np.flatnonzero((xs[:-1] < 0.0) & (xs[1:] >= 0.0))
    crossings = [ts[i] + H * (-xs[i]) / (xs[i + 1] - xs[i]) for i in up]
    return float(np.mean(np.diff(crossings)))


def elliptic_k(m: float) -> float:
    """Complete elliptic integral of the first kind K(m), m = k^2, by the AGM."""
    a, b = 1.0, math.sqrt(1.0 - m)
    while abs(a - b) > 1e-15:
        a, b = (a + b) / 2.0, math.sqrt(a * b)
    return math.pi / (2.0 * a)


@pytest.mark.parametrize("amplitude", [0.05, 1.0, 2.5])
def test_single_pendulum_period_is_the_exact_nonlinear_one(amplitude):
    """T = 4 sqrt(l/g) K(sin^2(A/2)): 2 pi sqrt(l/g) for small swings, 35% longer at 2.5 rad."""
    l = 1.0
    exact = 4.0 * math.sqrt(l / G) * elliptic_k(math.sin(amplitude / 2.0) ** 2)
    measured = period(Pendulum((l,), GRAVITY), swung(Pendulum((l,), GRAVITY), [amplitude]), 4.2 * exact)
    assert measured == pytest.approx(exact, rel=1e-4)
    if amplitude == 2.5:
        assert measured > 1.3 * 2.0 * math.pi * math.sqrt(l / G)  # no small-angle linearization


@pytest.mark.parametrize("lengths,angles", [((1.0,), [2.0]), ((0.5, 0.5), [1.2, -0.7])])
def test_energy_is_conserved_with_the_tip_at_rest(lengths, angles):
    m1, m2 = 1.0, 1.5
    p = Pendulum(lengths, GRAVITY, m1)
    masses = (m2,) if len(lengths) == 1 else (m1, m2)
    y = swung(p, angles)
    e0 = energy(p.segments(y), lengths, masses, G).item()
    for _ in range(round(10.0 / H)):
        y = p.step(y, STILL, m2, H)
    drift = abs(energy(p.segments(y), lengths, masses, G).item() - e0)
    assert drift < 1e-5 * abs(e0)  # RK4 at 1/240 s: ~1e-6 of it in 10 s, chaotic double swing included
    for e, e_dot in p.segments(y):  # the constraint held
        assert np.sum(e * e, axis=0) == pytest.approx(1.0, abs=1e-12)
        assert np.sum(e * e_dot, axis=0) == pytest.approx(0.0, abs=1e-12)


def test_double_pendulum_small_swing_modes_match_the_linear_closed_form():
    """Started in a mode shape of [4.1]-[4.2] the double pendulum swings at that mode's
    frequency (phi2 there is the lower segment relative to the upper one)."""
    l1, l2, m1, m2 = 0.5, 0.5, 1.0, 2.0
    w, shapes = double_pendulum_modes(l1, l2, m1, m2, G)
    p = Pendulum((l1, l2), GRAVITY, m1)
    for k in range(2):
        phi1, phi2_rel = 0.01 * shapes[:, k] / np.max(np.abs(shapes[:, k]))
        y = swung(p, [phi1, phi1 + phi2_rel])
        assert period(p, y, 6 * 2 * math.pi / w[k], m2) == pytest.approx(2 * math.pi / w[k], rel=1e-3)


def test_constant_tip_acceleration_holds_the_tilted_equilibrium():
    """Accelerating the tip by a along x tilts the cable back by atan(a / g), and the
    payload then pulls with m sqrt(g^2 + a^2)."""
    a, m = 2.0, 1.5
    p = Pendulum((1.0,), GRAVITY)
    y = swung(p, [-math.atan2(a, G)])
    tip = (np.full(1, a), np.zeros(1), np.zeros(1))
    for _ in range(240):
        y = p.step(y, tip, m, H)
    assert y[0, 0] == pytest.approx(-math.sin(math.atan2(a, G)), abs=1e-9)
    (acc,) = p.masses_accelerations(tip, p.segments(y), m)
    tension = m * math.sqrt(sum((GRAVITY[k] - acc[k][0]) ** 2 for k in range(3)))
    assert tension == pytest.approx(m * math.hypot(G, a), rel=1e-9)


def test_conical_pendulum_keeps_its_cone():
    """A spherical swing at angle c with rate w^2 = g / (l cos c) circles at constant c."""
    l, c = 1.0, 0.6
    w = math.sqrt(G / (l * math.cos(c)))
    p = Pendulum((l,), GRAVITY)
    y = p.at_rest(1)
    y[0:3, 0] = (math.sin(c), 0.0, -math.cos(c))
    y[3:6, 0] = (0.0, w * math.sin(c), 0.0)
    for _ in range(round(5.0 / H)):
        y = p.step(y, STILL, 1.0, H)
    assert -y[2, 0] == pytest.approx(math.cos(c), abs=1e-7)


def test_batch_equals_one_by_one():
    p = Pendulum((0.5, 0.5), GRAVITY, 1.0)
    rng = np.random.default_rng(0)
    y = np.concatenate([swung(p, list(rng.uniform(-1, 1, 2)), list(rng.uniform(-1, 1, 2))) for _ in range(5)], axis=1)
    tip = tuple(rng.uniform(-3, 3, (3, 5)))
    mass = rng.uniform(0.5, 2.5, 5)
    batch = p.step(y, tip, mass, H)
    for k in range(5):
        one = p.step(y[:, k : k + 1], tuple(t[k : k + 1] for t in tip), mass[k : k + 1], H)
        np.testing.assert_array_equal(batch[:, k : k + 1], one)


def test_bad_segment_count_is_rejected():
    with pytest.raises(ValueError, match="lengths"):
        Pendulum((0.3, 0.3, 0.4), GRAVITY)
