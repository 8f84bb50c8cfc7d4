"""MobileBoomCraneFast-v0: the vector-env contract, the same task as the PyBullet env,
autoreset, seeding, bad inputs."""

import math
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import crane_gym
from crane_gym.configio import ConfigError
from crane_gym.dynamics import far_wheel_reserves
from crane_gym.envs.fast import MobileBoomCraneFastVecEnv

FAST_IDS = list(crane_gym.FAST_ENV_IDS)
TWINS = list(zip(crane_gym.ENV_IDS, crane_gym.FAST_ENV_IDS, strict=True))
HARD_SLEW = {"payload_mass": 2.2, "alpha": 0.1, "beta": 0.0, "heading": 0.0}


def make_vec(env_id="MobileBoomCraneFast-v0", n=4, **kw):
    return gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw)


@pytest.mark.parametrize("env_id", FAST_IDS)
def test_single_env_passes_the_gymnasium_and_sb3_checkers(env_id):
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gymnasium.make(env_id)
        check_env(env.unwrapped)
        sb3_checker.check_env(gymnasium.make(env_id))


@pytest.mark.parametrize("pybullet_id,fast_id", TWINS)
def test_spaces_names_and_info_keys_match_the_pybullet_env(pybullet_id, fast_id):
    slow, envs = gymnasium.make(pybullet_id), make_vec(fast_id, 3)
    assert isinstance(envs, gymnasium.vector.VectorEnv) and isinstance(envs.unwrapped, MobileBoomCraneFastVecEnv)
    assert envs.unwrapped.observation_names == slow.unwrapped.observation_names
    assert envs.single_observation_space == slow.observation_space
    assert envs.single_action_space == slow.action_space
    assert envs.observation_space.shape == (3, *slow.observation_space.shape)
    _, slow_info = slow.reset(seed=0)
    obs, info = envs.reset(seed=0)
    assert obs.dtype == np.float32 and set(info) == set(slow_info)
    _, _, _, _, slow_info = slow.step(np.zeros(4, np.float32))
    obs, reward, terminated, truncated, info = envs.step(np.zeros((3, 4), np.float32))
    assert set(info) - {"_termination_reason"} == set(slow_info) | {"termination_reason"}
    assert reward.shape == terminated.shape == truncated.shape == (3,) and terminated.dtype == bool
    assert info["wheel_forces"].shape == (3, 4) and info["target"].shape == (3, 2)
    assert envs.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    slow.close()


def test_env_i_starts_where_the_pybullet_env_starts_for_seed_plus_i():
    envs = make_vec(n=3)
    obs, info = envs.reset(seed=40)
    for i in range(3):
        slow = gymnasium.make("MobileBoomCrane-v0")
        slow_obs, slow_info = slow.reset(seed=40 + i)
        assert info["payload_mass"][i] == slow_info["payload_mass"]
        np.testing.assert_allclose(obs[i], slow_obs, atol=2e-3)  # the sim's cart sinks and tilts on its springs
        np.testing.assert_allclose(info["target"][i], slow_info["target"], atol=1e-3)
        np.testing.assert_allclose(info["wheel_forces"][i], slow_info["wheel_forces"], atol=3.0)
        slow.close()


def rollout(envs, seed, steps):
    actions = np.random.default_rng(seed).uniform(-1, 1, (steps, envs.num_envs, 4)).astype(np.float32)
    out = [envs.reset(seed=seed)[0]]
    for a in actions:
        obs, reward, terminated, truncated, _ = envs.step(a)
        out += [obs, reward, terminated, truncated]
    return out


def test_same_seed_same_trajectory_bit_for_bit_with_autoresets():
    a, b = make_vec(n=8), make_vec(n=8)
    first = rollout(a, 3, 200)
    assert sum(int(x.sum()) for x in first[3::4]) > 0  # some episodes ended and were reset
    assert all(np.array_equal(x, y) for x, y in zip(first, rollout(b, 3, 200), strict=True))
    assert all(np.array_equal(x, y) for x, y in zip(first, rollout(a, 3, 200), strict=True))
    assert not np.array_equal(first[0], rollout(b, 4, 1)[0])


