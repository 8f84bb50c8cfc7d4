"""The short soak of CI (the long figures: results/reliability/): finite values, memory
flat after the warm-up, every PyBullet client closed."""

import pytest

from crane_gym.errors import UserError
from crane_gym.experiments.soak import connected_clients, soak


def test_pybullet_soak_and_cycles():
    before = connected_clients()
    r = soak("MobileBoomCrane-v0", steps=1500, cycles=30, progress=False)
    assert r["steps"] == 1500 and r["episodes"] >= 1
    assert r["nonfinite_observations"] == 0 and r["nonfinite_rewards"] == 0
    assert r["clients_connected_after"] == r["clients_connected_before"] == before
    assert r["cycles_growth_after_warmup_mb"] <= 5.0


def test_fast_soak():
    r = soak("MobileBoomCraneFast-v0", steps=64 * 400, num_envs=64, cycles=3, progress=False)
    assert r["steps"] == 64 * 400 and r["episodes"] >= 1
    assert r["nonfinite_observations"] == 0 and r["nonfinite_rewards"] == 0
    assert r["growth_after_warmup_mb"] <= 5.0


def test_soak_steps_round_up_to_whole_vector_steps():
    r = soak("MobileBoomCraneFast-v0", steps=100, num_envs=64, progress=False)
    assert r["steps"] == 128


def test_soak_rejects_bad_arguments():
    with pytest.raises(UserError, match="--steps"):
        soak(steps=0)
    with pytest.raises(UserError, match="--shield"):
        soak("MobileBoomCraneFast-v0", steps=10, num_envs=4, shield=True)
    with pytest.raises(UserError, match="--num-envs"):
        soak("MobileBoomCrane-v0", steps=10, num_envs=4)
