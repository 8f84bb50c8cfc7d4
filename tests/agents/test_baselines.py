"""The classical baselines: profiles against closed forms, ZV against the linear pendulum,
the planned manoeuvre against the simulation."""

import math

import gymnasium
import numpy as np
import pytest

import crane_gym  # noqa: F401
from agents.baselines import BaselineGains, bcb_velocity, make_baseline, profile, shaper
from crane_gym.configio import ConfigError

DT = 1.0 / 24.0
NO_SHAPER = (np.zeros(1), np.ones(1))


@pytest.mark.parametrize("distance", [0.3, 2.0, 7.5, -4.0])
@pytest.mark.parametrize("shaped", [False, True])
def test_profile_covers_the_distance_and_ends_at_rest(distance, shaped):
    times, amps = shaper([math.sqrt(9.81)]) if shaped else NO_SHAPER
    a = profile(distance, 2.0, 3.0, DT, times, amps)
    v = np.concatenate([[0.0], np.cumsum(a) * DT])
    travelled = float(np.sum((v[1:] + v[:-1]) / 2.0) * DT)  # exact for a constant acceleration per step
    assert abs(v[-1]) < 1e-9
    assert travelled == pytest.approx(distance, abs=2e-3)
    assert np.max(np.abs(a)) <= 2.0 + 1e-9
    assert np.max(np.abs(v)) <= 3.0 + 1e-9


def test_bang_coast_bang_is_time_optimal():
    # short move: triangle, t = 2 sqrt(d / a); long move: coast at v_max
    v_c, t_a, t_c = bcb_velocity(2.0, 2.0, 3.0)
    assert (v_c, t_a, t_c) == pytest.approx((2.0, 1.0, 0.0))
    v_c, t_a, t_c = bcb_velocity(9.0, 2.0, 3.0)
    assert (v_c, t_a) == pytest.approx((3.0, 1.5))
    assert 2 * t_a + t_c == pytest.approx(9.0 / 3.0 + 3.0 / 2.0)  # d / v + v / a


def _residual_swing(accel: np.ndarray, w: float, g: float = 9.81) -> float:
    """Linear pendulum driven by the suspension acceleration (held per step), exactly:
    theta'' = -w^2 theta - a / l with l = g / w^2; residual amplitude after the move."""
    y = 0j  # theta + i theta' / w
    for a in accel:
        eq = -a / g  # equilibrium angle under a constant acceleration
        y = eq + (y - eq) * np.exp(-1j * w * DT)
    return abs(y)


def test_zv_cancels_the_residual_swing_that_bang_coast_bang_leaves():
    w = math.sqrt(9.81 / 1.0)
    raw = profile(5.0, 2.0, 3.0, DT, *NO_SHAPER)
    shaped = profile(5.0, 2.0, 3.0, DT, *shaper([w]))
    assert _residual_swing(raw, w) > 0.05  # bounded by 4 a / g [3.15]
    assert _residual_swing(shaped, w) < 0.1 * _residual_swing(raw, w)
    assert len(shaped) * DT == pytest.approx(len(raw) * DT + math.pi / w, abs=DT)  # half a period longer


def test_zvd_has_zero_vibration_and_zero_slope_at_the_mode():
    w = 3.0
    times, amps = shaper([w], "zvd")
    assert amps.sum() == pytest.approx(1.0)
    assert times[-1] == pytest.approx(2.0 * math.pi / w)  # a full period
    vib = np.sum(amps * np.exp(1j * w * times))
    slope = np.sum(amps * 1j * times * np.exp(1j * w * times))  # d/dw of the vibration
    assert abs(vib) < 1e-12 and abs(slope) < 1e-12
    assert abs(np.sum(0.5 * 1j * np.array([0.0, math.pi / w]) * np.exp(1j * w * np.array([0.0, math.pi / w])))) > 0.1


def test_zvd_tolerates_a_longer_cable_better_than_zv():
    # planned for a 1 m cable, run on a 1.2 m one: the mode is sqrt(1 / 1.2) as fast
    w_plan, w_true = math.sqrt(9.81), math.sqrt(9.81 / 1.2)
    raw = profile(5.0, 2.0, 3.0, DT, *NO_SHAPER)
    zv = profile(5.0, 2.0, 3.0, DT, *shaper([w_plan], "zv"))
    zvd = profile(5.0, 2.0, 3.0, DT, *shaper([w_plan], "zvd"))
    assert _residual_swing(zvd, w_true) < 0.5 * _residual_swing(zv, w_true) < _residual_swing(raw, w_true)


