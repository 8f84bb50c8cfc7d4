"""The stability shield: safety on dangerous settings, the physics of its prediction, its API."""

import dataclasses
import json
import math
import subprocess
from typing import Any

import gymnasium
import numpy as np
import pytest

import crane_gym  # noqa: F401  (registers the ids)
from crane_gym.experiments.policies import scripted as load_policy
from crane_gym.experiments.shield import UNNAMED_BACKUPS
from crane_gym.wrappers import StabilityShield
from crane_gym.wrappers.shield import BACKUPS, DEFAULT_THRESHOLD_N, ShieldState

DANGER = {"payload_mass": 2.2, "alpha": 0.1, "beta": 0.0, "heading": 0.0}  # limit ~2.4 kg here at rest
#: The default backups before the quarter brake joined them.
HALF_FULL = UNNAMED_BACKUPS
#: Heavy payloads with the boom out to the side, over the short (b_c) axis: about 60 N of
#: holding-load reserve at rest (the shield's buffer is 50 N), 15 and 13 deg of margin.
SIDE = {
    "single": {"payload_mass": 1.6, "alpha": 1.0, "beta": math.pi / 2, "heading": 0.0},
    "double": {"payload_mass": 1.0, "alpha": 1.0, "beta": math.pi / 2, "heading": 0.0},
}


def run(env, act, steps=240, obs=None):
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(np.asarray(act(obs), np.float32))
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
    assert report["predicted_reserve_n"] >= report["level_n"] == DEFAULT_THRESHOLD_N
    np.testing.assert_array_equal(report["executed"], action.astype(float))
    assert set(report) == {
        "intervened",
        "proposed",
        "executed",
        "correction",
        "predicted_reserve_n",
        "predicted_margin_deg",
        "infeasible",
        "backup",
        "switch_time_s",
        "replay",
        "level_n",
        "recovering",
        "push",
        "refused",
    }
    assert report["refused"] == ""
    assert report["backup"] in BACKUPS and report["switch_time_s"] == env.unwrapped.dt and not report["replay"]


@pytest.mark.parametrize("action", [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]], ids=["full-throttle", "hard-slew"])
def test_a_heavy_payload_is_held_back(action):
    unshielded = gymnasium.make("MobileBoomCrane-v0")
    unshielded.reset(seed=0, options=DANGER)
    assert run(unshielded, lambda _: action).get("termination_reason") == "bucking"
    shielded = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    shielded.reset(seed=0, options=DANGER)
    info = run(shielded, lambda _: action)
    assert info.get("termination_reason") != "bucking" and info["shield"]["intervened"]


@pytest.mark.parametrize("pendulum", ["single", "double"])
@pytest.mark.parametrize("policy", ["random", "aggressive"])
def test_scripted_policies_buck_without_the_shield_and_never_with_it(policy, pendulum):
    env_id = "MobileBoomCrane-v0" if pendulum == "single" else "MobileBoomCraneDoublePendulum-v0"
    ends = {}
    for shielded in (False, True):
        ends[shielded] = []
        for seed in range(3):
            env = gymnasium.make(env_id)
            env = StabilityShield(env) if shielded else env
            act = load_policy(policy, env, seed)
            obs, start = env.reset(seed=seed, options={**SIDE[pendulum], "target": (0.0, -6.0)})
            info = run(env, act, 240, obs)
            ends[shielded].append((info.get("termination_reason"), start["distance"] - info["distance"]))
    assert "bucking" in [end for end, _ in ends[False]]
    assert "bucking" not in [end for end, _ in ends[True]]
    if policy == "aggressive":  # held back, not frozen: it still gets well on its way in 10 s
        assert min(progress for _, progress in ends[True]) > 2.0


def test_holding_loads_are_the_far_wheels_load_at_rest():
    """At rest the moment about a support edge over its span is the load the far wheels
    carry: compare with the simulated tyre forces (w1..w4: rear-left, front-left,
    front-right, rear-right; axes left, front, right, rear)."""
    from crane_gym.stability import StabilityModel

    env = gymnasium.make("MobileBoomCrane-v0")
    model = StabilityModel(env.unwrapped.params)
    far = {0: (2, 3), 1: (0, 3), 2: (0, 1), 3: (1, 2)}
    for alpha, beta, mass in ((0.4, math.pi / 2, 2.0), (0.8, 0.0, 0.5), (0.3, 2.5, 1.0), (0.6, -1.0, 1.5)):
        env.reset(seed=0, options={"payload_mass": mass, "alpha": alpha, "beta": beta, "heading": 0.0})
        state = env.unwrapped.crane_state()
        loads = model.holding_loads(model.configuration(alpha, beta, xp=math), mass)
        critical = int(np.argmin(loads))
        simulated = sum(state.wheel_forces[i] for i in far[critical])
        assert loads[critical] == pytest.approx(simulated, abs=3.0)


@pytest.mark.parametrize("pendulum", ["single", "double"])
def test_predicted_swing_solves_the_linear_pendulum(pendulum):
    """The exact modal solution against a fine Runge-Kutta integration of [4.1]-[4.2]
    (single: phi'' = -(g / l) phi - a / l) under a tip acceleration stepping in time."""
    env_id = "MobileBoomCrane-v0" if pendulum == "single" else "MobileBoomCraneDoublePendulum-v0"
    env = StabilityShield(gymnasium.make(env_id))
    env.reset(seed=0, options={"payload_mass": 1.0, "alpha": 0.8, "beta": 0.0, "heading": 0.0})
    shield, p = env.shield, env.unwrapped.params
    state = ShieldState.from_crane_state(env.unwrapped.crane_state(), 1.0, p.is_double)
    t = shield.dt * np.r_[1:60:2][:, None]
    accel = np.where(t < 0.7, 1.5, -0.8) * np.ones((1, 1))
    angles, widest = shield._swing(state, t, (accel, np.zeros_like(accel)))
    phi = angles[0][:, :, 0]

    if p.is_double:
        mu = 1.0 / p.m1
        k = np.array(
            [[p.g / p.l1, -(p.g / p.l1) * mu], [-p.g / p.l1, p.g / p.l2 + (p.g / p.l1) * mu + (p.g / p.l2) * mu]]
        )
        b = np.array([-1.0, 1.0]) / p.l1
    else:
        k, b = np.array([[p.g / p.l]]), np.array([-1.0 / p.l])
    n = k.shape[0]
    y = np.zeros(2 * n)
    y[:n] = state.swing[0, :, 0]
    y[n:] = state.swing[2, :, 0]
    h, now, expected = 1e-3, 0.0, []
    for t_k, a_k in zip(t[:, 0], accel[:, 0], strict=True):  # a_k holds over the interval ending at t_k

        def f(y, a=a_k):
            return np.concatenate([y[n:], -k @ y[:n] + b * a])

        while now < t_k - 1e-12:
            step = min(h, t_k - now)
            k1 = f(y)
            k2 = f(y + step / 2 * k1)
            k3 = f(y + step / 2 * k2)
            k4 = f(y + step * k3)
            y, now = y + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4), now + step
        expected.append(y[:n].copy())
    np.testing.assert_allclose(phi.T, np.array(expected), atol=1e-6)
    assert np.abs(phi[0]).max() > 0.1  # the test drives a real swing

    # the free swing from the last state (tip held still) stays within its amplitude bound,
    # which is exact for the single pendulum swinging in one plane
    swing = np.zeros_like(state.swing)
    swing[0, :, 0], swing[2, :, 0] = y[:n], y[n:]
    bound = shield.free_swing(dataclasses.replace(state, swing=swing))[0]
    free = 0.0
    for _ in range(20000):  # 20 s
        k1 = f(y, 0.0)
        k2 = f(y + h / 2 * k1, 0.0)
        k3 = f(y + h / 2 * k2, 0.0)
        k4 = f(y + h * k3, 0.0)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        free = max(free, abs(y[0]), abs(y[:n].sum()))  # upper segment, lower one's angle
    assert free <= bound + 1e-6 and widest[0] >= bound - 1e-9
    assert free > (0.999 if n == 1 else 0.8) * bound, (free, bound)


def test_batched_prediction_equals_one_by_one_and_is_deterministic():
    env = StabilityShield(gymnasium.make("MobileBoomCraneDoublePendulum-v0"))
    env.reset(seed=3)
    for _ in range(10):
        env.step(np.array([0.5, 0.2, 0.5, 0.1], np.float32))
    state, mass = env.unwrapped.crane_state(), env.unwrapped.payload_mass
    actions = np.random.default_rng(0).uniform(-1, 1, (12, 4))
    reserves, margins = env.shield.predict(state, mass, actions)
    one_by_one = np.array([env.shield.predict(state, mass, a) for a in actions])
    np.testing.assert_allclose(reserves, one_by_one[:, 0], atol=1e-9)
    np.testing.assert_allclose(margins, one_by_one[:, 1], atol=1e-12)
    first = env.shield.filter(state, mass, actions[0])
    second = env.shield.filter(state, mass, actions[0])
    np.testing.assert_array_equal(first[0], second[0])

    # predicting only some plans (the filter's mask) leaves each of them as predicted with all
    batch = ShieldState.from_crane_state(state, mass, True)
    full = env.shield._predict(batch, actions[None])
    mask = np.random.default_rng(1).random(full[0].shape) < 0.3
    part = env.shield._predict(batch, actions[None], mask)
    for name, x, y in zip(full._fields, full, part, strict=True):
        np.testing.assert_array_equal(x[mask], y[mask])
        assert np.all(y[~mask] == (np.inf if name == "swing" else -np.inf))  # fails every barrier


