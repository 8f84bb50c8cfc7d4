"""Training sweeps on Ray Tune (``agents.sweep``): the config, and the tiny sweep CI runs."""

import json
from pathlib import Path

import pytest
import yaml

from agents import sweep
from agents.config import load_train_config
from crane_gym.configio import ConfigError


def test_trials_are_seeds_times_the_grid():
    cfg, trials = sweep.load_sweep("configs/sweep/tiny.yaml")
    assert [(name, seed) for name, seed, _, _ in trials] == [("learning_rate=0.0003", 0), ("learning_rate=0.0001", 0)]
    base = load_train_config(cfg.base)
    for _, seed, t, changes in trials:
        assert t.ppo.learning_rate == changes["ppo.learning_rate"] and t.seed == seed
        assert t.n_envs == 16 and t.total_timesteps == 4096  # set: and timesteps: apply to every trial
        assert t.pendulum == base.pendulum and t.fast


@pytest.mark.parametrize(
    ("data", "field"),
    [
        ({"grid": {"ppo.lr": [1.0]}}, "grid.ppo.lr"),
        ({"grid": {"ppo.learning_rate": [-1.0]}}, "grid.ppo.learning_rate"),
        ({"grid": {"seed": []}}, "grid.seed"),
        ({"set": {"n_envs": 0}}, "set.n_envs"),
        ({"seeds": [0, 0]}, "seeds"),
        ({"seeds": "0"}, "seeds"),
        ({"timesteps": 0}, "timesteps"),
        ({"trials": 3}, "trials"),
    ],
)
def test_bad_sweep_configs_name_the_field(tmp_path, data, field):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"base": "configs/train/ppo_full.yaml", **data}))
    with pytest.raises(ConfigError) as err:
        sweep.load_sweep(path)
    assert err.value.field == field


def test_reward_weights_can_be_swept():
    cfg = load_train_config("configs/train/ppo_full.yaml")
    changed = sweep.apply_changes(cfg, {"reward_weights.effort": 0.5, "ppo.net_arch": [32]})
    assert changed.reward_weights["effort"] == 0.5 and changed.ppo.net_arch == (32,)


def test_tiny_sweep_runs_on_local_ray(tmp_path, capsys):
    pytest.importorskip("ray")
    assert sweep.main(["--config", "configs/sweep/tiny.yaml", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "sweep.json").read_text())
    assert len(data["trials"]) == 2
    for trial in data["trials"]:
        run = Path(trial["run_dir"])
        assert trial["timesteps"] >= 4096 and "error" not in trial
        assert (run / "model.zip").is_file() and (run / "config.yaml").is_file()
        assert load_train_config(run / "config.yaml").ppo.learning_rate == trial["changes"]["ppo.learning_rate"]
        assert 0.0 <= trial["bucking_rate"] <= 1.0
