"""CraneSim as an API: state readout, commands, errors, determinism, several instances."""

import math

import numpy as np
import pytest

from crane_gym.configio import ConfigError
from crane_gym.dynamics.drive import Drive, point_acceleration
from crane_gym.sim import ZERO_COMMAND, Command, CraneSim, SimConfig


def test_swing_readout_matches_the_initial_swing(lab):
    with CraneSim(lab) as sim:
        state = sim.reset(0.6, 1.0, phi=0.2, theta=-0.1)
        assert (state.phi, state.theta) == (pytest.approx(0.2, abs=2e-3), pytest.approx(-0.1, abs=2e-3))
    with CraneSim(lab.replace(pendulum="double")) as sim:
        state = sim.reset(0.6, 1.0, phi=0.15, theta=0.05, phi2=-0.1, theta2=0.08)
        got = (state.phi, state.theta, state.phi2, state.theta2)
        np.testing.assert_allclose(got, (0.15, 0.05, -0.1, 0.08), atol=3e-3)


def test_swing_rates_match_finite_differences(lab):
    with CraneSim(lab, SimConfig(fixed_cart=True)) as sim:
        sim.reset(0.6, 1.0, phi=0.2, theta=-0.1)
        sim.step(ZERO_COMMAND, 20, check_contacts=False)
        a = sim.state()
        sim.step(ZERO_COMMAND, 1, check_contacts=False)
        b = sim.state()
    dt = b.t - a.t
    assert (b.phi - a.phi) / dt == pytest.approx(0.5 * (a.phi_dot + b.phi_dot), rel=0.02, abs=1e-3)
    assert (b.theta - a.theta) / dt == pytest.approx(0.5 * (a.theta_dot + b.theta_dot), rel=0.02, abs=1e-3)


def test_driving_straight_and_on_a_circle(lab):
    with CraneSim(lab) as sim:
        sim.reset(0.5, math.pi, payload_mass=0.5)
        sim.step(Command(1.0, 0.0, 0.0, 0.0), 240)  # 1 s at 1 m/s^2
        state = sim.state()
        assert state.v == pytest.approx(1.0) and state.x == pytest.approx(0.5, rel=0.02) and abs(state.y) < 1e-6
        gamma = lab.gamma_max
        sim.step(Command(0.0, 0.5, 0.0, 0.0), round(gamma / 0.5 * 240))
        centre = None
        path = []
        for _ in range(60):
            sim.step(ZERO_COMMAND, 10)
            s = sim.state()
            rear = (s.x - lab.l_c / 2 * math.cos(s.psi), s.y - lab.l_c / 2 * math.sin(s.psi))
            path.append(rear)
        path = np.array(path)
        centre = path.mean(axis=0) if centre is None else centre
    # the rear axle runs on a circle of radius l_c / tan(gamma) [3.16]
    a = np.column_stack([2 * path, np.ones(len(path))])
    cx, cy, k = np.linalg.lstsq(a, (path**2).sum(axis=1), rcond=None)[0]
    assert math.sqrt(k + cx**2 + cy**2) == pytest.approx(lab.l_c / math.tan(sim.steer_max), rel=0.01)


def test_rate_and_range_limits(lab):
    cfg = SimConfig()
    with CraneSim(lab, cfg) as sim:
        sim.reset(0.5, 0.0, payload_mass=0.5)
        sim.step(Command(0.0, 0.0, 2.0, 1.0), 960)
        s = sim.state()
        assert sim.drive.beta_dot == cfg.slew_rate_max and s.beta_dot == pytest.approx(cfg.slew_rate_max, abs=1e-4)
        assert s.alpha <= cfg.luff_max + 1e-3  # braked to a stop at the top of the range
        assert abs(sim.drive.alpha_dot) < 1e-6


@pytest.mark.parametrize(
    ("command", "field"),
    [
        (Command(float("nan"), 0, 0, 0), "accel"),
        (Command(0, float("inf"), 0, 0), "steer_rate"),
        (Command(0, 0, 9.0, 0), "slew_accel"),
    ],
)
def test_bad_commands_raise(sim, command, field):
    sim.reset(0.5, 0.0)
    with pytest.raises(ValueError, match=field):
        sim.step(command)


def test_bad_setup_raises(lab):
    with pytest.raises(ValueError, match="payload_mass"):
        CraneSim(lab, payload_mass=0.0)
    with CraneSim(lab) as sim:
        with pytest.raises(ValueError, match="alpha"):
            sim.reset(math.radians(85), 0.0)
        with pytest.raises(ValueError, match="phi"):
            sim.reset(0.5, 0.0, phi=float("nan"))
        with pytest.raises(ValueError, match="payload_mass"):
            sim.reset(0.5, 0.0, payload_mass=-1.0)
    with pytest.raises(ConfigError, match="dt"):
        SimConfig(dt=0.1)
    with pytest.raises(ConfigError, match="solver_iterations"):
        SimConfig(solver_iterations=0)