@pytest.mark.parametrize("threshold", [float("nan"), -1.0, 1e5, True, "3"])
def test_bad_thresholds_are_rejected(threshold):
    with pytest.raises(ValueError, match="threshold_n"):
        StabilityShield(gymnasium.make("MobileBoomCrane-v0"), threshold_n=threshold)
    with pytest.raises(ValueError, match="recovery_fraction"):
        StabilityShield(gymnasium.make("MobileBoomCrane-v0"), recovery_fraction=1.0 if threshold != "3" else "0.1")


def test_only_crane_envs_and_finite_actions():
    with pytest.raises(TypeError, match="needs a crane env"):
        StabilityShield(gymnasium.make("CartPole-v1"))
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(4))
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
    from crane_gym.cli import main

    argv = ["shield-eval", "--policy", "random", "--episodes", "2", "--payload-mass", "0.5", "0.6", "--json"]
    assert main([*argv, "--workers", "2"]) == 0
    result = json.loads(capsys.readouterr().out)
    from crane_gym.experiments.rollout import OUTCOMES, summarize

    for arm in ("unshielded", "shielded"):  # the one summary's keys (as agents.evaluate's), then the records
        assert list(result[arm])[: len(summarize([]))] == list(summarize([]))
        records = result[arm]["records"]
        assert [r["seed"] for r in records] == [0, 1] and all(r["outcome"] in OUTCOMES for r in records)
        assert result[arm]["buckings"] == sum(r["outcome"] == "bucking" for r in records)
    assert result["shielded"]["episodes"] == 2 and all(
        0 <= r["interventions"] <= r["steps"] for r in result["shielded"]["records"]
    )
    assert result["unshielded"]["records"][0]["interventions"] == 0
    assert main(argv) == 0  # one process or two: the same episodes
    assert json.loads(capsys.readouterr().out) == result
    assert main(["shield-eval", "--episodes", "0"]) == 2
    assert result["shielded"]["recover"]  # the default
    assert main([*argv, "--no-recover", "--episodes", "1"]) == 0
    assert not json.loads(capsys.readouterr().out)["shielded"]["recover"]
    assert result["shielded"]["pushes"]  # the default
    assert main([*argv, "--no-pushes", "--episodes", "1"]) == 0
    assert not json.loads(capsys.readouterr().out)["shielded"]["pushes"]
    assert result["shielded"]["backups"] == ["brake_quarter", "brake_half", "brake_full"]  # the default
    assert main([*argv, "--backups", "brake_full", "brake_quarter", "--episodes", "1"]) == 0
    assert json.loads(capsys.readouterr().out)["shielded"]["backups"] == ["brake_quarter", "brake_full"]
    assert main([*argv, "--backups", "brake_eighth"]) == 2
    assert "--backups" in capsys.readouterr().err
    assert main([*argv, "--fast-envs", "0"]) == 2
    assert main(["shield-eval", "--policy", "zv", "--fast-envs", "2"]) == 2  # a planner per env: PyBullet only
    assert main([*argv, "--fast-envs", "2"]) == 0  # the fast env: the same report
    fast = json.loads(capsys.readouterr().out)
    assert list(fast) == list(result) and [r["seed"] for r in fast["shielded"]["records"]] == [0, 1]


def test_shield_eval_samples_a_models_actions_on_the_fast_env(capsys):
    """``shield-eval --stochastic``: a model's actions sampled as in training (the same
    seed, the same episodes; not its deterministic ones), ``--max-steps`` truncating each
    episode, both recorded; either flag where it does not apply is a one-line error."""
    from crane_gym.cli import main

    argv = ["shield-eval", "--pendulum", "double", "--policy", "model:results/models/ppo_double/seed0"]
    argv += ["--fast-envs", "2", "--episodes", "2", "--max-steps", "6", "--json"]
    runs = []
    for extra in (["--stochastic"], ["--stochastic"], []):
        assert main([*argv, *extra]) == 0
        runs.append(json.loads(capsys.readouterr().out))
    assert runs[0] == runs[1]
    for arm in ("unshielded", "shielded"):
        assert runs[0][arm]["stochastic"] and not runs[2][arm]["stochastic"] and runs[0][arm]["max_steps"] == 6
        assert all(r["steps"] <= 6 for r in runs[0][arm]["records"])
        assert [r["return"] for r in runs[0][arm]["records"]] != [r["return"] for r in runs[2][arm]["records"]]
    for bad in (
        ["shield-eval", "--episodes", "1", "--stochastic"],  # PyBullet
        ["shield-eval", "--episodes", "1", "--max-steps", "5"],
        ["shield-eval", "--policy", "random", "--fast-envs", "1", "--episodes", "1", "--stochastic"],
        [*argv, "--max-steps", "0"],
    ):
        assert main(bad) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and ("--stochastic" in err[0] or "--max-steps" in err[0]), err


def test_shield_eval_all_sets_a_run_beside_another_seed_by_seed(tmp_path, monkeypatch):
    """``against``: each cell's episodes beside the same cell's in other runs (here a run
    and a copy of it with one outcome changed, listed first: it wins), per arm the
    episodes that end the same way and the outcome pairs. The episodes are canned (the
    loop and simulators are tested elsewhere)."""
    from crane_gym.experiments import shield
    from crane_gym.experiments.rollout import Episode

    def canned(pendulum, policy, seeds, payload_mass, threshold, *rest):
        ends = ("bucking", "time_limit") if threshold is None else ("time_limit", "delivered")
        return [Episode(s, end, 240, 10.0, 0.0, 5.0, 2.0) for s, end in zip(seeds, ends, strict=True)]

    monkeypatch.setattr(shield, "fast_arm", canned)
    common = {"policies": ("random",), "pendulums": ("single",), "episodes": 2, "seed": 7, "fast_envs": 2}
    shield.evaluate_all(shield.EvalConfig(**common), tmp_path / "first", "test", progress=False)
    first = json.loads((tmp_path / "first" / "shield_eval.json").read_text())
    from crane_gym.experiments import git_commit

    assert (
        first["commit"] == git_commit()
        and f"at `{first['commit']}`" in (tmp_path / "first" / "shield_eval.md").read_text()
    )
    first["cells"]["single/random"]["unshielded"]["records"][0]["outcome"] = "delivered"  # seed 7, elsewhere
    (tmp_path / "changed.json").write_text(json.dumps(first))
    paths = [str(tmp_path / "changed.json"), str(tmp_path / "first" / "shield_eval.json")]
    shield.evaluate_all(shield.EvalConfig(**common, against=paths), tmp_path / "second", "test", progress=False)
    cell = json.loads((tmp_path / "second" / "shield_eval.json").read_text())["cells"]["single/random"]
    unshielded, shielded = cell["against"]["unshielded"], cell["against"]["shielded"]
    assert (unshielded["episodes"], unshielded["same"], shielded["same"]) == (2, 1, 2)
    assert unshielded["pairs"] == {"delivered/bucking": 1, "time_limit/time_limit": 1}
    table = (tmp_path / "second" / "shield_eval.md").read_text()
    assert (
        "seed by seed" in table and "| single/random | 1/2 | delivered/bucking: 1, time_limit/time_limit: 1 |" in table
    )


