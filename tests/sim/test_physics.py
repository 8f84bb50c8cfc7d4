"""The PyBullet crane against physics: statics, pendulum dynamics, bucking (issue
tolerances are requirements, not targets)."""

import math

import numpy as np
import pytest

from crane_gym.sim import ZERO_COMMAND, Command, CraneSim, SimConfig
from crane_gym.stability import StabilityModel, max_payload
from crane_gym.stability.swing import double_pendulum_modes
from crane_gym.validation.manoeuvres import bang_coast_bang
from crane_gym.validation.runner import run


def settle_and_watch(sim, alpha, beta, mass, seconds):
    """Least wheels in contact over ``seconds`` at rest, checked every physics step."""
    sim.reset(alpha, beta, payload_mass=mass)
    least, first = 4, None
    for _ in range(round(seconds / (10 * sim.config.dt))):
        report = sim.step(ZERO_COMMAND, 10)
        least = min(least, report.min_wheels_in_contact)
        if report.bucked and first is None:
            first = sim.t
    return least, first


def rigid_plate_split(lab, state, masses):
    """F_i = W/4 (1 + 4 x_c x_i / l_c^2 + 4 y_c y_i / b_c^2) (model doc, section 6)."""
    total = sum(masses)
    x_c = sum(m * r[0] for m, r in zip(masses, state.positions, strict=True)) / total
    y_c = sum(m * r[1] for m, r in zip(masses, state.positions, strict=True)) / total
    wheels = [
        (-lab.l_c / 2, lab.b_c / 2),
        (lab.l_c / 2, lab.b_c / 2),
        (lab.l_c / 2, -lab.b_c / 2),
        (-lab.l_c / 2, -lab.b_c / 2),
    ]
    w = total * lab.g
    return [w / 4 * (1 + 4 * x_c * x / lab.l_c**2 + 4 * y_c * y / lab.b_c**2) for x, y in wheels]


@pytest.mark.parametrize(("alpha", "beta"), [(0.5, 0.0), (0.3, math.pi), (1.2, 2.0)])
def test_rest_wheel_forces_weight_and_split(sim, lab, alpha, beta):
    state = sim.reset(alpha, beta, payload_mass=1.0, settle=2.0)
    masses = (lab.m_c, lab.m_b, 1.0)
    weight = sum(masses) * lab.g
    assert state.wheels_in_contact == 4
    assert sum(state.wheel_forces) == pytest.approx(weight, rel=0.005)
    np.testing.assert_allclose(state.wheel_forces, rigid_plate_split(lab, state, masses), rtol=0.02)


@pytest.mark.parametrize(("alpha", "beta"), [(0.0, math.pi / 2), (0.5, 0.0), (0.8, -2.5)])
def test_rest_margin_equals_static_analytic_margin(sim, lab, alpha, beta):
    """Equal up to the lean on the tyre springs: the sim's geometry leans by the tyre
    deflection (about 0.1 deg), which turns the margin by at most that angle."""
    state = sim.reset(alpha, beta, payload_mass=1.2, settle=1.5)
    simulated = sim.margin(state)
    static = StabilityModel(lab).margin(alpha, beta, 1.2)
    lean = math.degrees(math.hypot(state.pitch, state.roll))
    assert 0.0 < lean < 0.2
    assert abs(math.degrees(simulated.margin) - math.degrees(float(static.margin))) <= lean + 0.005
    assert simulated.critical_axis == int(static.critical_axis)
    with CraneSim(lab.replace(stiff=100 * lab.stiff, damp=10 * lab.damp)) as stiff:  # a hundred times stiffer tyres
        state = stiff.reset(alpha, beta, payload_mass=1.2, settle=1.5)
        assert math.degrees(stiff.margin(state).margin) == pytest.approx(math.degrees(float(static.margin)), abs=0.005)


@pytest.mark.parametrize(
    ("pendulum", "alpha_deg", "beta_deg"),
    [
        ("single", 0, 90),
        ("single", 0, 0),
        ("single", 30, 60),
        ("single", 45, -100),
        ("double", 0, 90),
        ("double", 30, 30),
    ],
)
def test_static_max_payload_within_3_percent(lab, pendulum, alpha_deg, beta_deg):
    params = lab.replace(pendulum=pendulum)
    alpha, beta = math.radians(alpha_deg), math.radians(beta_deg)
    limit = float(max_payload(StabilityModel(params), alpha, beta).max_payload_kg)
    with CraneSim(params) as sim:
        assert settle_and_watch(sim, alpha, beta, 0.97 * limit, 3.0)[0] >= 3
        assert settle_and_watch(sim, alpha, beta, 1.03 * limit, 3.0)[0] < 3


def swing_series(sim, seconds):
    phis = []
    for _ in range(round(seconds / sim.config.dt)):
        sim.step(ZERO_COMMAND, 1, check_contacts=False)
        s = sim.state()
        phis.append((s.t, s.phi, s.phi_dot, s.phi2, s.payload_position[2], s.payload_velocity))
    return phis


def mean_period(t, x):
    down = np.where((x[:-1] > 0) & (x[1:] <= 0))[0]
    crossings = t[down] + (t[down + 1] - t[down]) * x[down] / (x[down] - x[down + 1])
    return float(np.diff(crossings).mean())


