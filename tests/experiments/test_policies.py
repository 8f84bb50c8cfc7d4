"""The policy registry: names, models, and the errors for bad specs."""

import numpy as np
import pytest

from crane_gym.errors import UserError
from crane_gym.experiments.policies import NAMES, check_policy, make, model_path


def test_every_named_policy_plays_one_step():
    for name in NAMES:
        env, policy = make(name, "double" if name == "zv" else None, seed=1)
        try:
            obs, _ = env.reset(seed=1)
            action = np.asarray(policy(obs))
            assert action.shape == (4,) and np.all(np.abs(action) <= 1.0)
            assert env.unwrapped.params.pendulum == ("double" if name == "zv" else "single")
        finally:
            env.close()


def test_shielded_env_when_asked():
    env, _ = make("random", shield_n=50.0)
    try:
        assert type(env).__name__ == "StabilityShield"
    finally:
        env.close()


def test_bad_specs_name_the_field(tmp_path):
    with pytest.raises(UserError, match="--policy: expected one of random, aggressive"):
        check_policy("greedy")
    with pytest.raises(UserError, match=r"no model\.zip"):
        check_policy(f"model:{tmp_path}")
    (tmp_path / "model.zip").write_bytes(b"not a zip")
    with pytest.raises(UserError, match=r"no config\.yaml"):
        model_path(tmp_path)
    assert model_path(tmp_path / "model.zip") == tmp_path / "model.zip"  # a bare zip
    with pytest.raises(UserError, match="not a stable-baselines3 PPO model"):
        make(f"model:{tmp_path / 'model.zip'}")
    with pytest.raises(UserError, match=r"expected a run directory or a model \.zip"):
        check_policy("model:results/nowhere")
    assert check_policy("zv-half") == "zv-half"


def test_a_corrupted_run_directory_is_one_clear_error(tmp_path):
    import shutil

    run = tmp_path / "run"
    shutil.copytree("results/models/ppo_residual/seed0", run, ignore=shutil.ignore_patterns("tb", "checkpoints"))
    (run / "vecnormalize.pkl").write_bytes(b"\x80\x04truncated")
    with pytest.raises(UserError, match=r"vecnormalize\.pkl is not readable"):
        make(f"model:{run}")
    shutil.copy("results/models/ppo_residual/seed0/vecnormalize.pkl", run)
    zipped = (run / "model.zip").read_bytes()
    (run / "model.zip").write_bytes(zipped[: len(zipped) // 2])
    with pytest.raises(UserError, match="not a stable-baselines3 PPO model"):
        make(f"model:{run}")


def test_vector_policies_act_per_env_and_refuse_what_needs_a_planner():
    """The fast vector env's policies: (N, 4) actions in range; the planners and residual
    agents (a planner per env) and a model of the other pendulum are refused by name."""
    from crane_gym.envs.fast import MobileBoomCraneFastVecEnv
    from crane_gym.experiments.policies import vector

    envs = MobileBoomCraneFastVecEnv(num_envs=3)
    obs, _ = envs.reset(seed=0)
    for spec in ("random", "aggressive", "model:results/models/ppo/seed0"):
        action = np.asarray(vector(spec, envs)(obs))
        assert action.shape == (3, 4) and np.all(np.abs(action) <= 1.0), spec
    with pytest.raises(UserError, match="--policy: the vector env plays random, aggressive or model:PATH"):
        vector("zv", envs)
    with pytest.raises(UserError, match="residual agent"):
        vector("model:results/models/ppo_residual/seed0", envs)
    with pytest.raises(UserError, match="trained on the double pendulum"):
        vector("model:results/models/ppo_double/seed0", envs)