def test_shield_compare_counts_the_deliveries_gained_and_lost_seed_by_seed(tmp_path, monkeypatch, capsys):
    """``shield-compare``: two runs' cells paired by seed (a run of canned episodes and a
    copy with two outcomes changed), per arm what each delivers, what the second gains
    and loses, and the times over the seeds both deliver; a cell that is not there is
    one line naming the flag. ``shield-eval-all --fast-envs`` screens a config's cells on
    the fast env and records the flag in the command."""
    from crane_gym.cli import main
    from crane_gym.experiments import shield
    from crane_gym.experiments.rollout import Episode
    from crane_gym.wrappers.shield import JERK_N_PER_KG

    def canned(
        pendulum, policy, seeds, payload_mass, threshold, recover, fast_envs, progress, pushes, backups, *sampling
    ):
        assert sampling in ((), (None, None), (None, None, JERK_N_PER_KG))  # not sampled, not truncated, 45 N/kg
        assert fast_envs == 3
        ends = ("delivered", "bucking", "delivered") if threshold is None else ("delivered", "time_limit", "time_limit")
        return [Episode(s, end, 240, 10.0, 0.0, 5.0, 2.0) for s, end in zip(seeds, ends, strict=True)]

    monkeypatch.setattr(shield, "fast_arm", canned)
    config = tmp_path / "eval.yaml"
    config.write_text("policies: [random]\npendulums: [single]\nepisodes: 3\nseed: 7\n")
    screen = ["shield-eval-all", "--config", str(config), "--out-dir", str(tmp_path / "a"), "--fast-envs"]
    assert main([*screen, "3"]) == 0
    first = json.loads((tmp_path / "a" / "shield_eval.json").read_text())
    assert first["command"].endswith("--fast-envs 3") and first["config"]["fast_envs"] == 3
    second = json.loads(json.dumps(first))
    records = second["cells"]["single/random"]["shielded"]["records"]
    records[0]["outcome"], records[2]["outcome"] = "time_limit", "delivered"  # seed 7 lost, seed 9 gained
    (tmp_path / "b.json").write_text(json.dumps(second))
    capsys.readouterr()
    argv = ["shield-compare", "--first", str(tmp_path / "a" / "shield_eval.json"), "single/random"]
    assert main([*argv, "--second", str(tmp_path / "b.json"), "single/random", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    u, s = result["unshielded"], result["shielded"]
    assert (u["episodes"], u["first_delivered"], u["second_delivered"], u["gained"], u["lost"]) == (3, 2, 2, 0, 0)
    assert (s["first_delivered"], s["second_delivered"], s["gained"], s["lost"], s["same"]) == (1, 1, 1, 1, 1)
    assert s["pairs"] == {"delivered/time_limit": 1, "time_limit/delivered": 1, "time_limit/time_limit": 1}
    assert s["time_both_delivered"]["episodes"] == 0 and u["time_both_delivered"]["episodes"] == 2
    assert main([*argv, "--second", str(tmp_path / "b.json"), "single/zv"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--second" in err and "single/random" in err
    assert main([*argv, "--second", str(tmp_path / "missing.json"), "single/zv"]) == 2
    assert "--second" in capsys.readouterr().err
    # shield-cost: the cell's time cost recomputed from its records; a missing cell, one line
    assert main(["shield-cost", str(tmp_path / "b.json"), "--json"]) == 0
    cost = json.loads(capsys.readouterr().out)["single/random"]
    assert cost["episodes"] == 1 and cost["median_difference_s"] == 0.0  # seed 9: 10 s in both arms
    assert cost["clear"]["episodes"] + cost["close"]["episodes"] == 1
    assert main(["shield-cost", str(tmp_path / "b.json"), "--cell", "single/zv"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--cell" in err and "single/random" in err
    assert main([*screen, "0"]) == 2 and "--fast-envs" in capsys.readouterr().err


def test_shield_safety_counts_each_cell_and_seed_once_and_names_each_tip_over(tmp_path, capsys):
    """``shield-safety``: tip-overs per arm over several shield_eval.json files, pooled by
    the shield's settings and commit, with the unshielded deliveries kept; a second file
    holding the same cell and seeds is counted once; other backups pool apart; each
    shielded tip-over is named; ``--plot`` draws it; a file that is not a result is one
    line naming the argument."""
    from crane_gym.cli import main
    from crane_gym.experiments.rollout import Episode

    def result(path, backups, shielded_ends, seed=7):
        unshielded = [
            Episode(seed + k, "delivered" if k == 0 else "bucking", 50, 2.0, 0.0, 0.0, 2.0)
            for k in range(len(shielded_ends))
        ]
        shielded = [Episode(seed + k, end, 60 + k, 2.5, 0.0, 1.0, 2.0) for k, end in enumerate(shielded_ends)]
        config = {"payload_mass": [1.5, 2.5], "threshold_n": 20.0, "fast_envs": None, "backups": backups}
        cells = {
            "single/random": {
                a: {"records": [e.as_dict(4) for e in eps]}
                for a, eps in (("unshielded", unshielded), ("shielded", shielded))
            }
        }
        path.write_text(json.dumps({"commit": "abc1234", "config": config, "cells": cells}))
        return str(path)

    half = ["brake_half", "brake_full"]
    a = result(tmp_path / "a.json", half, ["delivered", "bucking", "time_limit"])
    b = result(
        tmp_path / "b.json", half, ["delivered", "bucking", "time_limit", "delivered"]
    )  # seeds 7-9 again, and 10
    c = result(tmp_path / "c.json", ["brake_quarter", *half], ["delivered"])
    capsys.readouterr()
    assert main(["shield-safety", a, b, c, "--json", "--plot", str(tmp_path / "safety.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plot"] == str(tmp_path / "safety.png") and (tmp_path / "safety.png").stat().st_size > 0
    (p_half, p_quarter) = out["pools"]
    assert "backups brake_half, brake_full, at `abc1234`" in p_half and "brake_quarter" in p_quarter
    t = out["pools"][p_half]
    assert (t["episodes"], t["tipped_shielded"], t["tipped_unshielded"], t["repeated"]) == (4, 1, 3, 3)
    assert (t["delivered_unshielded"], t["kept"]) == (1, 1)
    q = out["pools"][p_quarter]
    assert (q["episodes"], q["tipped_shielded"], q["delivered_unshielded"], q["kept"]) == (1, 0, 1, 1)
    assert out["tipped"] == [{"file": a, "cell": "single/random", "seed": 8, "model": 0, "step": 61}]
    assert main(["shield-safety", a, b]) == 0
    text = capsys.readouterr().out
    assert (
        "1 of 4 shielded episodes tipped, 3 of the same unshielded (3 repeated episodes counted once); "
        "1 of 1 unshielded deliveries kept"
    ) in text
    assert "tipped shielded: " + a + " single/random seed 8 at step 61" in text
    (tmp_path / "x.json").write_text("[1]")
    assert main(["shield-safety", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "FILE.json" in err


def test_shield_safety_pools_commits_of_the_same_code(tmp_path):
    """``safety_count`` with a code version: cells run at two commits of the same code pool
    together (a seed both hold counted once), a commit of other code or of none known pools
    apart. ``source_digest`` ignores comments and docstrings, not code; ``code_version``
    knows no version for a dirty, unknown or foreign commit."""
    from crane_gym.experiments import code_version, source_digest
    from crane_gym.experiments.rollout import Episode
    from crane_gym.experiments.shield import safety_count

    def data(commit, seeds, ends):
        records = {
            arm: {
                "records": [Episode(s, end, 60, 2.5, 0.0, 1.0, 2.0).as_dict(4) for s, end in zip(seeds, e, strict=True)]
            }
            for arm, e in (("unshielded", ["bucking"] * len(seeds)), ("shielded", ends))
        }
        config = {"payload_mass": [1.5, 2.5], "threshold_n": 20.0, "fast_envs": None}
        return {"commit": commit, "config": config, "cells": {"double/random": records}}

    files = [
        ("a.json", data("c1", [1, 2], ["delivered", "time_limit"])),
        ("b.json", data("c2", [2, 3], ["time_limit", "bucking"])),
        ("c.json", data("c3", [4], ["delivered"])),
        ("d.json", data("c4", [5], ["delivered"])),
    ]
    versions = {"c1": "v1", "c2": "v1", "c3": "v2"}
    out = safety_count(files, versions.get)
    pools = list(out["pools"])
    assert len(pools) == 3 and "at `c1`, `c2` (the same crane and shield code)" in pools[0]
    t = out["pools"][pools[0]]
    assert (t["episodes"], t["repeated"], t["tipped_shielded"], t["commits"]) == (3, 1, 1, ["c1", "c2"])
    assert pools[1].endswith("at `c3`") and pools[2].endswith("at `c4`")
    assert [r["pool"] for r in out["files"]] == [pools[0], pools[0], pools[1], pools[2]]
    apart = safety_count(files)  # without code versions: one pool per commit
    assert len(apart["pools"]) == 4 and sum(t["repeated"] for t in apart["pools"].values()) == 0

    code = b'"""Module."""\nX = 1  # one\n\n\ndef f(a):\n    """Doc."""\n    return a + X\n'
    same = b"X = 1\n#: the function\ndef f(a):\n    return a + X  # plus\n"
    assert source_digest("m.py", code) == source_digest("m.py", same)
    assert source_digest("m.py", code) != source_digest("m.py", code.replace(b"a + X", b"a - X"))
    assert source_digest("m.yaml", b"a: 1\n") != source_digest("m.yaml", b"a: 1  # c\n")  # not Python: its bytes
    assert code_version("unknown") is None and code_version("abc1234+dirty") is None
    assert code_version("0" * 40) is None
    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0:  # a git checkout: HEAD has a version, the same under any name of it
        version = code_version(head.stdout.strip())
        assert version is not None and code_version("HEAD") == version


def test_configs_are_validated(tmp_path):
    from crane_gym.configio import ConfigError
    from crane_gym.configio import load as load_config
    from crane_gym.experiments.shield import CalibrationConfig, EvalConfig

    assert load_config(CalibrationConfig, "configs/shield/calibrate.yaml").thresholds_n[0] > 0
    evaluation = load_config(EvalConfig, "configs/shield/eval.yaml")
    assert evaluation.episodes * len(evaluation.cells()) >= 1000
    assert ("double", "model:results/models/ppo_double/seed0") in evaluation.cells()
    bad = tmp_path / "e.yaml"
    bad.write_text("models: {triple: [random]}\n")
    with pytest.raises(ConfigError, match="models"):
        load_config(EvalConfig, bad)
    assert load_config(EvalConfig, "configs/shield/eval_recover.yaml").recover and evaluation.recover
    for field in ("recover", "pushes"):
        bad.write_text(f"{field}: 1\n")
        with pytest.raises(ConfigError, match=field):
            load_config(EvalConfig, bad)
    models_only = load_config(EvalConfig, "configs/shield/eval_double_long.yaml")  # policies: [], models only
    assert models_only.cells() == [("double", "model:results/models/ppo_double_long/seed0")]
    for text in ("policies: []", "policies: []\nmodels: {}"):  # no cell to run
        bad.write_text(text + "\n")
        with pytest.raises(ConfigError, match="policies"):
            load_config(EvalConfig, bad)
    assert evaluation.fast_envs is None and load_config(EvalConfig, "configs/shield/stress_fast.yaml").fast_envs
    bad.write_text("fast_envs: 0\n")
    with pytest.raises(ConfigError, match="fast_envs"):
        load_config(EvalConfig, bad)
    against = load_config(EvalConfig, "configs/shield/eval_agents_fast.yaml")
    assert against.fast_envs and set(dict(against.cells())) == {"single", "double"}
    assert {f"{p}/{m}" for p, m in against.cells()} <= set(against.other_cells())  # each cell has its PyBullet twin
    for text in ("against: nowhere.json", "against: configs/shield/eval.yaml", "against: 3"):
        bad.write_text(text + "\n")
        with pytest.raises(ConfigError, match="against"):
            load_config(EvalConfig, bad)
    for text, field in (
        ("thresholds_n: [30, 10]", "thresholds_n"),
        ("policies: [greedy]", "policies[0]"),
        ("pendulums: [triple]", "pendulums[0]"),
        ("episodes: 0", "episodes"),
        ("payload_mass: [2, 1]", "payload_mass"),
        ("held_out_seed: 3", "held_out_seed"),
        ("pushes: 1", "pushes"),
        ("backups: [brake_soft]", "backups"),
        ("bogus: 1", "bogus"),
    ):
        path = tmp_path / "c.yaml"
        path.write_text(text + "\n")
        with pytest.raises(ConfigError, match=field.replace("[", r"\[").replace("]", r"\]")):
            load_config(CalibrationConfig, path)


def test_calibration_runs_the_shield_its_config_names(monkeypatch):
    """``shield-calibrate`` calibrates the shield of its config (recovery, pushes,
    backups), on every calibration and held-out episode, and its result records them."""
    from crane_gym.experiments import shield as experiments
    from crane_gym.experiments.shield import CalibrationConfig, calibrate

    seen = []

    def fake_run_parallel(fn, jobs, workers, desc, progress, stop=None):
        seen.extend(jobs)
        return [experiments.Episode(j.seed, "delivered", 1, 0.04, 0.0, 10.0, 2.0) for j in jobs]

    monkeypatch.setattr(experiments, "run_parallel", fake_run_parallel)
    cfg = CalibrationConfig(
        thresholds_n=(15.0,), policies=("random",), pendulums=("single",), episodes=2, held_out_episodes=1,
        recover=False, pushes=False, backups=("brake_full", "brake_half"),
    )  # fmt: skip
    result = calibrate(cfg, workers=1, progress=False)
    assert result["chosen_threshold_n"] == 15.0 and len(seen) == 3
    assert {(j.recover, j.pushes, j.backups) for j in seen} == {(False, False, ("brake_half", "brake_full"))}
    assert result["config"]["backups"] == ("brake_half", "brake_full") and result["config"]["pushes"] is False


# ---------------------------------------------------------------------- shield v2
@pytest.mark.parametrize("pendulum", ["single", "double"])
def test_a_crane_at_rest_is_never_refused(pendulum):
    """Every default start (heavy payloads, many below the buffer): the zero action at
    rest passes unchanged and nothing is infeasible."""
    env_id = "MobileBoomCrane-v0" if pendulum == "single" else "MobileBoomCraneDoublePendulum-v0"
    env = StabilityShield(gymnasium.make(env_id, payload_mass_range=(1.5, 2.5)))
    below = 0
    for seed in range(60):
        env.reset(seed=seed)
        *_, info = env.step(np.zeros(4, np.float32))
        report = info["shield"]
        assert not report["intervened"] and not report["infeasible"], (seed, report)
        below += report["level_n"] < env.shield.threshold_n
    assert below > 0  # the test does reach poses below the buffer


def test_a_start_below_the_buffer_is_never_refused_rest_nor_driven_deeper():
    """A heavy payload with the boom to the side (reserve at rest below the buffer): at
    rest the zero action passes; a proposed slew back over the cart is let through only
    as a creep (the switch to braking must stay within the allowed step), never
    infeasible, never bucking, and the level (the pose's reserve) does not fall."""
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    env.reset(seed=0, options={"payload_mass": 2.4, "alpha": 0.5, "beta": 0.6 * math.pi, "heading": 0.0})
    *_, first = env.step(np.zeros(4, np.float32))
    assert not first["shield"]["intervened"] and first["shield"]["level_n"] < env.shield.threshold_n
    start = env.unwrapped.crane_state().beta
    for _ in range(72):
        *_, info = env.step(np.array([0.0, 0.0, 0.3, 0.0], np.float32))
        assert not info["shield"]["infeasible"]
        assert info["shield"]["level_n"] >= first["shield"]["level_n"] - 1e-6
    assert info.get("termination_reason") != "bucking"
    assert env.unwrapped.crane_state().beta > start  # it creeps the right way


@pytest.mark.parametrize("recover", [False, True])
def test_recover_drives_a_held_crane_below_the_buffer_toward_a_stabler_pose(recover):
    """A heavy payload with the boom to the side (R_rest about 12 N, below the buffer),
    full throttle proposed: without ``recover`` the shield holds the crane in its pose;
    with it the boom slews and luffs up the gradient of R_rest, which rises, never
    infeasible, never bucking."""
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"), recover=recover)
    env.reset(seed=0, options={"payload_mass": 2.4, "alpha": 0.5, "beta": 0.6 * math.pi, "heading": 0.0})

    def at_rest():
        base = env.unwrapped
        return env.shield.reserve_at_rest(ShieldState.from_crane_state(base.crane_state(), base.payload_mass, False))[0]

    start, recovering = at_rest(), 0
    assert start < env.shield.threshold_n
    for _ in range(240):
        *_, terminated, truncated, info = env.step(np.array([1.0, 0.0, 0.0, 0.0], np.float32))
        assert not (terminated or truncated) and not info["shield"]["infeasible"]
        recovering += info["shield"]["recovering"]
    if recover:
        assert recovering > 0 and at_rest() > start + 3.0
    else:
        assert recovering == 0 and at_rest() == pytest.approx(start, abs=0.1)


@pytest.mark.parametrize("flag", ["recover", "pushes"])
def test_shield_flags_must_be_bools(flag):
    with pytest.raises(ValueError, match=flag):
        StabilityShield(gymnasium.make("MobileBoomCrane-v0"), **{flag: "yes"})


def test_a_light_payload_is_left_alone_by_a_smooth_policy():
    """zv-half with a 0.2-0.4 kg payload: the shield changes under 5% of its actions."""
    from crane_gym.experiments.policies import make
    from crane_gym.experiments.rollout import play

    steps = interventions = 0
    for seed in range(3):
        env, policy = make("zv-half", "single", DEFAULT_THRESHOLD_N, {"payload_mass_range": (0.2, 0.4)}, seed)
        episode = play(env, policy, seed)
        steps, interventions = steps + episode.steps, interventions + episode.interventions
    assert interventions <= 0.05 * steps


def test_on_three_wheels_a_light_payload_steps_as_a_heavier_one():
    """A crane on three wheels (a measured wheel load below LIFTED_N) may change its
    action by at most R_rest / (JERK_N_PER_KG max(m + JERK_MASS_KG, THREE_WHEEL_MASS_KG))
    per step: a light payload's full step from rest is cut there and passes on four
    wheels; a heavy payload's limit does not depend on it."""
    from crane_gym.wrappers import SafetyFilter
    from crane_gym.wrappers.shield import JERK_MASS_KG, JERK_N_PER_KG, LIFTED_N, THREE_WHEEL_MASS_KG

    env = gymnasium.make("MobileBoomCrane-v0")
    rng = np.random.default_rng(3)

    def filtered(options, least_wheel, action):
        env.reset(seed=0, options=options)
        base = env.unwrapped
        state = ShieldState.from_crane_state(base.crane_state(), options["payload_mass"], False)
        f = SafetyFilter(base.params, base.limits, base.dt)
        state = dataclasses.replace(state, measured_least_wheel=np.array([least_wheel]))
        executed, _ = f.filter_batch(state, np.asarray(action)[None])
        return executed[0], f.reserve_at_rest(state)[0]

    light = {"payload_mass": 0.3, "alpha": 0.4, "beta": math.pi / 2, "heading": 0.0}
    four, r_rest = filtered(light, 50.0, [1.0, 0.0, 0.0, 0.0])
    assert r_rest / (JERK_N_PER_KG * (0.3 + JERK_MASS_KG)) > 1.0  # a full step allowed on four wheels
    np.testing.assert_array_equal(four, [1.0, 0.0, 0.0, 0.0])
    three, _ = filtered(light, 0.0, [1.0, 0.0, 0.0, 0.0])
    assert 0.1 < np.abs(three).max() <= r_rest / (JERK_N_PER_KG * THREE_WHEEL_MASS_KG) + 1e-9
    heavy = {"payload_mass": 1.6, "alpha": 1.0, "beta": math.pi / 2, "heading": 0.0}
    for action in rng.uniform(-1, 1, (3, 4)):
        np.testing.assert_array_equal(filtered(heavy, LIFTED_N + 10.0, action)[0], filtered(heavy, 0.0, action)[0])


def test_the_cone_bound_holds_for_any_swing_direction_and_phase():
    """The closed-form worst pull of a pendulum of amplitude A (tension up to
    m g (3 - 2 cos A) anywhere in the cone) against brute force: the payload at every
    angle of a swing of amplitude A in many planes, pulling with its tension at that
    angle, m g (3 cos th - 2 cos A) (a pivot at rest). The bound is below every sample, for
    a small swing within 10 N of the worst (wide swings: far below, as it pairs the
    tension at the bottom with the direction at the edge of the cone, which no swing does
    at once); at A = 0 it is the reserve at rest."""
    from crane_gym.stability.geometry import configuration

    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    shield, p = env.shield, env.unwrapped.params
    m, g = 2.0, shield.model.gravity
    zero = (np.zeros((1, 1)),) * 3
    for alpha, beta in ((0.5, math.pi / 2), (0.9, 0.3), (0.2, math.pi)):
        nominal = configuration(p, np.full((1, 1), alpha), np.full((1, 1), beta), xp=np)
        rest = min(shield.model.holding_loads(configuration(p, alpha, beta, xp=math), m))
        assert shield._cone_reserves(nominal, np.array([m]), (zero, zero), zero, np.zeros(1))[0] == pytest.approx(rest)
        for amplitude in (0.3, 0.8, 1.5):
            bound = shield._cone_reserves(nominal, np.array([m]), (zero, zero), zero, np.array([amplitude]))[0]
            th = np.linspace(-amplitude, amplitude, 41)[:, None]
            az = np.linspace(0, math.pi, 24, endpoint=False)[None]
            phi, theta = np.arcsin(np.sin(th) * np.cos(az)), np.arcsin(np.sin(th) * np.sin(az))
            config = configuration(p, np.full_like(phi, alpha), np.full_like(phi, beta), phi, theta, xp=np)
            tip, payload = config.tip, config.positions[2]
            u = [(payload[k] - tip[k]) / p.l for k in range(3)]
            tension = 9.81 * (3 * np.cos(th) - 2 * np.cos(amplitude)) * np.ones_like(phi)
            pulls = (tuple(g[k] - tension * u[k] for k in range(3)),)  # m (g - a) = T u
            sampled = np.min(shield.model.holding_loads(config, m, (zero, zero, *pulls)))
            assert bound <= sampled + 1e-9, (alpha, beta, amplitude, bound, sampled)
            if amplitude < 0.5:  # small swings: close to the worst
                assert bound > sampled - 10.0, (alpha, beta, amplitude, bound, sampled)


@pytest.mark.parametrize(
    ("env_id", "backups"),
    [
        ("MobileBoomCraneFast-v0", HALF_FULL),
        ("MobileBoomCraneFast-v0", tuple(BACKUPS)),
        ("MobileBoomCraneFastDoublePendulum-v0", tuple(BACKUPS)),
    ],
    ids=["half_full", "all", "double"],
)
def test_batched_filter_equals_one_by_one_and_the_vector_shield_agrees(env_id, backups):
    """filter_batch over several cranes = filter on each: each crane's plans are predicted
    over its own horizon and switch times, whatever its batch mates (9 cranes: the tiered
    search; payloads 0.2-2.5 kg, so the swing periods differ too); the fast vector env's
    shield filters its envs as the single-crane filter does on the same states (with half
    and full braking, and with all the backups: the default)."""
    from crane_gym.wrappers import SafetyFilter, VectorStabilityShield

    n = 9
    envs = VectorStabilityShield(
        gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", payload_mass_range=(0.2, 2.5)),
        backups=backups,
    )
    envs.reset(seed=7)
    rng = np.random.default_rng(0)
    for _ in range(15):
        *_, info = envs.step(rng.uniform(-1, 1, (n, 4)))
    state, actions = envs.state(), rng.uniform(-1, 1, (n, 4))
    params, limits, dt = envs.base.params, envs.base.limits, envs.base.dt
    batch = SafetyFilter(params, limits, dt, backups=backups)
    executed, report = batch.filter_batch(state, actions)
    assert not report["intervened"].all() and report["intervened"].any()  # both paths taken
    for i in range(n):
        one = SafetyFilter(params, limits, dt, backups=backups)
        e, r = one.filter_batch(state.take(np.array([i])), actions[i : i + 1])
        np.testing.assert_allclose(e[0], executed[i], atol=1e-9)
        assert r["predicted_reserve_n"][0] == pytest.approx(report["predicted_reserve_n"][i], abs=1e-9)
        assert r["backup"][0] == report["backup"][i] and r["refused"][0] == report["refused"][i]
    # random plans of each crane (switch times of pushes among them), unmasked: alone = batched
    candidates = rng.uniform(-1, 1, (n, 6, 4))
    holds = np.array([1, 1, 5, 9, 13, 3])
    whole = batch._predict(state, candidates, holds=holds)
    for i in range(n):
        alone = batch._predict(state.take(np.array([i])), candidates[i : i + 1], holds=holds)
        for x, y in zip(whole, alone, strict=True):
            np.testing.assert_allclose(x[i], y[0], atol=1e-9, rtol=0.0)
    assert set(info["shield"]) == set(report) and info["shield"]["intervened"].shape == (n,)
    with pytest.raises(ValueError, match="actions"):
        envs.step(np.zeros((4, 4)))
    with pytest.raises(TypeError, match="fast crane vector env"):
        VectorStabilityShield(gymnasium.make_vec("CartPole-v1", num_envs=2))


def test_an_unmodelled_excursion_lifts_the_level_above_the_buffer_and_is_forgotten():
    """Far from tipping (R_rest well above the buffer), a measured reserve below the
    model's raises the level L = min(buffer, (1 - r) R_rest) + E above the buffer itself;
    measured again as the model has it, E decays with ``EXCURSION_MEMORY_S``."""
    from crane_gym.wrappers import SafetyFilter
    from crane_gym.wrappers.shield import EXCURSION_MEMORY_S

    env = gymnasium.make("MobileBoomCrane-v0")
    env.reset(seed=0, options={"payload_mass": 0.5, "alpha": 0.8, "beta": math.pi, "heading": 0.0})
    base = env.unwrapped
    state = ShieldState.from_crane_state(base.crane_state(), 0.5, False)
    zero = np.zeros((1, 4))

    def level(*offsets):
        f = SafetyFilter(base.params, base.limits, base.dt)
        for dr in offsets:
            _, report = f.filter_batch(dataclasses.replace(state, measured_reserve=state.measured_reserve - dr), zero)
        return report["level_n"][0]

    assert level(0.0) == pytest.approx(DEFAULT_THRESHOLD_N, abs=1e-9)  # measured at or above the model
    e = level(15.0) - DEFAULT_THRESHOLD_N
    assert e > 10.0  # the excursion is added on top of the buffer
    assert level(25.0) - DEFAULT_THRESHOLD_N == pytest.approx(e + 10.0, abs=1e-9)
    assert level(15.0, 0.0) - DEFAULT_THRESHOLD_N == pytest.approx(
        e * math.exp(-base.dt / EXCURSION_MEMORY_S), abs=1e-9
    )


def test_nothing_certified_replays_the_backup_of_the_last_plan():
    """After a certified step, a proposal nothing certifies makes the filter brake (the
    backup of the last plan, ``replay``), not go infeasible; after ``reset`` there is no
    plan to replay."""
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    env.reset(seed=0, options=SIDE["single"])
    for _ in range(3):
        *_, info = env.step(np.array([0.2, 0.0, 0.0, 0.0], np.float32))
        assert not info["shield"]["intervened"]
    shield, base = env.shield, env.unwrapped
    shield.threshold_n, shield.recovery_fraction = 9999.0, 0.0  # now nothing can certify
    state = base.crane_state()
    executed, report = shield.filter(state, base.payload_mass, np.ones(4))
    assert report.replay and not report.infeasible and report.switch_time_s == 0.0
    assert executed[0] < 0.0  # braking the drive
    shield.reset()
    _, report = shield.filter(state, base.payload_mass, np.ones(4))
    assert report.infeasible and not report.replay


@pytest.mark.parametrize("ahead", [0.0, 10.0])
def test_a_replay_brakes_at_the_fraction_predicted_safest(monkeypatch, ahead):
    """A replay brakes at the fraction whose brake is now predicted safest; where both are
    predicted alike (within FALLBACK_TIE_N), at the one nearer the last action (here the
    half brake: full braking saturates the drive's step). The predictions of the brakes
    are set: full braking ``ahead`` newtons above half braking (the two backups alone)."""
    from crane_gym.wrappers.shield import BACKUPS

    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"), backups=HALF_FULL)
    env.reset(seed=0, options=SIDE["single"])
    for _ in range(3):
        env.step(np.array([0.2, 0.0, 0.0, 0.0], np.float32))
    shield, base = env.shield, env.unwrapped
    shield.threshold_n, shield.recovery_fraction = 9999.0, 0.0  # nothing can certify
    predict = shield._predict

    def set_brakes(s, candidates, mask=None, holds=None):
        pred = predict(s, candidates, mask, holds)
        reserve = pred.reserve.copy()
        for name, extra in (("brake_half", 0.0), ("brake_full", ahead)):
            brake = shield.braking_action(s, np.full(s.n, BACKUPS[name]))
            reserve[np.all(candidates == brake[:, None], axis=2)] = -50.0 + extra
        return pred._replace(reserve=reserve)

    monkeypatch.setattr(shield, "_predict", set_brakes)
    state = base.crane_state()
    executed, report = shield.filter(state, base.payload_mass, np.ones(4))
    name = "brake_full" if ahead else "brake_half"
    assert report.replay and report.backup == name
    np.testing.assert_allclose(executed, shield.braking_action(state, BACKUPS[name]))
    assert report.predicted_reserve_n == pytest.approx(-50.0 + ahead)


def _replaying(monkeypatch, steps=3, drive=0.2):
    """A shielded crane (SIDE, single; half and full braking, ``HALF_FULL``) after
    ``steps`` certified steps of ``drive``, made so that nothing new certifies (the filter
    replays); its shield, state and mass."""
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"), backups=HALF_FULL)
    env.reset(seed=0, options=SIDE["single"])
    for _ in range(steps):
        env.step(np.array([drive, 0.0, 0.0, 0.0], np.float32))
    shield, base = env.shield, env.unwrapped
    monkeypatch.setattr(shield, "threshold_n", 9999.0)
    monkeypatch.setattr(shield, "recovery_fraction", 0.0)
    return shield, base.crane_state(), base.payload_mass


def test_a_replay_compares_the_brakes_sustained(monkeypatch):
    """A replay brakes at the fraction whose brake *followed by itself* is predicted
    safest. Set here: half braking then full braking is as safe as full braking
    throughout (-40 N), half braking throughout is 10 N worse; comparing each brake under
    its best backup would tie and replay the half brake (the smaller step), putting the
    full brake off step after step."""
    shield, state, mass = _replaying(monkeypatch)
    predict = shield._predict
    half, full = shield.backups.index("brake_half"), shield.backups.index("brake_full")

    def set_brakes(s, candidates, mask=None, holds=None):
        pred = predict(s, candidates, mask, holds)
        reserve = pred.reserve.copy()
        for name, then_half, then_full in (("brake_half", -50.0, -40.0), ("brake_full", -60.0, -40.0)):
            rows = np.all(candidates == shield.braking_action(s, np.full(s.n, BACKUPS[name]))[:, None], axis=2)
            reserve[rows, half], reserve[rows, full] = then_half, then_full
        return pred._replace(reserve=reserve)

    monkeypatch.setattr(shield, "_predict", set_brakes)
    _, report = shield.filter(state, mass, np.ones(4))
    assert report.replay and report.backup == "brake_full"
    assert report.predicted_reserve_n == pytest.approx(-40.0)


def test_a_replay_approaches_its_brake_by_steps_within_the_limit(monkeypatch):
    """A replay's executed action differs from the last action by at most BACKUP_JERK
    times the step limit (a jump to full braking lifted a wheel of a crane on three),
    toward its brake; with a step limit this small the brake itself is farther away."""
    from crane_gym.wrappers import shield as module

    shield, state, mass = _replaying(monkeypatch, steps=5, drive=1.0)
    shield.jerk_n_per_kg = 5e3  # the step limit at its floor, 0.1
    s = ShieldState.from_crane_state(state, mass, False)
    hold = np.clip(s.accel.T[0] / shield.scale, -1.0, 1.0)
    ramp = module.BACKUP_JERK * shield.step_limit(s)[0]
    executed, report = shield.filter(state, mass, np.ones(4))
    assert report.replay
    brake = shield.braking_action(state, BACKUPS[report.backup])
    assert np.abs(brake - hold).max() > ramp + 0.1  # the limit binds here
    assert np.abs(executed - hold).max() <= ramp + 1e-9
    np.testing.assert_allclose(executed, hold + np.clip(brake - hold, -ramp, ramp))


#: What the PPO agent results/models/ppo_shield_double_quarter/seed0 proposed (sampled,
#: torch seed 3) in the first 11 steps of the double fast env's seed 702280, rounded: a
#: start on three wheels (1.04 kg), driving and luffing until nothing certifies at step 9.
THREE_WHEEL_PROPOSALS = [
    [1.0, -0.96, 0.3, 0.13],
    [1.0, -1.0, 0.21, 0.04],
    [0.94, -0.76, 0.08, -0.17],
    [0.74, -0.73, -0.01, -0.38],
    [0.68, -0.61, -0.03, -0.4],
    [0.52, -0.71, -0.01, -0.36],
    [0.53, -0.57, -0.14, -0.28],
    [0.54, -0.63, 0.01, -0.22],
    [0.72, -0.6, 0.16, 0.06],
    [0.83, -0.58, -0.07, 0.11],
    [1.0, -0.88, 0.49, 0.42],
]


@pytest.mark.parametrize("jerk", [None, "backup"])
def test_a_replay_on_three_wheels_keeps_the_crane_on_them(monkeypatch, jerk):
    """REPLAY_THREE_WHEEL_JERK: on three wheels a replay approaches its brake by one step
    limit per step. The fast env's double-pendulum seed 702280 under the proposals above
    (then the zero action): the replays from step 9 keep the crane on three wheels; with
    the replay's ramp of BACKUP_JERK step limits, as elsewhere, it bucks at step 10 (the
    jump from full braking to half braking lifts a second wheel)."""
    from crane_gym.wrappers import VectorStabilityShield
    from crane_gym.wrappers import shield as module

    if jerk == "backup":
        monkeypatch.setattr(module, "REPLAY_THREE_WHEEL_JERK", module.BACKUP_JERK)
    envs = VectorStabilityShield(
        gymnasium.make_vec(
            "MobileBoomCraneFastDoublePendulum-v0", num_envs=1, vectorization_mode="vector_entry_point", autoreset=False
        )
    )
    envs.reset(seed=702280)
    assert envs.state().measured_least_wheel[0] < module.LIFTED_N  # it starts on three wheels
    ends, replays = [], 0
    for action in THREE_WHEEL_PROPOSALS + [[0.0] * 4] * 20:
        _, _, terminated, _, info = envs.step(np.array([action]))
        replays += bool(info["shield"]["replay"][0])
        if terminated[0]:
            ends.append(info["termination_reason"][0])
            break
    assert replays >= 1
    assert ends == ([] if jerk is None else ["bucking"])


def test_linear_pendulum_holds_to_swing_tested_single(monkeypatch):
    """SWING_TESTED (single): a crane braked to rest with its payload swinging 0.3-0.6 rad
    (the energy's amplitude): the linear prediction of standing still is within 2 N of
    the simulated least reserve over the next 2.5 s, and the cone bound is lower."""
    from crane_gym.dynamics.model import far_wheel_reserves
    from crane_gym.wrappers.shield import SWING_MAX, SWING_TESTED, SafetyFilter

    monkeypatch.setitem(SWING_MAX, "single", SWING_TESTED)  # the linear pendulum to there

    env = gymnasium.make("MobileBoomCrane-v0")
    base = env.unwrapped
    f = SafetyFilter(base.params, base.limits, base.dt)
    omega = math.sqrt(base.params.g / base.params.l)
    rng = np.random.default_rng(0)
    checked, gained = 0, 0.0
    while checked < 4:
        mass = rng.uniform(0.5, 2.5)
        env.reset(seed=int(rng.integers(10**6)), options={"payload_mass": mass})
        period, signs, tipped = int(rng.integers(8, 20)), rng.choice([-1, 1], 3), False
        for k in range(int(rng.integers(30, 90))):  # slew, luff and drive back and forth
            ph = 1.0 if (k // period) % 2 == 0 else -1.0
            tipped |= env.step(np.array([0.5 * signs[0] * ph, 0, signs[1] * ph, 0.5 * signs[2] * ph], np.float32))[2]
        for _ in range(100):  # brake to rest
            if not tipped:
                tipped |= env.step(f.braking_action(base.crane_state(), 1.0).astype(np.float32))[2]
        s = base.crane_state()
        amplitude = math.hypot(s.phi, s.theta, math.hypot(s.phi_dot, s.theta_dot) / omega)
        if tipped or not 0.3 <= amplitude <= SWING_TESTED:
            continue
        state = ShieldState.from_crane_state(s, mass, False)
        predicted = f._predict(state, np.zeros((1, 1, 4)))[0][0, 0, 0]
        measured = []
        for _ in range(125):
            env.step(np.zeros(4, np.float32))
            measured.append(far_wheel_reserves(np.array(base.crane_state().wheel_forces)[:, None]).min())
        assert abs(predicted - min(measured)) < 2.0, (amplitude, predicted, min(measured))
        with monkeypatch.context() as m:  # the cone bound at any swing
            m.setitem(SWING_MAX, "single", 0.0)
            bound = f._predict(state, np.zeros((1, 1, 4)))[0][0, 0, 0]
        assert bound <= predicted + 1e-9
        gained = max(gained, predicted - bound)
        checked += 1
    assert gained > 5.0  # the linear prediction is the less conservative where it is trusted
    env.close()


def _pump(env, steps):
    """Slew at full acceleration in phase with the double pendulum's first mode (a
    resonant pump), the boom over the rear; the widest free swing [rad] seen and the end."""
    from crane_gym.wrappers import SafetyFilter

    base = env.unwrapped
    f = SafetyFilter(base.params, base.limits, base.dt)
    env.reset(seed=0, options={"payload_mass": 1.5, "alpha": 0.8, "beta": math.pi, "heading": 0.0})
    w = f.modes(1.5)[0][0, 0]
    widest, info = 0.0, {}
    for k in range(steps):
        *_, terminated, truncated, info = env.step(np.array([0, 0, np.sign(math.sin(w * k * base.dt)), 0], np.float32))
        state = ShieldState.from_crane_state(base.crane_state(), 1.5, True)
        widest = max(widest, float(f.free_swing(state)[0]))
        if terminated or truncated:
            break
    return widest, info.get("termination_reason")


@pytest.mark.parametrize("pendulum", ["single", "double"])
def test_the_report_names_the_checks_the_proposal_failed(pendulum):
    """``refused`` is empty exactly where the proposal was certified; where it was not,
    each barrier it names fails under every backup the step checks allow (predicted
    without the filter's mask), a "step" proposal breaks the step limit, and the
    episode's ``refusals`` count the steps per check."""
    from crane_gym.experiments.rollout import play
    from crane_gym.wrappers.shield import REFUSALS, SETTLED_SLACK_N

    env_id = "MobileBoomCrane-v0" if pendulum == "single" else "MobileBoomCraneDoublePendulum-v0"
    # half and full braking: with the quarter brake too no proposal of this episode fails "level"
    env = StabilityShield(gymnasium.make(env_id, payload_mass_range=(1.5, 2.5)), backups=HALF_FULL)
    f = env.shield
    seen, counted = set(), {}
    original = f.filter_batch

    def checked(s, actions):
        proposed = np.clip(np.asarray(actions, dtype=float).reshape(1, 4), -1, 1)
        hold = np.clip(s.accel.T / f.scale, -1, 1)
        at_rest = f.reserve_at_rest(s)
        allowed = f.step_limit(s, at_rest)
        smooth = f._smooth(s, proposed[:, None], hold, allowed)[0, 0]
        pred = f._predict(s, proposed[:, None])  # every backup, no mask
        excursion = f._excursion.copy()
        executed, report = original(s, actions)
        level = f.levels(s, at_rest) + f._excursion  # as filter_batch updated it
        kept = {
            "level": pred.reserve[0, 0] >= level[0],
            "swing": pred.swing[0, 0] <= f.swing_room(s)[0],
            "settled": pred.settled[0, 0] >= min(at_rest[0], f.threshold_n) - SETTLED_SLACK_N,
        }
        certified = smooth & kept["level"] & kept["swing"] & kept["settled"]
        names = report["refused"][0].split("+") if report["refused"][0] else []
        assert (not names) == bool(certified.any()), (names, certified, excursion)
        assert set(names) <= set(REFUSALS)
        if "step" in names:
            assert np.abs(proposed - hold).max() > allowed[0]
        for name in set(names) & set(kept):
            assert not (kept[name] & smooth).any(), (name, kept, smooth)
        seen.update(names)
        for name in names:
            counted[name] = counted.get(name, 0) + 1
        return executed, report

    f.filter_batch = checked
    seed = {"single": 6, "double": 4}[pendulum]  # random episodes refused by both checks
    env.action_space.seed(seed)
    episode = play(env, lambda _: env.action_space.sample(), seed=seed, max_steps=150)
    assert episode.refusals == counted and {"step", "level"} <= seen, seen


def test_a_pumped_double_pendulum_is_held_near_its_swing_cap(monkeypatch):
    """A resonant slew pumps the double pendulum over and tips the crane; shielded, the
    free swing stays near SWING_CAP (the linear model's mismatch lets it creep a little
    above: results/shield/README.md) and nothing tips; without the cap the shield lets
    the swing grow far wider (each step certified)."""
    from crane_gym.wrappers.shield import SWING_CAP

    widest, end = _pump(gymnasium.make("MobileBoomCraneDoublePendulum-v0"), 720)
    assert end == "bucking" and widest > 1.0
    cap = SWING_CAP["double"]
    widest, end = _pump(StabilityShield(gymnasium.make("MobileBoomCraneDoublePendulum-v0")), 720)
    assert end != "bucking" and cap - 0.05 < widest < 1.0, widest
    monkeypatch.setitem(SWING_CAP, "double", None)
    uncapped, _ = _pump(StabilityShield(gymnasium.make("MobileBoomCraneDoublePendulum-v0")), 720)
    assert uncapped > widest + 0.5, uncapped


def test_a_crane_below_the_buffer_does_not_ratchet_toward_tipping(monkeypatch):
    """Below the buffer a slew toward a less stable pose is refused outright: the reserve
    at rest of the pose never falls, nothing is infeasible. Without the settled-reserve
    barrier each step's creep stays within its level and the steps add up."""
    import crane_gym.wrappers.shield as shield_module

    def lowest_rest_reserve():
        env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
        base = env.unwrapped
        env.reset(seed=0, options={"payload_mass": 2.4, "alpha": 0.5, "beta": 0.6 * math.pi, "heading": 0.0})

        def rest():
            return float(env.shield.reserve_at_rest(ShieldState.from_crane_state(base.crane_state(), 2.4, False))[0])

        start = lowest = rest()
        for _ in range(240):
            *_, info = env.step(np.array([0.0, 0.0, -0.3, 0.0], np.float32))  # toward the side
            assert not info["shield"]["infeasible"] and info.get("termination_reason") != "bucking"
            lowest = min(lowest, rest())
        assert start < env.shield.threshold_n  # below the buffer
        return start, lowest

    start, lowest = lowest_rest_reserve()
    assert lowest >= start - 0.01, (start, lowest)
    monkeypatch.setattr(shield_module, "SETTLED_SLACK_N", 1e9)  # no settled barrier
    start, lowest = lowest_rest_reserve()
    assert lowest < start - 2.0, (start, lowest)


def test_a_held_push_is_rolled_out_held_then_braked():
    """``_rollout`` with a switch after k steps: the slew's acceleration a held from rest
    for k dt (rate a k dt, travel a (k dt)^2 / 2 at the switch), then braked at b to rest
    (a further (a k dt)^2 / (2 b)); with the switch after one step it is the one-step plan."""
    env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    env.reset(seed=0, options=SIDE["single"])
    shield, base = env.shield, env.unwrapped
    s = ShieldState.from_crane_state(base.crane_state(), base.payload_mass, False)
    dt, k, a = shield.dt, 9, 0.3  # rad/s^2
    cmd, braking = np.array([[0.0, 0.0, a, 0.0]]), np.array([BACKUPS["brake_half"]])
    drive, t, switch = shield._rollout(s, cmd, braking, ring=0.5, hold=np.array([k * dt]))
    b = BACKUPS["brake_half"] * shield.limits.slew_accel
    row = 2 + switch[0]
    assert t[row, 0] == pytest.approx(k * dt) and t[1, 0] == pytest.approx(k * dt)
    assert drive.beta_dot[row, 0] == pytest.approx(a * k * dt)
    assert drive.beta[row, 0] - s.beta[0] == pytest.approx(0.5 * a * (k * dt) ** 2)
    assert drive.beta_ddot[row, 0] == pytest.approx(a) and drive.beta_ddot[row + 1, 0] == pytest.approx(-b)
    assert drive.beta_dot[-1, 0] == 0.0
    assert drive.beta[-1, 0] - s.beta[0] == pytest.approx(0.5 * a * (k * dt) ** 2 + (a * k * dt) ** 2 / (2 * b))
    one, t_one, _ = shield._rollout(s, cmd, braking, ring=0.5)
    held, t_held, _ = shield._rollout(s, cmd, braking, ring=0.5, hold=np.array([dt]))
    np.testing.assert_array_equal(t_one, t_held)
    for name in ("beta", "beta_dot", "beta_ddot", "v", "alpha"):
        np.testing.assert_array_equal(getattr(one, name), getattr(held, name))


def _swinging_at_rest(pushes=True):
    """SIDE (single) at rest with its payload swinging (a slew pulse, unshielded), the
    buffer halfway between standing still's prediction and the reserve at rest; the
    shielded env (no recovery, the level the buffer itself; half and full braking: with the
    quarter brake too the pushes brake gently and the half brake asked for is refused as a
    step at most steps) and the two reserves."""
    env = StabilityShield(
        gymnasium.make("MobileBoomCrane-v0"), recovery_fraction=0.0, recover=False, pushes=pushes, backups=HALF_FULL
    )
    env.reset(seed=0, options=SIDE["single"])
    shield, base = env.shield, env.unwrapped
    for a in [1.0] * 12 + [-1.0] * 12:
        base.step(np.array([0.0, 0.0, a, 0.0], np.float32))
    still, _ = shield.predict(base.crane_state(), base.payload_mass, np.zeros(4))
    start = _at_rest(env)
    shield.threshold_n = 0.5 * (still + start)
    return env, still, start


def _at_rest(env):
    base = env.unwrapped
    return env.shield.reserve_at_rest(ShieldState.from_crane_state(base.crane_state(), base.payload_mass, False))[0]


@pytest.mark.parametrize("pushes", [False, True])
def test_pushes_free_a_crane_held_by_its_swinging_payload(pushes):
    """A crane at rest whose payload swings, asked to stand still, with a buffer between
    standing still's prediction and its reserve at rest: without pushes it is held at
    every step; with them, certified pushes move it on (a stabler pose, the swing taken
    out) and the brake it was asked for passes again, its simulated reserve never far
    below its reserve at rest."""
    from crane_gym.dynamics.model import far_wheel_reserves

    env, still, start = _swinging_at_rest(pushes)
    shield, base = env.shield, env.unwrapped
    assert start - still > 2.0  # the swing costs standing still this much
    intervened, pushed, least = 0, 0, np.inf
    for _ in range(120):
        *_, info = env.step(shield.braking_action(base.crane_state()).astype(np.float32))
        intervened += info["shield"]["intervened"]
        pushed += info["shield"]["push"]
        least = min(least, far_wheel_reserves(np.asarray(info["wheel_forces"])).min())
    if pushes:
        assert pushed > 0 and intervened < 40 and _at_rest(env) >= start
    else:
        assert pushed == 0 and intervened == 120
    assert least > start - 3.0


def _pushed(env):
    """Stand ``env`` (``_swinging_at_rest``) still until the shield pushes; the report."""
    shield, base = env.shield, env.unwrapped
    for _ in range(40):
        *_, info = env.step(shield.braking_action(base.crane_state()).astype(np.float32))
        if info["shield"]["push"]:
            return info["shield"]
    raise AssertionError("no push")


def test_a_certified_push_is_replayed_to_its_switch(monkeypatch):
    """Gatekeeper: where nothing new certifies, a certified push goes on holding its
    action (``replay``, the switch one step nearer), and only then brakes."""
    env, *_ = _swinging_at_rest()
    shield, base = env.shield, env.unwrapped
    report = _pushed(env)
    assert report["switch_time_s"] > 2 * shield.dt
    pushed, switch = report["executed"], report["switch_time_s"]
    monkeypatch.setattr(shield, "levels", lambda s, at_rest=None: np.full(s.n, 9999.0))  # nothing certifies now
    steps = round(switch / shield.dt) - 1
    for k in range(steps):
        executed, later = shield.filter(base.crane_state(), base.payload_mass, np.ones(4))
        assert later.replay and not later.push and later.switch_time_s == pytest.approx(switch - (k + 1) * shield.dt)
        np.testing.assert_array_equal(executed, pushed)
        base.step(executed.astype(np.float32))
    executed, later = shield.filter(base.crane_state(), base.payload_mass, np.ones(4))
    assert later.replay and later.switch_time_s == 0.0
    assert np.sign(executed[np.flatnonzero(pushed)[0]]) == -np.sign(pushed[np.flatnonzero(pushed)[0]])  # braking


def test_a_push_predicted_less_safe_than_braking_now_is_not_replayed(monkeypatch):
    """Where nothing new certifies and going on with the push is now predicted less safe
    than braking (set here), the replay brakes at once."""
    env, *_ = _swinging_at_rest()
    shield, base = env.shield, env.unwrapped
    pushed = _pushed(env)["executed"]
    monkeypatch.setattr(shield, "levels", lambda s, at_rest=None: np.full(s.n, 9999.0))  # nothing certifies now
    predict = shield._predict

    def worse_push(s, candidates, mask=None, holds=None):
        pred = predict(s, candidates, mask, holds)
        reserve = pred.reserve.copy()
        reserve[np.all(candidates == pushed, axis=2)] = -100.0
        return pred._replace(reserve=reserve)

    monkeypatch.setattr(shield, "_predict", worse_push)
    executed, report = shield.filter(base.crane_state(), base.payload_mass, np.ones(4))
    assert report.replay and report.switch_time_s == 0.0 and report.predicted_reserve_n > -100.0
    assert not np.array_equal(executed, pushed)


def test_the_step_limit_is_inverse_in_its_constant():
    """``jerk_n_per_kg`` sets the step limit R_rest / (jerk (m + JERK_MASS_KG)): at 30
    N/kg it is 45/30 times that at the default where neither is clipped to [0.1, 2], and
    an action step between the two limits passes under the looser one only."""
    from crane_gym.wrappers import SafetyFilter
    from crane_gym.wrappers.shield import JERK_N_PER_KG

    env = gymnasium.make("MobileBoomCrane-v0")
    env.reset(seed=0, options={"payload_mass": 2.0, "alpha": 0.9, "beta": math.pi / 2, "heading": 0.0})
    base = env.unwrapped
    s = ShieldState.from_crane_state(base.crane_state(), base.payload_mass, False)
    default = SafetyFilter(base.params, base.limits, base.dt)
    looser = SafetyFilter(base.params, base.limits, base.dt, jerk_n_per_kg=30.0)
    assert default.jerk_n_per_kg == JERK_N_PER_KG
    tight, loose = default.step_limit(s)[0], looser.step_limit(s)[0]
    assert 0.1 < tight < loose < 2.0
    assert loose / tight == pytest.approx(JERK_N_PER_KG / 30.0)
    slew = np.array([0.0, 0.0, (tight + loose) / 2, 0.0])  # from rest (the last action: zero)
    assert default.filter_batch(s, slew[None])[1]["refused"][0] == "step"
    assert not looser.filter_batch(s, slew[None])[1]["intervened"][0]
    env.close()


@pytest.mark.parametrize("jerk", [0.0, -30.0, float("nan"), 1e5, True, "30"])
def test_bad_step_limit_constants_are_rejected(jerk):
    from crane_gym.configio import ConfigError
    from crane_gym.experiments.shield import EvalConfig

    with pytest.raises(ConfigError) as err:
        StabilityShield(gymnasium.make("MobileBoomCrane-v0"), jerk_n_per_kg=jerk)
    assert err.value.field == "jerk_n_per_kg"
    with pytest.raises(ConfigError) as err:
        EvalConfig(jerk_n_per_kg=jerk)
    assert err.value.field == "jerk_n_per_kg"


@pytest.mark.parametrize(
    "backups", [["brake_eighth"], [], "brake_half", ["brake_half", "brake_half"], [["brake_half"]]]
)
def test_bad_backups_are_rejected(backups):
    from crane_gym.configio import ConfigError
    from crane_gym.experiments.shield import EvalConfig

    with pytest.raises(ValueError, match="backups"):
        StabilityShield(gymnasium.make("MobileBoomCrane-v0"), backups=backups)
    with pytest.raises(ConfigError) as err:
        EvalConfig(backups=backups)
    assert err.value.field == "backups"


def test_a_quarter_brake_certifies_a_drive_that_half_braking_cannot():
    """Driving on at a small acceleration with the step limit at its floor (0.1): the
    switch to half braking jumps the action by more than BACKUP_JERK times the limit, so
    half and full braking refuse it (``backup_step``); braking at a quarter of the limits
    is within it, and it passes with that backup (the default's gentlest). Listed in any
    order, the backups are tried gentlest first."""
    from crane_gym.wrappers import SafetyFilter
    from crane_gym.wrappers import shield as module

    env = gymnasium.make("MobileBoomCrane-v0")
    env.reset(seed=0, options=SIDE["single"])
    drive = np.array([0.05, 0.0, 0.0, 0.0])
    for _ in range(6):
        env.step(drive.astype(np.float32))
    base = env.unwrapped
    s = ShieldState.from_crane_state(base.crane_state(), base.payload_mass, False)
    reports = {}
    cases = (("half", ["brake_half", "brake_full"]), ("quarter", ["brake_full", "brake_quarter"]))
    for name, backups in (*cases, ("default", module.DEFAULT_BACKUPS)):
        # the step limit at its floor, 0.1
        shield = SafetyFilter(base.params, base.limits, base.dt, backups=backups, jerk_n_per_kg=5e3)
        assert shield.backups[0] == ("brake_half" if name == "half" else "brake_quarter")
        half = shield.braking_action(s, np.full(1, BACKUPS["brake_half"]))[0]
        assert np.abs(half - drive).max() > module.BACKUP_JERK * shield.step_limit(s)[0]  # the half brake's jump
        _, reports[name] = shield.filter_batch(s, drive[None])
    assert reports["half"]["intervened"][0] and reports["half"]["refused"][0] == "backup_step"
    for name in ("quarter", "default"):
        assert not reports[name]["intervened"][0] and reports[name]["backup"][0] == "brake_quarter"
    env.close()


def _replays(backups_seed_steps: tuple[str, int, int]) -> tuple[Any, list[tuple[float, float]]]:
    """The aggressive policy's heavy episode (pendulum, seed, steps) through a shield with
    every backup: the episode and each replay's brake (fraction, predicted reserve)."""
    from crane_gym.experiments.policies import make
    from crane_gym.experiments.rollout import play

    pendulum, seed, steps = backups_seed_steps
    env, policy = make("aggressive", pendulum, 20.0, {"payload_mass_range": (1.5, 2.5)}, seed, backups=tuple(BACKUPS))
    replays = []
    step = env.step

    def watched(action):
        out = step(action)
        report = out[-1]["shield"]
        if report["replay"] and report["switch_time_s"] == 0.0:
            replays.append((BACKUPS[report["backup"]], report["predicted_reserve_n"]))
        return out

    env.step = watched
    episode = play(env, policy, seed, max_steps=steps)
    env.close()
    return episode, replays


def test_a_replay_with_the_quarter_brake_brakes_at_half_or_harder_where_it_would_tip():
    """Heavy seed 100223, double pendulum, the aggressive policy, the quarter brake among
    the backups: from step 44 nothing certifies and every brake is predicted to tip, the
    quarter a few newtons less, and replaying the quarter brake let the slewing crane run
    on until it bucked at step 82. A brake gentler than REPLAY_MIN_FRACTION is replayed
    only where predicted upright (FLOOR_N) or REPLAY_GENTLE_GAP_N safer than every harder
    brake: the crane stays upright."""
    from crane_gym.wrappers.shield import REPLAY_MIN_FRACTION

    episode, replays = _replays(("double", 100223, 100))
    assert episode.outcome != "bucking" and episode.min_reserve_n > 5.0
    assert sum(f >= REPLAY_MIN_FRACTION for f, _ in replays) > 10


@pytest.mark.parametrize(("seed", "steps"), [(100291, 300), (100357, 100)])
def test_a_replay_brakes_gently_where_the_gentle_brake_is_predicted_far_safer(seed, steps):
    """Heavy seeds 100291 and 100357, single pendulum, the aggressive policy driving fast
    toward its target, the quarter brake among the backups: nothing certifies, and the
    quarter brake is predicted upright (100291: 21.6 N against half braking's -24.8 N) or
    far less unsafe (100357: -4.7 N against -28.9 N). Replaying half braking there
    pitched the crane over (at steps 283 and 67); the quarter brake keeps it upright."""
    from crane_gym.wrappers.shield import REPLAY_MIN_FRACTION

    episode, replays = _replays(("single", seed, steps))
    assert episode.outcome != "bucking"
    assert any(f < REPLAY_MIN_FRACTION for f, _ in replays)


def test_the_tiered_search_decides_as_the_search_of_every_candidate(monkeypatch):
    """``search_first`` (the nearest candidates predicted first, the rest only where none
    of them certifies) is a matter of speed: in lockstep on the same states, batches of
    the fast vector env with random actions, both filters execute the same actions with
    the same reports (the predicted reserves to 1e-9 N); both tiers were used."""
    from crane_gym.wrappers import SafetyFilter, VectorStabilityShield

    calls: dict[int, int] = {}
    predict = SafetyFilter._predict

    def counted(self, *args, **kwargs):
        calls[id(self)] = calls.get(id(self), 0) + 1
        return predict(self, *args, **kwargs)

    monkeypatch.setattr(SafetyFilter, "_predict", counted)
    n = 16
    envs = VectorStabilityShield(
        gymnasium.make_vec(
            "MobileBoomCraneFast-v0", num_envs=n, vectorization_mode="vector_entry_point", payload_mass_range=(0.5, 2.5)
        )
    )
    envs.reset(seed=11)
    base = envs.base
    every, tiered = (SafetyFilter(base.params, base.limits, base.dt) for _ in range(2))
    every.search_first = None
    assert tiered.search_first is not None
    rng = np.random.default_rng(1)
    ended, per_step = np.zeros(n, bool), []
    for _ in range(12):
        state, actions = envs.state(), rng.uniform(-1, 1, (n, 4))
        before = calls.get(id(tiered), 0)
        e_every, r_every = every.filter_batch(state, actions)
        e_tiered, r_tiered = tiered.filter_batch(state, actions)
        per_step.append((calls[id(tiered)] - before, int((r_tiered["refused"] != "").sum())))
        np.testing.assert_array_equal(e_tiered, e_every)
        for key in r_every:
            if key in ("predicted_reserve_n", "predicted_margin_deg"):
                np.testing.assert_allclose(r_tiered[key], r_every[key], atol=1e-9, err_msg=key)
            else:
                np.testing.assert_array_equal(r_tiered[key], r_every[key], err_msg=key)
        *_, terminated, truncated, _ = envs.env.step(e_tiered.astype(np.float32))
        every.reset(ended)
        tiered.reset(ended)
        ended = np.asarray(terminated | truncated)
    # searches of 8 cranes or more, settled by the nearest (2 calls) and by all (3 calls)
    assert {2, 3} <= {k for k, refused in per_step if refused >= 8}, per_step