def trajectory(sim, steps=60):
    sim.reset(0.4, 0.3, payload_mass=1.3, phi=0.05)
    out = []
    for k in range(steps):
        sim.step(Command(0.8 * math.sin(k / 7), 0.2, 0.5 * math.cos(k / 5), -0.3), 10)
        s = sim.state()
        out.append((s.x, s.y, s.psi, s.phi, s.theta, s.pitch, *s.wheel_forces))
    return np.array(out)


def test_deterministic_across_resets_and_instances(lab):
    with CraneSim(lab) as a, CraneSim(lab) as b:
        first = trajectory(a)
        assert np.array_equal(first, trajectory(a))  # same instance after reset
        assert np.array_equal(first, trajectory(b))  # another instance in the same process


def test_margin_uses_model_accelerations(lab):
    """Braking hard toward the front lowers the margin about the front axis."""
    with CraneSim(lab) as sim:
        rest = sim.reset(0.3, 0.0, payload_mass=1.0)
        sim.step(Command(2.0, 0.0, 0.0, 0.0), 120)
        sim.step(Command(-2.0, 0.0, 0.0, 0.0), 1)
        braking = sim.state()
        assert braking.accelerations[0][0] == pytest.approx(-2.0)
        assert sim.margin(braking).axis_angles[1] < sim.margin(rest).axis_angles[1]


def test_point_acceleration_of_a_turning_base():
    drive = Drive(v=2.0, gamma=0.3, v_dot=0.5, gamma_dot=0.1)
    l_c = 1.1
    w = drive.v * math.sin(drive.gamma) / l_c
    # the cart centre at speed v_C turns at w: centripetal w * |v_C| plus tangential parts
    ax, ay, _ = point_acceleration(drive, l_c, (0.0, 0.0, 0.0))
    vx, vy = drive.centre_velocity_base()
    dt = 1e-6
    later = Drive(v=2.0 + 0.5 * dt, gamma=0.3 + 0.1 * dt)
    vx2, vy2 = later.centre_velocity_base()
    c, s = math.cos(w * dt), math.sin(w * dt)  # the base frame turned by w dt
    ex = ((c * vx2 - s * vy2) - vx) / dt
    ey = ((s * vx2 + c * vy2) - vy) / dt
    assert (ax, ay) == (pytest.approx(ex, rel=1e-4), pytest.approx(ey, rel=1e-4))


def test_sim_config_yaml():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    assert SimConfig.from_yaml(root / "configs/sim/default.yaml") == SimConfig()


def test_several_instances_are_independent(lab):
    with CraneSim(lab, payload_mass=0.5) as a, CraneSim(lab.replace(pendulum="double"), payload_mass=2.0) as b:
        sa = a.reset(0.5, 0.0)
        b.reset(0.2, 1.0)
        b.step(Command(1.0, 0.0, 0.5, 0.0), 100)
        assert a.state().wheel_forces == sa.wheel_forces  # b's stepping did not move a
        assert sum(b.state().wheel_forces) == pytest.approx((lab.m_c + lab.m_b + lab.m1 + 2.0) * lab.g, rel=0.05)


def test_a_non_finite_state_raises(lab):
    from crane_gym.sim import SimulationError

    with CraneSim(lab) as sim:
        sim.reset(0.5, 0.0)
        sim.client.resetJointState(sim.ids.body, sim.ids.passive[1], float("nan"))  # corrupt the pitch
        with pytest.raises(SimulationError, match="blew up"):
            sim.state()
        with pytest.raises(ValueError, match="substeps"):
            sim.step(ZERO_COMMAND, 0)


def test_unchecked_step_still_reports_the_final_contacts(lab):
    with CraneSim(lab) as sim:
        sim.reset(0.5, 0.0)
        report = sim.step(ZERO_COMMAND, 10, check_contacts=False)
        assert report.min_wheels_in_contact == 4 and not report.bucked


def test_drive_stops_on_the_luff_range_ends(lab):
    cfg = SimConfig()
    drive = Drive(alpha=0.05)
    for _ in range(480):
        drive.advance(Command(0.0, 0.0, 0.0, -cfg.luff_accel_max), cfg, lab.gamma_max, lab.l_c)
        assert cfg.luff_min <= drive.alpha <= cfg.luff_max
    assert drive.alpha == pytest.approx(cfg.luff_min, abs=1e-4) and drive.alpha_dot == 0.0
