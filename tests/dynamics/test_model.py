"""The reduced-order crane: the shared drive, batching, loads at rest against the
analytic model and PyBullet, bucking, and agreement with PyBullet on the same actions."""

import math

import numpy as np
import pytest

from crane_gym import CraneParams
from crane_gym.dynamics import Drive, ReducedCrane, far_wheel_reserves
from crane_gym.envs.common import PHYSICS_DT, ActionLimits
from crane_gym.sim import Command, CraneSim
from crane_gym.stability import StabilityModel

LIMITS = ActionLimits()


def crane(n, pendulum="single", **kw):
    return ReducedCrane(CraneParams(pendulum=pendulum), LIMITS.drive_limits(PHYSICS_DT), LIMITS.steer_max, n, **kw)


def test_drive_advance_batched_equals_the_sims_float_path():
    """One implementation: numpy arrays through Drive.advance give what floats give."""
    rng = np.random.default_rng(0)
    n, cfg = 6, LIMITS.sim_config(PHYSICS_DT)
    cmds = rng.uniform(-1, 1, (300, n, 4)) * LIMITS.scale
    batch = Drive(**{f: np.zeros(n) for f in ("x", "y", "psi", "v", "gamma", "beta", "beta_dot", "alpha", "alpha_dot")})
    batch.alpha[:] = 0.5
    singles = [Drive(alpha=0.5) for _ in range(n)]
    for c in cmds:
        batch.advance(tuple(c.T), cfg, LIMITS.steer_max, 1.1, np)
        for k, d in enumerate(singles):
            d.advance(Command(*c[k]), cfg, LIMITS.steer_max, 1.1)
    for name in ("x", "y", "psi", "v", "gamma", "beta", "alpha", "alpha_dot", "v_dot", "alpha_ddot"):
        assert getattr(batch, name) == pytest.approx([getattr(d, name) for d in singles], abs=1e-12), name
    assert np.all(batch.alpha <= cfg.luff_max) and np.all(batch.alpha >= cfg.luff_min)


@pytest.mark.parametrize("pendulum", ["single", "double"])
def test_batch_equals_one_by_one(pendulum):
    rng = np.random.default_rng(1)
    n = 4
    alpha, beta, psi, mass = (
        rng.uniform(0.2, 1.0, n),
        rng.uniform(-3, 3, n),
        rng.uniform(-3, 3, n),
        rng.uniform(0.5, 2, n),
    )
    batch = crane(n, pendulum)
    batch.reset(np.arange(n), alpha, beta, psi, mass)
    ones = [crane(1, pendulum) for _ in range(n)]
    for k, c in enumerate(ones):
        c.reset(np.arange(1), alpha[k : k + 1], beta[k : k + 1], psi[k : k + 1], mass[k : k + 1])
    for _ in range(20):
        a = rng.uniform(-0.3, 0.3, (n, 4)) * LIMITS.scale
        out = batch.step(a, 10)
        for k, c in enumerate(ones):
            one = c.step(a[k : k + 1], 10)
            assert one.bucked[0] == out.bucked[k]
    r = batch.readout()
    for k, c in enumerate(ones):
        s = c.readout()
        np.testing.assert_allclose([x[k] for x in r.swing], [x[0] for x in s.swing], atol=1e-12)
        np.testing.assert_allclose(r.loads.wheel_forces[:, k], s.loads.wheel_forces[:, 0], atol=1e-9)


@pytest.mark.parametrize("springs", [True, False])
def test_rest_loads_equal_the_analytic_holding_loads(springs):
    """At rest the reserves are StabilityModel.holding_loads (to the springs' settling)
    and the wheels carry the weight."""
    p = CraneParams()
    model = StabilityModel(p)
    rng = np.random.default_rng(2)
    n = 16
    alpha, beta, mass = rng.uniform(0.17, 1.05, n), rng.uniform(-math.pi, math.pi, n), rng.uniform(0.5, 2.5, n)
    c = crane(n, tyre_springs=springs)
    c.reset(np.arange(n), alpha, beta, np.zeros(n), mass)
    c.step(np.zeros((n, 4)), 10)
    loads = c.readout().loads
    expected = np.array(model.holding_loads(model.configuration(alpha, beta), mass))
    np.testing.assert_allclose(loads.reserves, expected, atol=1e-6 if not springs else 0.5)
    np.testing.assert_allclose(loads.wheel_forces.sum(axis=0), (p.m_c + p.m_b + mass) * p.g, rtol=1e-6)


@pytest.mark.parametrize("pendulum", ["single", "double"])
def test_rest_reserves_within_3_n_of_the_simulated_wheel_loads(pendulum):
    """The issue's goal: static reserve within 3 N of PyBullet's wheel loads at rest."""
    p = CraneParams(pendulum=pendulum)
    model, worst = StabilityModel(p), 0.0
    with CraneSim(p, LIMITS.sim_config(PHYSICS_DT), 2.5) as sim:
        for alpha, beta, mass in ((0.6, 0.3, 1.5), (0.5, 1.6, 1.0), (0.9, -2.5, 2.5), (0.3, 2.4, 0.5)):
            assert model.margin_scalar(alpha, beta, mass) > math.radians(2.0)  # a pose the env may start in
            s = sim.reset(alpha, beta, payload_mass=mass, settle=0.5)
            c = crane(1, pendulum)
            c.reset(np.arange(1), alpha, beta, 0.0, mass)
            fast = c.readout().loads.reserves[:, 0]
            simulated = far_wheel_reserves(np.array(s.wheel_forces)[:, None])[:, 0]
            worst = max(worst, float(np.abs(fast - simulated).max()))
    assert worst < 3.0


def test_hard_slew_with_a_heavy_payload_bucks_and_a_gentle_one_does_not():
    c = crane(2)
    c.reset(np.arange(2), np.full(2, 0.1), np.zeros(2), np.zeros(2), np.array([2.2, 0.5]))
    hard = np.array([[0.0, 0.0, LIMITS.slew_accel, 0.0], [0.0, 0.0, 0.1, 0.0]])
    bucked = np.zeros(2, dtype=bool)
    for _ in range(120):
        bucked |= c.step(hard, 10).bucked
    assert bucked.tolist() == [True, False]


def test_quasi_static_model_bucks_on_a_negative_reserve():
    c = crane(1, tyre_springs=False)
    c.reset(np.arange(1), 0.1, 0.0, 0.0, 2.2)
    outs = [c.step(np.array([[0.0, 0.0, LIMITS.slew_accel, 0.0]]), 10) for _ in range(120)]
    first = next(k for k, o in enumerate(outs) if o.bucked[0])
    assert outs[first].min_reserve[0] < 0.0 and all(o.min_reserve[0] >= 0.0 for o in outs[:first])


def test_agreement_with_pybullet_on_a_small_case():
    """zv-half's manoeuvre in both models: the issue's goals (3 cm, 0.02 rad) on 3 episodes."""
    from crane_gym.experiments.agree import agree

    out = agree("zv-half", 3, seed=7, progress=False)
    assert out["episodes"] == 3 and out["bucking_agreement"] == 1.0
    assert out["payload_position_rmse_m"] < 0.03 and out["swing_rmse_rad"] < 0.02
    assert out["reserve_at_rest_max_abs_error_n"] < 3.0


def test_bad_sizes_are_rejected():
    with pytest.raises(ValueError, match="n: expected"):
        crane(0)
    with pytest.raises(ValueError, match="swing_stride"):
        crane(2, swing_stride=0)