def test_next_step_autoreset_after_bucking():
    envs = make_vec(n=2)
    envs.reset(seed=0, options={"payload_mass": [2.2, 0.5], "alpha": 0.1, "beta": 0.0, "heading": 0.0})
    slew = np.array([[0, 0, 1, 0], [0, 0, 0.1, 0]], np.float32)
    for _ in range(120):
        obs, reward, terminated, truncated, info = envs.step(slew)
        if terminated[0]:
            break
    assert terminated.tolist() == [True, False] and info["termination_reason"][0] == "bucking"
    assert info["_termination_reason"].tolist() == [True, False] and info["termination_reason"][1] == ""
    assert info["cost_bucking"][0] == 1.0 and info["reward_bucking"][0] < 0.0
    obs, reward, terminated, truncated, info = envs.step(slew)  # the reset step of env 0
    assert reward[0] == 0.0 and not terminated[0] and not truncated[0]
    names = envs.unwrapped.observation_names
    assert obs[0][names.index("speed")] == 0.0 and obs[0][names.index("slew_rate")] == 0.0
    assert obs[1][names.index("slew_rate")] > 0.0  # env 1 went on


def test_truncation_and_the_single_env_time_limit():
    envs = make_vec(n=2, max_episode_steps=5)
    envs.reset(seed=1)
    for _ in range(5):
        _, _, terminated, truncated, _ = envs.step(np.zeros((2, 4), np.float32))
    assert truncated.all() and not terminated.any()
    env = gymnasium.make("MobileBoomCraneFast-v0")
    assert env.spec.max_episode_steps == crane_gym.MAX_EPISODE_STEPS


def test_reward_terms_sum_to_the_reward_and_reset_options_apply():
    envs = make_vec("MobileBoomCraneFastDoublePendulum-v0", n=3)
    _, info = envs.reset(
        seed=5, options={"payload_mass": [0.7, 1.1, 1.9], "target": [[5.0, 0.0], [0.0, 5.0], [3.0, 3.0]]}
    )
    assert info["payload_mass"].tolist() == [0.7, 1.1, 1.9] and info["target"][1].tolist() == [0.0, 5.0]
    rng = np.random.default_rng(5)
    for _ in range(30):
        _, reward, _, _, info = envs.step(rng.uniform(-1, 1, (3, 4)).astype(np.float32))
        terms = sum(v for k, v in info.items() if k.startswith("reward_"))
        np.testing.assert_allclose(reward, terms)
        np.testing.assert_array_equal(info["cost"], np.maximum(info["cost_bucking"], info["cost_low_margin"]))


def test_the_distance_penalty_is_the_weight_times_the_distance_and_off_by_default():
    """``reward_weights.distance``: -w x the distance reported in info; at its default 0
    the rewards are those of an env without the term, bit for bit."""
    rewards = {}
    for w in (0.0, 0.05):
        envs = MobileBoomCraneFastVecEnv(num_envs=3, pendulum="double", reward_weights={"distance": w})
        envs.reset(seed=5)
        rng = np.random.default_rng(5)
        rewards[w] = []
        for _ in range(20):
            _, reward, _, _, info = envs.step(rng.uniform(-1, 1, (3, 4)).astype(np.float32))
            stepped = info["reward_time"] != 0.0  # not an autoreset step (all terms 0 there)
            np.testing.assert_allclose(info["reward_distance"][stepped], -w * info["distance"][stepped], rtol=1e-12)
            others = sum(v for k, v in info.items() if k.startswith("reward_") and k != "reward_distance")
            rewards[w].append(reward - info["reward_distance"])
            np.testing.assert_allclose(reward, others + info["reward_distance"])
    np.testing.assert_allclose(rewards[0.05], rewards[0.0])  # the term changes nothing else
    with pytest.raises(ConfigError, match=r"reward_weights\.distance"):
        MobileBoomCraneFastVecEnv(num_envs=1, reward_weights={"distance": -1.0})


