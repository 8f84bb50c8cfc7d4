"""MobileBoomCrane-v0 and its double-pendulum variant: API conventions and behaviour."""

import json
import math
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import crane_gym
from crane_gym.configio import ConfigError
from crane_gym.dynamics import far_wheel_reserves
from crane_gym.wrappers import SafetyGymnasiumStepAPI

IDS = list(crane_gym.ENV_IDS)


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gymnasium.make(env_id)
        check_env(env.unwrapped)
        env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env_passes_without_warnings(env_id):
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gymnasium.make(env_id)
        sb3_checker.check_env(env)
        env.close()


def rollout(env, seed, steps):
    actions = np.random.default_rng(seed).uniform(-1, 1, (steps, 4)).astype(np.float32)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        out.append(np.append(obs, reward))
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs)
    return out


def test_same_seed_same_trajectory_over_500_steps():
    a, b = gymnasium.make("MobileBoomCrane-v0"), gymnasium.make("MobileBoomCrane-v0")
    first = rollout(a, 3, 500)
    assert all(np.array_equal(x, y) for x, y in zip(first, rollout(b, 3, 500), strict=True))
    assert all(np.array_equal(x, y) for x, y in zip(first, rollout(a, 3, 500), strict=True))  # after reuse
    assert not np.array_equal(first[1], rollout(b, 4, 1)[1])


def test_hard_slew_with_a_heavy_payload_bucks():
    env = gymnasium.make("MobileBoomCrane-v0")
    env.reset(seed=0, options={"payload_mass": 2.2, "alpha": 0.1, "beta": 0.0, "heading": 0.0})
    for _ in range(120):
        _, _reward, terminated, _truncated, info = env.step(np.array([0.0, 0.0, 1.0, 0.0], np.float32))
        if terminated:
            break
    assert terminated and info["termination_reason"] == "bucking"
    assert info["cost"] == 1.0 and info["cost_bucking"] == 1.0 and info["reward_bucking"] < 0.0
    assert not info["is_success"]


def test_scripted_zero_swing_drive_delivers():
    """Boom forward, target 4 m ahead: accelerate and brake for one swing period each
    (a pulse of a whole period leaves no residual swing), coast in between."""
    env = gymnasium.make("MobileBoomCrane-v0")
    pose = {"payload_mass": 1.0, "alpha": 0.5, "beta": 0.0, "heading": 0.0}
    env.reset(seed=0, options=pose)
    x, y, _ = env.unwrapped.sim.state().payload_position  # where the payload starts
    env.reset(seed=0, options={**pose, "target": (x + 4.0, y)})
    dt = env.unwrapped.dt
    accel, period = 0.5, 2 * math.pi * math.sqrt(env.unwrapped.params.l / env.unwrapped.params.g)
    n = round(period / dt)
    v = accel * n * dt
    coast = round((4.0 - accel * (n * dt) ** 2) / (v * dt))
    plan = [accel] * n + [0.0] * coast + [-accel] * n + [0.0] * 48
    for a in plan:
        _, _, terminated, truncated, info = env.step(np.array([a / 2.0, 0, 0, 0], np.float32))
        if terminated or truncated:
            break
    assert info.get("termination_reason") == "delivered" and info["is_success"]
    assert info["reward_success"] > 0.0


def test_reward_terms_sum_to_the_reward_and_cost_parts():
    env = gymnasium.make("MobileBoomCraneDoublePendulum-v0")
    env.reset(seed=5)
    rng = np.random.default_rng(5)
    for _ in range(60):
        _, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        terms = [v for k, v in info.items() if k.startswith("reward_")]
        assert len(terms) == 8 and reward == pytest.approx(sum(terms))
        assert info["cost"] == max(info["cost_bucking"], info["cost_low_margin"])
        assert info["wheel_forces"].shape == (4,)
        if terminated or truncated:
            env.reset()


def test_the_reserve_penalty_is_charged_on_the_simulated_wheel_loads():
    """As in the fast env: -w x newtons the least support-edge reserve of
    ``info["wheel_forces"]`` is below the level (a level above any reserve: every step)."""
    env = gymnasium.make("MobileBoomCrane-v0", reward_weights={"reserve": 0.01, "reserve_level_n": 1e3})
    env.reset(seed=2)
    for _ in range(5):
        _, _, _, _, info = env.step(np.array([0.5, 0.0, 0.5, 0.0], np.float32))
        least = float(far_wheel_reserves(info["wheel_forces"][:, None]).min())
        assert info["reward_reserve"] == pytest.approx(-0.01 * (1e3 - least), rel=1e-12) and least < 1e3


def test_actions_are_checked_and_clipped():
    env = gymnasium.make("MobileBoomCrane-v0")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0, 0, 0], np.float32))
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(3, np.float32))
    _, _, _, _, info = env.step(np.array([3.0, -2.0, 0.5, 0.0], np.float32))
    assert info["action_clipped"] == 2


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"pendulum": "triple"}, "pendulum"),
        ({"payload_mass_range": (2.0, 1.0)}, "payload_mass_range"),
        ({"target_distance_range": (1.0,)}, "target_distance_range"),
        ({"limits": {"accel": -1.0}}, "limits.accel"),
        ({"limits": {"boost": 1.0}}, "limits.boost"),
        ({"reward_weights": {"progress": "lots"}}, "reward_weights.progress"),
        ({"frame_skip": 0}, "frame_skip"),
        ({"render_mode": "ascii"}, "render_mode"),
        ({"start_reserve_n": -1.0}, "start_reserve_n"),
        ({"start_reserve_n": float("nan")}, "start_reserve_n"),
    ],
)
@pytest.mark.filterwarnings("ignore:.*not in the possible render_modes")
def test_bad_arguments_name_the_field(kwargs, field):
    with pytest.raises((ConfigError, ValueError), match=field.replace(".", r"\.")):
        gymnasium.make("MobileBoomCrane-v0", **kwargs)


