"""The stability shield (work in progress: uncalibrated threshold, see the module docstring)."""

import math

import gymnasium
import numpy as np
import pytest

import crane_gym  # noqa: F401  (registers the ids)
from crane_gym.wrappers import StabilityShield

DANGER = {"payload_mass": 2.2, "alpha": 0.1, "beta": 0.0, "heading": 0.0}  # limit ~2.4 kg here at rest


def run(env, action, steps=240):
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(np.array(action, np.float32))
        if terminated or truncated:
            break
    return info


def test_a_safe_action_passes_unchanged():
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    env.reset(seed=0, options={"payload_mass": 0.5, "alpha": 0.8, "beta": math.pi, "heading": 0.0})
    action = np.array([0.2, -0.1, 0.1, 0.0], np.float32)
    _, _, _, _, info = env.step(action)
    report = info["shield"]
    assert not report["intervened"] and report["correction"] == 0.0
    np.testing.assert_array_equal(report["executed"], action.astype(float))
    assert set(report) == {"intervened", "proposed", "executed", "correction", "predicted_margin_deg", "infeasible"}


@pytest.mark.parametrize("action", [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]], ids=["full-throttle", "hard-slew"])
def test_a_heavy_payload_is_held_back(action):
    unshielded = gymnasium.make("MobileBoomCrane-v0")
    unshielded.reset(seed=0, options=DANGER)
    assert run(unshielded, action).get("termination_reason") == "bucking"
    shielded = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    shielded.reset(seed=0, options=DANGER)
    info = run(shielded, action)
    assert info.get("termination_reason") != "bucking" and info["shield"]["intervened"]


def test_batched_prediction_equals_one_by_one_and_is_deterministic():
    env = StabilityShield(gymnasium.make("MobileBoomCraneDoublePendulum-v0"))
    env.reset(seed=3)
    state, mass = env.unwrapped.state, env.unwrapped.sim.payload_mass
    actions = np.random.default_rng(0).uniform(-1, 1, (12, 4))
    batch = env.shield.predict(state, mass, actions)
    np.testing.assert_allclose(batch, [env.shield.predict(state, mass, a) for a in actions], atol=1e-12)
    first = env.shield.filter(state, mass, actions[0])
    second = env.shield.filter(state, mass, actions[0])
    np.testing.assert_array_equal(first[0], second[0])


@pytest.mark.parametrize("threshold", [float("nan"), -1.0, 45.0, True, "3"])
def test_bad_thresholds_are_rejected(threshold):
    with pytest.raises(ValueError, match="threshold_deg"):
        StabilityShield(gymnasium.make("MobileBoomCrane-v0"), threshold_deg=threshold)


def test_only_crane_envs_and_finite_actions():
    with pytest.raises(TypeError, match="MobileBoomCraneEnv"):
        StabilityShield(gymnasium.make("CartPole-v1"))
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.inf, 0, 0, 0]))


def test_aggressive_policy_heads_for_the_target():
    from crane_gym.policies import AggressivePolicy

    env = gymnasium.make("MobileBoomCrane-v0")
    obs, info = env.reset(
        seed=0, options={"payload_mass": 0.5, "alpha": 0.8, "beta": math.pi, "heading": 0.0, "target": (6.0, 0.0)}
    )
    policy = AggressivePolicy.for_env(env)
    start = info["distance"]
    for _ in range(24):
        action = policy(obs)
        assert env.action_space.contains(action)
        obs, _, terminated, _, info = env.step(action)
        if terminated:
            break
    assert info["distance"] < start - 0.5  # a second later it is well on its way


def test_shield_eval_cli(capsys):
    import json

    from crane_gym.cli import main

    assert main(["shield-eval", "--policy", "random", "--episodes", "1", "--payload-mass", "0.5", "0.6", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result["unshielded"]) == {"episodes", "tipovers", "successes", "mean_time_s"}
    assert result["shielded"]["episodes"] == 1 and "interventions_per_step" in result["shielded"]
    assert main(["shield-eval", "--episodes", "0"]) == 2