def test_single_pendulum_period(lab):
    with CraneSim(lab, SimConfig(fixed_cart=True)) as sim:
        sim.reset(0.5, math.pi, phi=math.radians(2.0))
        series = swing_series(sim, 10.0)
    t, phi = np.array([s[0] for s in series]), np.array([s[1] for s in series])
    assert mean_period(t, phi) == pytest.approx(2 * math.pi * math.sqrt(lab.l / lab.g), rel=0.01)


def test_free_swing_conserves_energy(lab):
    """Energy at the turning points (all potential there) over 10 s; within a period the
    semi-implicit integrator's energy wobbles by about w dt, which is not a loss."""
    with CraneSim(lab, SimConfig(fixed_cart=True)) as sim:
        sim.reset(0.5, math.pi, phi=math.radians(20.0))
        series = swing_series(sim, 10.0)
    rate = np.array([s[2] for s in series])
    z = np.array([s[4] for s in series])
    speed2 = np.array([np.dot(s[5], s[5]) for s in series])
    energy = 0.5 * speed2 + lab.g * z  # per kg
    turns = np.where(np.sign(rate[:-1]) != np.sign(rate[1:]))[0]
    swing_energy = lab.g * lab.l * (1 - math.cos(math.radians(20.0)))
    assert len(turns) >= 9
    assert np.ptp(energy[turns]) < 0.01 * swing_energy


@pytest.mark.parametrize("mode", [0, 1])
def test_double_pendulum_frequencies(lab, mode):
    params = lab.replace(pendulum="double")
    m2 = 1.0
    omegas, shapes = double_pendulum_modes(params.l1, params.l2, params.m1, m2, params.g)
    amp = math.radians(1.5) * shapes[:, mode] / np.max(np.abs(shapes[:, mode]))
    with CraneSim(params, SimConfig(fixed_cart=True), payload_mass=m2) as sim:
        sim.reset(0.5, math.pi, phi=float(amp[0]), phi2=float(amp[1]))
        series = swing_series(sim, 8.0)
    t, phi1 = np.array([s[0] for s in series]), np.array([s[1] for s in series])
    assert 2 * math.pi / mean_period(t, phi1) == pytest.approx(omegas[mode], rel=0.02)


def test_bang_coast_bang_swing_is_four_m_over_g(lab):
    with CraneSim(lab) as sim:
        manoeuvre = bang_coast_bang(1.0, 1.0, lab.l, lab.g, sim.config.dt, settle=4.0)
        result = run(sim, manoeuvre, 0.5, math.pi, 1.0)
    assert not result.bucked
    assert result.max_swing_rad == pytest.approx(4 * 1.0 / lab.g, rel=0.10)


def test_over_limit_payload_bucks_within_a_second(sim, model):
    limit = float(max_payload(model, 0.0, math.pi / 2).max_payload_kg)
    least, first = settle_and_watch(sim, 0.0, math.pi / 2, 1.1 * limit, 1.0)
    assert least < 3 and first is not None and first <= 1.0


def test_payload_ten_percent_under_never_bucks_but_lifts_a_wheel(sim, model):
    limit = float(max_payload(model, 0.0, math.pi / 2).max_payload_kg)
    least, _ = settle_and_watch(sim, 0.0, math.pi / 2, 0.9 * limit, 5.0)
    assert least == 3  # the empty crane is already outside the rhombus here (doc s. 6)


def test_boom_toward_a_front_wheel_lifts_exactly_one_wheel(sim, model, lab):
    beta = math.atan2(lab.b_c / 2, lab.l_c / 2 - lab.l_a)  # slew axis -> front-left wheel
    edge_limit = float(max_payload(model, 0.0, beta).max_payload_kg)
    mass = 3.0
    assert mass < edge_limit  # between the rhombus limit (already passed empty) and the edge limit
    least, _ = settle_and_watch(sim, 0.0, beta, mass, 3.0)
    state = sim.state()
    assert least == 3 and state.wheel_lift and not state.bucking
    assert state.wheel_forces[3] == 0.0  # the rear-right wheel, opposite the boom


def test_braking_force_acts_at_the_ground(lab):
    """Accelerating at a, the wheels shift M a h_com / l_c from front to rear: the base
    pushes the cart at the ground (like tyre friction), so the whole centre-of-mass
    height is the lever arm (model doc, section 4: the couple M_total M h_com)."""
    accel, payload = 0.8, 0.1
    with CraneSim(lab) as sim:
        rest = sim.reset(0.6, math.pi / 2, payload_mass=payload, settle=1.0)
        masses = (lab.m_c, lab.m_b, payload)
        total = sum(masses)
        h_com = sum(m * r[2] for m, r in zip(masses, rest.positions, strict=True)) / total
        sim.step(Command(accel, 0.0, 0.0, 0.0), 240)  # let the start transient pass
        shifts = []
        for _ in range(24):
            sim.step(Command(accel, 0.0, 0.0, 0.0), 10)
            s = sim.state()
            shifts.append((s.wheel_forces[0] + s.wheel_forces[3]) - (rest.wheel_forces[0] + rest.wheel_forces[3]))
    assert np.mean(shifts) == pytest.approx(total * accel * h_com / lab.l_c, rel=0.05)