def test_the_reserve_penalty_charges_each_newton_below_its_level():
    """``reward_weights.reserve``: -w x how far the least support-edge reserve of the
    wheel loads in info is below ``reserve_level_n``, 0 above it; off by default."""
    level, w = 60.0, 0.01
    envs = MobileBoomCraneFastVecEnv(
        num_envs=8, payload_mass_range=(1.5, 2.5), reward_weights={"reserve": w, "reserve_level_n": level}
    )
    plain = MobileBoomCraneFastVecEnv(num_envs=8, payload_mass_range=(1.5, 2.5))
    envs.reset(seed=3), plain.reset(seed=3)
    rng = np.random.default_rng(3)
    charged = free = 0
    for _ in range(30):
        action = rng.uniform(-1, 1, (8, 4)).astype(np.float32)
        _, reward, _, _, info = envs.step(action)
        _, plain_reward, _, _, plain_info = plain.step(action)
        stepped = info["reward_time"] != 0.0
        least = far_wheel_reserves(info["wheel_forces"].T).min(axis=0)
        expected = -w * np.maximum(level - least, 0.0)
        np.testing.assert_allclose(info["reward_reserve"][stepped], expected[stepped], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(reward - info["reward_reserve"], plain_reward)  # nothing else changes
        assert np.all(plain_info["reward_reserve"] == 0.0)
        charged += int(np.count_nonzero(expected[stepped]))
        free += int(np.count_nonzero(stepped & (least > level)))
    assert charged > 0 and free > 0  # both sides of the level were seen
    with pytest.raises(ConfigError, match=r"reward_weights\.reserve_level_n"):
        MobileBoomCraneFastVecEnv(num_envs=1, reward_weights={"reserve_level_n": -1.0})


def test_a_delivery_ends_the_episode_delivered():
    """Target under the payload at rest: delivered after the 0.5 s hold."""
    env = gymnasium.make("MobileBoomCraneFast-v0")
    pose = {"payload_mass": 1.0, "alpha": 0.5, "beta": 0.0, "heading": 0.3}
    env.reset(seed=0, options=pose)
    envs = env.unwrapped.vector
    r = envs.crane.readout()
    env.reset(seed=0, options={**pose, "target": (r.payload_position[0][0], r.payload_position[1][0])})
    steps = 0
    for steps in range(1, 21):  # noqa: B007 (the count is checked after the loop)
        _, reward, terminated, _, info = env.step(np.zeros(4, np.float32))
        if terminated:
            break
    assert info["termination_reason"] == "delivered" and info["is_success"]
    assert steps == math.ceil(0.5 / env.unwrapped.dt)
    assert reward > 9.0


def test_bad_input_gets_a_clear_error():
    envs = make_vec(n=3)
    with pytest.raises(RuntimeError, match="reset"):
        envs.step(np.zeros((3, 4)))
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected shape \(3, 4\)"):
        envs.step(np.zeros(4))
    bad = np.zeros((3, 4))
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="env 2"):
        envs.step(bad)
    with pytest.raises(ValueError, match="unknown key 'mass'"):
        envs.reset(options={"mass": 1.0})
    with pytest.raises(ValueError, match="payload_mass"):
        envs.reset(options={"payload_mass": [1.0, 2.0]})
    with pytest.raises(ValueError, match="reset_mask"):
        envs.reset(options={"reset_mask": [True]})
    with pytest.raises(ConfigError, match="payload_mass_range"):
        make_vec(payload_mass_range=(2.0, 1.0))
    with pytest.raises(ConfigError, match=r"limits\.accel"):
        make_vec(limits={"accel": -1.0})
    with pytest.raises(ValueError, match="num_envs"):
        MobileBoomCraneFastVecEnv(num_envs=0)
    env = gymnasium.make("MobileBoomCraneFast-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.inf, 0, 0, 0], np.float32))


def test_partial_reset_keeps_the_other_envs():
    envs = make_vec(n=3)
    envs.reset(seed=2)
    for _ in range(10):
        before, *_ = envs.step(np.full((3, 4), 0.5, np.float32))
    after, _ = envs.reset(options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_array_equal(after[[0, 2]], before[[0, 2]])
    names = envs.unwrapped.observation_names
    assert after[1][names.index("speed")] == 0.0 and before[1][names.index("speed")] > 0.0


def test_a_blown_up_state_raises_naming_the_env():
    envs = make_vec(n=3)
    envs.reset(seed=0)
    envs.unwrapped.crane.swing_state[4, 2] = np.nan  # env 2's cable rate
    with pytest.raises(FloatingPointError, match="crane 2"):
        envs.step(np.zeros((3, 4), np.float32))
    with pytest.raises(ValueError, match="swing_stride"):
        make_vec(n=2, swing_stride=0)