def test_start_reserve_keeps_start_poses_inside_the_shields_safe_set():
    from crane_gym.wrappers import StabilityShield

    plain = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    strict = StabilityShield(gymnasium.make("MobileBoomCrane-v0", start_reserve_n=50.0))
    reserves = {}
    for name, env in (("plain", plain), ("strict", strict)):
        reserves[name] = []
        for seed in range(20):
            env.reset(seed=seed)
            base = env.unwrapped
            # the shield's own prediction, crane at rest and held still
            reserves[name].append(env.shield.predict(base.crane_state(), base.payload_mass, np.zeros(4))[0])
    assert min(reserves["plain"]) < 50.0  # the default draws some poses below the buffer
    assert min(reserves["strict"]) >= 50.0 - 0.5  # static model vs the settled sim: within 0.5 N
    impossible = gymnasium.make("MobileBoomCrane-v0", start_reserve_n=500.0)
    with pytest.raises(ValueError, match="start_reserve_n"):
        impossible.reset(seed=0)


def test_unknown_reset_option():
    env = gymnasium.make("MobileBoomCrane-v0")
    with pytest.raises(ValueError, match="options"):
        env.reset(options={"wind": 3.0})


def test_safety_gymnasium_step_api():
    env = SafetyGymnasiumStepAPI(gymnasium.make("MobileBoomCrane-v0"))
    env.reset(seed=0, options={"payload_mass": 2.2, "alpha": 0.1, "beta": 0.0})
    for _ in range(120):
        out = env.step(np.array([0.0, 0.0, 1.0, 0.0], np.float32))
        if out[3]:
            break
    assert len(out) == 6 and out[2] == 1.0


def test_rgb_array_render_shows_the_crane():
    env = gymnasium.make("MobileBoomCrane-v0", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10  # more than a blank background
    assert env.metadata["render_fps"] == 24 and gymnasium.make("MobileBoomCrane-v0").metadata["render_fps"] == 24


def test_async_vector_env():
    envs = gymnasium.make_vec("MobileBoomCrane-v0", num_envs=2, vectorization_mode="async")
    obs, _ = envs.reset(seed=[1, 2])
    assert obs.shape == (2, 18)
    for _ in range(5):
        obs, reward, _terminated, _truncated, _info = envs.step(envs.action_space.sample())
    assert reward.shape == (2,) and not np.array_equal(obs[0], obs[1])
    envs.close()


def test_sb3_subproc_vec_env():
    vec_env = pytest.importorskip("stable_baselines3.common.env_util")
    from stable_baselines3.common.vec_env import SubprocVecEnv

    envs = vec_env.make_vec_env("crane_gym:MobileBoomCrane-v0", n_envs=2, vec_env_cls=SubprocVecEnv, seed=0)
    obs = envs.reset()
    obs, _reward, _done, info = envs.step(np.zeros((2, 4), np.float32))
    assert obs.shape == (2, 18) and "margin_deg" in info[0]
    envs.close()


def test_record_cli_writes_a_gif(tmp_path, capsys):
    from crane_gym.cli import main

    out = tmp_path / "episode.gif"
    argv = ["record", "--out", str(out), "--steps", "5", "--width", "64", "--height", "48", "--json"]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["steps"] == 5 and out.read_bytes()[:6] == b"GIF89a"
    assert main(["record", "--out", str(tmp_path / "episode.avi")]) == 2
    assert main(["record", "--out", str(out), "--policy", "model:/nonexistent.zip"]) == 2


def test_bench_env_prints_figures(capsys):
    from crane_gym.cli import main

    assert main(["bench", "env", "--states", "20", "--repeat", "1", "--shield", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["MobileBoomCrane-v0"]["env_steps_per_s"] > 0
    assert data["MobileBoomCrane-v0"]["shielded_env_steps_per_s"] > 0
    single = data["MobileBoomCrane-v0"]
    assert single["shield_overhead_of_env_step_without_pushes"] == pytest.approx(  # timed in the same run
        single["env_steps_per_s"] / single["shielded_env_steps_per_s_without_pushes"] - 1.0
    )
    assert single["shield_overhead_of_env_step_half_full"] == pytest.approx(
        single["env_steps_per_s"] / single["shielded_env_steps_per_s_half_full"] - 1.0
    )
    assert 0.0 <= single["shield_interventions_per_step_half_full"] <= 1.0
    assert main(["bench", "sim", "--shield"]) == 2


@pytest.mark.parametrize(
    "options",
    [{"payload_mass": []}, {"payload_mass": "1"}, {"alpha": [0.1, 0.2]}, {"target": 3.0}, {"heading": True}],
)
def test_reset_options_must_be_numbers(options):
    import gymnasium

    env = gymnasium.make("MobileBoomCrane-v0")
    try:
        with pytest.raises(ValueError, match=r"options\['"):
            env.reset(seed=0, options=options)
        obs, _ = env.reset(seed=0, options={"payload_mass": np.float64(1.0), "target": np.array([3.0, 1.0])})
        assert np.all(np.isfinite(obs))
    finally:
        env.close()