def test_unknown_shaper_is_rejected():
    with pytest.raises(ValueError, match="shaper"):
        shaper([1.0], "zvdd")


def test_two_mode_shaper_cancels_both_modes():
    ws = [2.5, 7.0]
    times, amps = shaper(ws)
    assert amps.sum() == pytest.approx(1.0)
    for w in ws:  # the shaper's vibration at each mode frequency vanishes
        assert abs(np.sum(amps * np.exp(1j * w * times))) < 1e-12
    times, amps = shaper(ws, "zvd")
    assert len(times) == 9 and amps.sum() == pytest.approx(1.0)
    for w in ws:
        assert abs(np.sum(amps * np.exp(1j * w * times))) < 1e-12


def _tip_to_target(env) -> float:
    base = env.unwrapped
    s = base.crane_state()
    c, sn = math.cos(s.psi), math.sin(s.psi)
    tip = (s.x + c * s.tip[0] - sn * s.tip[1], s.y + sn * s.tip[0] + c * s.tip[1])
    return math.hypot(tip[0] - base.task.target[0], tip[1] - base.task.target[1])


@pytest.mark.parametrize("name", ["bang-coast-bang", "zv", "zvd"])
@pytest.mark.parametrize("seed", [3, 11, 42])
def test_planned_manoeuvre_puts_the_boom_tip_over_the_target(name, seed):
    env = gymnasium.make("MobileBoomCrane-v0")
    policy = make_baseline(name, env)
    obs, _ = env.reset(seed=seed)
    policy.reset()
    obs, *_ = env.step(policy(obs))
    for _ in range(len(policy.plan) - 1):
        obs, _, terminated, _, info = env.step(policy(obs))
        assert not terminated or info["termination_reason"] != "delivered"
        if terminated:
            pytest.skip("bucked before the end of the plan (measured by the evaluation, not here)")
    assert _tip_to_target(env) < 0.03  # the base is kinematic: the open-loop plan is exact
    env.close()


def test_zv_delivers_and_leaves_less_swing_than_bang_coast_bang():
    swings = {}
    for name in ("bang-coast-bang", "zv"):
        env = gymnasium.make("MobileBoomCrane-v0", payload_mass_range=(0.5, 1.0))
        policy = make_baseline(name, env)
        swings[name] = []
        for seed in (1, 2, 5):
            obs, _ = env.reset(seed=seed)
            policy.reset()
            done, k = False, 0
            while not done:
                obs, _, terminated, truncated, info = env.step(policy(obs))
                k += 1
                if k == len(policy.plan):
                    swings[name].append(math.hypot(obs[8], obs[9]))
                done = terminated or truncated
            if name == "zv":
                assert info.get("termination_reason") == "delivered", seed
        env.close()
    assert max(swings["zv"]) < min(swings["bang-coast-bang"])


def test_baseline_errors_name_the_field():
    env = gymnasium.make("MobileBoomCrane-v0")
    with pytest.raises(ValueError, match="expected one of"):
        make_baseline("pid", env)
    with pytest.raises(ConfigError, match=r"gains\.k_p"):
        BaselineGains(k_p=float("nan"))
    with pytest.raises(ConfigError, match="gains"):
        BaselineGains(accel_scale=1.5)


def _delivers(policy, env, seed, hold=range(0)):
    """Whether ``policy`` delivers from ``env.reset(seed)``, its action replaced by the
    zero action (accelerations off: the rates held) at the steps in ``hold``, as a
    shield that overrides it would; the tip's distance from the target when it ends."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    for k in range(720):
        action = policy(obs)
        obs, _, terminated, truncated, info = env.step(np.zeros(4, np.float32) if k in hold else action)
        if terminated or truncated:
            break
    return info.get("termination_reason") == "delivered", _tip_to_target(env)


def test_an_overridden_plan_is_braked_and_planned_again():
    """Left alone, the plan never departs from its rates (no replan); with its drive
    overridden mid-plan (the rates held for 1 s) the open-loop plan ends off the target,
    and the closed-loop one brakes, plans again from rest, and delivers."""
    env = gymnasium.make("MobileBoomCrane-v0", payload_mass_range=(0.5, 1.0))
    closed, open_loop = make_baseline("zv", env), make_baseline("zv", env, replan=False)
    for seed in (2, 5):
        assert _delivers(closed, env, seed) == _delivers(open_loop, env, seed) and closed.replans == 0
        hold = range(10, 34)
        delivered, off = _delivers(open_loop, env, seed, hold)
        assert not delivered and off > 0.5
        assert _delivers(closed, env, seed, hold)[0] and closed.replans >= 1
    env.close()
