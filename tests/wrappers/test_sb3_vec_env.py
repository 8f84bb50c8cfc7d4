"""The SB3 VecEnv adapter over the fast vector env: the VecEnv contract and PPO on it."""

import gymnasium
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from crane_gym.wrappers.sb3_vec_env import SB3VecEnvAdapter


def adapter(n=4, **kw):
    envs = gymnasium.make_vec(
        "MobileBoomCraneFast-v0", num_envs=n, vectorization_mode="vector_entry_point", autoreset=False, **kw
    )
    return SB3VecEnvAdapter(envs)


def test_vec_env_contract_with_same_step_resets():
    venv = adapter(4, max_episode_steps=6)
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (4, *venv.observation_space.shape) and venv.observation_space.contains(obs[0])
    for _ in range(6):  # at rest: nothing ends the episodes but the time limit
        obs, rewards, dones, infos = venv.step(np.zeros((4, 4), np.float32))
        assert rewards.dtype == np.float32 and dones.dtype == bool and len(infos) == 4
    assert dones.all()  # the time limit
    for info, o in zip(infos, obs, strict=True):
        assert info["TimeLimit.truncated"] and info["termination_reason"] == "time_limit"
        assert venv.observation_space.contains(info["terminal_observation"])
        assert not np.array_equal(info["terminal_observation"], o)  # obs is the new episode's first
    names = venv.get_attr("observation_names")
    assert len(names) == 4 and names[0][0] == "speed"


def test_seeding_reproduces_the_rollout():
    def run():
        venv = adapter(3)
        venv.seed(11)
        out = [venv.reset()]
        rng = np.random.default_rng(0)
        for _ in range(50):
            out.append(venv.step(rng.uniform(-1, 1, (3, 4)).astype(np.float32))[0])
        return out

    assert all(np.array_equal(a, b) for a, b in zip(run(), run(), strict=True))


def test_bucking_is_reported_as_a_termination():
    venv = adapter(2)
    venv.set_options({"payload_mass": 2.2, "alpha": 0.1, "beta": 0.0, "heading": 0.0})
    venv.reset()
    for _ in range(120):
        _, _, dones, infos = venv.step(np.array([[0, 0, 1, 0]] * 2, np.float32))
        if dones.any():
            break
    assert dones.all() and infos[0]["termination_reason"] == "bucking" and not infos[0]["TimeLimit.truncated"]


def test_ppo_trains_through_vecnormalize_and_vecmonitor():
    venv = VecNormalize(VecMonitor(adapter(8, max_episode_steps=40)))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=128, n_epochs=1, seed=0, device="cpu")
    model.learn(512)
    assert model.num_timesteps >= 512 and len(model.ep_info_buffer) > 0  # VecMonitor saw whole episodes


def test_needs_a_vector_env_without_autoreset():
    envs = gymnasium.make_vec("MobileBoomCraneFast-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="autoreset=False"):
        SB3VecEnvAdapter(envs)
    with pytest.raises(TypeError, match="VectorEnv"):
        SB3VecEnvAdapter(gymnasium.make("MobileBoomCraneFast-v0"))
