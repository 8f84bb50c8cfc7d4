"""Training on the shield's executed action (stable-baselines3 callback)."""

import gymnasium
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

import crane_gym  # noqa: F401
from agents.callbacks import StoreExecutedActions
from crane_gym.wrappers import StabilityShield


def make_env():
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0", payload_mass_range=(2.0, 2.5)))
    env.reset(seed=0)
    return env


class Checked(StoreExecutedActions):
    """Also check, at every step, what the learner will store."""

    steps = 0

    def _on_step(self) -> bool:
        import torch as th

        assert super()._on_step()
        infos, actions = self.locals["infos"], self.locals["actions"]
        executed = np.array([info["shield"]["executed"] for info in infos], dtype=actions.dtype)  # the buffer dtype
        np.testing.assert_array_equal(actions, executed)
        _, log_prob, _ = self.model.policy.evaluate_actions(self.locals["obs_tensor"], th.as_tensor(actions))
        np.testing.assert_allclose(self.locals["log_probs"].numpy(), log_prob.detach().numpy(), rtol=1e-6)
        self.steps += 1
        return True


def test_the_buffer_holds_executed_actions_with_their_log_probs():
    env = DummyVecEnv([make_env, make_env])
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu")
    callback = Checked()
    model.learn(total_timesteps=32, callback=callback)
    assert callback.steps == 16
    actions = model.rollout_buffer.actions.reshape(-1, 4)
    assert np.all(np.abs(actions) <= 1.0)  # executed actions; a unit Gaussian's samples leave [-1, 1]


def test_the_fast_envs_batched_shield_stores_executed_actions():
    """The same through ``VectorStabilityShield`` on the fast env (``SB3VecEnvAdapter``
    gives each env's info its shield report), where the shield does change actions."""
    from agents.config import load_train_config
    from agents.train import make_venv

    cfg = load_train_config("configs/train/ppo_full.yaml").replace(
        shield=True, store_executed=True, payload_mass=(2.0, 2.5), n_envs=8, eval_freq=0, checkpoint_freq=0
    )
    model = PPO("MlpPolicy", make_venv(cfg, 8, 0), n_steps=16, batch_size=64, n_epochs=1, seed=0, device="cpu")
    callback = Checked()
    model.learn(total_timesteps=128, callback=callback)
    assert callback.steps == 16
    assert np.all(np.abs(model.rollout_buffer.actions) <= 1.0)


def test_unshielded_envs_are_refused():
    env = DummyVecEnv([lambda: gymnasium.make("MobileBoomCrane-v0")])
    model = PPO("MlpPolicy", env, n_steps=8, batch_size=8, n_epochs=1, seed=0, device="cpu")
    with pytest.raises(RuntimeError, match="StabilityShield"):
        model.learn(total_timesteps=8, callback=StoreExecutedActions())
