"""Training configs, the residual wrapper, and train -> evaluate end to end (a smoke run)."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents import evaluate, train
from agents.baselines import make_baseline
from agents.config import TrainConfig, load_train_config
from agents.envs import ResidualOnBaseline, make_env
from crane_gym.configio import ConfigError
from crane_gym.experiments.rollout import Episode
from crane_gym.wrappers.shield import DEFAULT_BACKUPS, JERK_N_PER_KG

CONFIGS = sorted(Path("configs/train").glob("*.yaml"))


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.stem)
def test_committed_train_configs_load(path):
    cfg = load_train_config(path)
    assert cfg.total_timesteps > 0


@pytest.mark.parametrize(
    ("data", "field"),
    [
        ({"shield": "yes"}, "shield"),
        ({"residual": "pid"}, "residual"),
        ({"payload_mass": [2.0, 1.0]}, "payload_mass"),
        ({"n_envs": 0}, "n_envs"),
        ({"ppo": {"learning_rate": -1.0}}, "ppo.learning_rate"),
        ({"ppo": {"net_arch": "64,64"}}, "ppo.net_arch"),
        ({"ppo": {"lr": 0.1}}, "ppo.lr"),
        ({"start_reserve_n": -5.0}, "start_reserve_n"),
        ({"total_timestep": 10}, "total_timestep"),
        ({"residual_actions": ["accel", "boost"]}, "residual_actions[1]"),
        ({"residual_actions": ["accel", "accel"]}, "residual_actions"),
        ({"reward_weights": {"speed": 1.0}}, "reward_weights.speed"),
        ({"fast": 1}, "fast"),
        ({"fast": True, "residual": "zv"}, "residual"),
        ({"torch_threads": 0}, "torch_threads"),
        ({"init_from": 5}, "init_from"),
        ({"init_log_std": -1.5}, "init_log_std"),
        ({"init_from": "results/models/ppo/seed0", "init_log_std": "wide"}, "init_log_std"),
        ({"store_executed": True}, "store_executed"),
        ({"shield": True, "store_executed": "yes"}, "store_executed"),
        ({"shield": True, "shield_recover": "on"}, "shield_recover"),
        ({"shield": True, "shield_pushes": 1}, "shield_pushes"),
        ({"shield": True, "shield_backups": ["brake_soft"]}, "shield_backups"),
        ({"shield": True, "shield_backups": "brake_half"}, "shield_backups"),
        ({"shield": True, "shield_jerk_n_per_kg": 0.0}, "shield_jerk_n_per_kg"),
    ],
)
def test_bad_train_configs_name_the_field(tmp_path, data, field):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        load_train_config(path)
    assert err.value.field == field


@pytest.mark.parametrize("payload_mass", [0.5, 1.5, 2.5, 3.5])
def test_settle_phase_damps_both_modes_of_the_double_pendulum(payload_mass):
    """The baselines' settle law, linearized along the cart's x axis (boom forward) and
    closed around the linear double pendulum [4.1]-[4.2] with the base's acceleration M
    held over each control step: every eigenvalue of the step's transition matrix lies
    inside the unit circle, for payloads across the env's range and beyond (damping the
    payload's offset rate instead, as before, left one mode growing)."""
    import gymnasium

    from crane_gym.envs.common import PAYLOAD_VELOCITY_SCALE, TARGET_SCALE

    env = gymnasium.make("MobileBoomCraneFast-v0", pendulum="double")
    base = env.unwrapped
    policy = make_baseline("zv", env)
    p, lim, dt = base.params, base.limits, base.dt
    l1, l2, m1, g = p.l1, p.l2, p.m1, p.g

    def accel(s):
        """M [m/s^2] of the settle law at state s = (tip x - target x, tip speed, phi1,
        phi2, phi1', phi2') (phi2 relative to the upper segment, as observed)."""
        x, v, a1, a2, r1, r2 = s
        offset, offset_rate = l1 * a1 + l2 * (a1 + a2), l1 * r1 + l2 * (r1 + r2)
        o = dict.fromkeys(base.observation_names, 0.0)
        o.update(cos_slew=1.0, luff=0.6, payload_mass=payload_mass / base.payload_mass_range[1])
        o.update(phi=a1, phi2=a2, phi_rate=r1, phi2_rate=r2)
        o.update(target_x=-(x + offset) / TARGET_SCALE, payload_vx=(v + offset_rate) / PAYLOAD_VELOCITY_SCALE)
        return float(policy._settle(o)[0]) * lim.accel

    eps = 1e-4
    gain = np.array([(accel(eps * e) - accel(-eps * e)) / (2 * eps) for e in np.eye(6)])
    mu = payload_mass / m1
    k = np.array([[g / l1, -(g / l1) * mu], [-g / l1, g / l2 + (g / l1) * mu + (g / l2) * mu]])

    def derivative(s, m):
        angles = -k @ s[2:4] + np.array([-m / l1, m / l1])  # [4.1]-[4.2]
        return np.array([s[1], m, s[4], s[5], *angles])

    def control_step(s):
        m, h = float(gain @ s), dt / 50
        for _ in range(50):  # RK4, M held over the step
            k1 = derivative(s, m)
            k2 = derivative(s + h / 2 * k1, m)
            k3 = derivative(s + h / 2 * k2, m)
            s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + derivative(s + h * k3, m))
        return s

    transition = np.column_stack([control_step(e) for e in np.eye(6)])
    assert np.abs(np.linalg.eigvals(transition)).max() < 0.995


def test_residual_with_zero_action_runs_the_baseline():
    env = make_env("single", None, "zv", 0.5)
    reference = make_env("single", None, None, 1.0)
    baseline = make_baseline("zv", reference)
    obs, _ = env.reset(seed=7)
    ref_obs, _ = reference.reset(seed=7)
    baseline.reset()
    assert isinstance(env, ResidualOnBaseline)
    assert env.observation_space.shape == (reference.observation_space.shape[0] + 5,)
    for _ in range(60):
        action = baseline(ref_obs)
        assert np.allclose(obs[-5:-1], action)  # the agent sees the baseline's action
        obs, *_ = env.step(np.zeros(4))
        ref_obs, *_ = reference.step(action)
        assert np.allclose(obs[:-5], ref_obs)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0, 0, 0]))


def test_residual_corrects_only_the_named_actions():
    env = make_env("single", None, "zv", 0.5, residual_actions=("accel", "slew_accel"))
    assert env.action_space.shape == (2,)
    obs, _ = env.reset(seed=3)
    for _ in range(30):
        baseline = obs[-5:-1].copy()
        obs, *_ = env.step(np.array([1.0, -1.0]))
        executed = env.unwrapped.sim.state().drive_accelerations
        # steering and luff are the baseline's; base and slew are shifted by +-0.5 (then clipped)
        assert executed[1] == pytest.approx(baseline[1] * 0.5, abs=1e-6)  # steer_rate limit 0.5 rad/s
        assert executed[0] == pytest.approx(min(baseline[0] + 0.5, 1.0) * 2.0, abs=1e-6)
    with pytest.raises(ValueError, match="residual_actions"):
        make_env("single", None, "zv", 0.5, residual_actions=("boost",))


def test_settle_phase_residual_leaves_the_plan_alone():
    env = make_env("single", None, "zv", 0.5, residual_actions=("accel",), residual_phase="settle")
    obs, _ = env.reset(seed=3)
    plan_steps = 0
    while obs[-1] == 0.0:  # the flag: 1 once the baseline settles
        baseline = obs[-5:-1].copy()
        obs, *_ = env.step(np.array([1.0]))
        assert env.unwrapped.sim.state().drive_accelerations[0] == pytest.approx(baseline[0] * 2.0, abs=1e-6)
        plan_steps += 1
    assert plan_steps == len(env.baseline.plan)
    baseline = obs[-5:-1].copy()
    env.step(np.array([1.0]))
    assert env.unwrapped.sim.state().drive_accelerations[0] == pytest.approx(min(baseline[0] + 0.5, 1.0) * 2.0)


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    """A few thousand steps of shielded residual PPO: the scripts run end to end."""
    out = tmp_path_factory.mktemp("run")
    cfg = load_train_config("configs/train/ppo_residual_shield.yaml").replace(
        total_timesteps=2048,
        n_envs=1,
        eval_freq=1024,
        eval_episodes=1,
        checkpoint_freq=1024,
        ppo={"n_steps": 512, "batch_size": 128},
    )
    summary = train.train(cfg, out, "test", progress=False)
    return out, summary


def test_training_writes_the_run_directory(smoke_run):
    out, summary = smoke_run
    assert summary["timesteps"] >= 2048
    for name in ("config.yaml", "command.txt", "model.zip", "vecnormalize.pkl", "episodes.csv", "evaluations.npz"):
        assert (out / name).is_file(), name
    assert list((out / "monitor").glob("*.monitor.csv"))
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert rows  # 2048 steps hold at least two full episodes (720 steps at most each)
    assert {r["end"] for r in rows} <= {"delivered", "time_limit", "bucking"}
    assert all(int(r["interventions"]) <= int(r["length"]) for r in rows)
    assert list((out / "checkpoints").glob("*.zip"))
    assert load_train_config(out / "config.yaml") == TrainConfig(**yaml.safe_load((out / "config.yaml").read_text()))


def test_evaluate_cli_prints_the_issue_keys(smoke_run, capsys):
    out, _ = smoke_run
    args = ["--model", str(out), "--shield", "on", "--episodes", "2", "--seed", "5", "--json", "--workers", "1"]
    assert evaluate.main([*args, "--no-progress"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert list(result)[:4] == ["episodes", "successes", "buckings", "mean_time_s"]
    assert result["episodes"] == 2
    assert result["buckings"] == 0


def test_evaluate_json_has_the_records_of_the_summary(smoke_run, capsys):
    out, _ = smoke_run
    argv = ["--model", str(out), "--episodes", "2", "--seed", "5", "--json", "--workers", "1", "--no-progress"]
    assert evaluate.main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    records = result["records"]
    assert [r["seed"] for r in records] == [5, 6]
    assert {"seed", "outcome", "time_s", "interventions"} <= set(records[0])
    assert result["successes"] == sum(r["outcome"] == "delivered" for r in records)


def test_record_plays_a_run_directory(smoke_run, tmp_path, capsys):
    """``crane-gym record --policy model:RUN_DIR`` plays the agent with its wrapper and
    normalization (the run is a residual agent: a bare PPO on the plain env would not fit)."""
    from crane_gym.cli import main

    out, _ = smoke_run
    gif = tmp_path / "agent.gif"
    assert main(["record", "--policy", f"model:{out}", "--out", str(gif), "--steps", "3", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert gif.stat().st_size > 0 and result["steps"] == 3 and result["outcome"] == "time_limit"
    assert main(["record", "--policy", f"model:{out / 'model.zip'}", "--out", str(gif), "--steps", "2"]) == 0
    capsys.readouterr()
    argv = ["record", "--policy", f"model:{out}", "--env", "MobileBoomCraneDoublePendulum-v0", "--out", str(gif)]
    assert main(argv) == 2
    assert "trained on the single pendulum" in capsys.readouterr().err


def test_evaluation_is_deterministic_and_worker_independent(smoke_run):
    out, _ = smoke_run
    one = evaluate.evaluate(f"model:{out}", None, 2, 9, workers=1, progress=False)
    two = evaluate.evaluate(f"model:{out}", None, 2, 9, workers=2, progress=False)
    assert one == two


def test_grid_writes_table_json_and_figures(smoke_run, tmp_path, monkeypatch):
    out, _ = smoke_run
    regimes = {"nominal": {"start_reserve_n": 50.0}, "ood": {"payload_mass": [2.5, 3.5], "crane": LONG_CABLE}}
    cfg = evaluate.GridConfig(
        agents={"ppo": (str(out),)}, baselines=("zv",), pendulums=("single", "double"), regimes=regimes, episodes=1
    )
    cache = tmp_path / "cache"
    cells = evaluate.run_grid(cfg, 1, False, cache)
    # the single-pendulum agent is evaluated on the single pendulum only; the baseline on both
    assert list(cells) == ["single / nominal", "single / ood", "double / nominal", "double / ood"]
    assert list(cells["single / nominal"]) == ["ppo", "zv"] and list(cells["double / ood"]) == ["zv"]
    data = {"command": "test", "commit": "x", "config": evaluate.asdict(cfg), "cells": cells}
    written = evaluate.write_grid(data, tmp_path)
    assert all(p.is_file() and p.stat().st_size > 0 for p in written)
    text = (tmp_path / "evaluation.md").read_text()
    assert "| ppo | on |" in text and "| zv | off |" in text
    assert "| policy | shield | single / nominal | single / ood | double / nominal | double / ood |" in text
    assert text.count("| policy | unshielded deliveries kept | of those clear of the buffer |") == len(cells)
    # --render rewrites the tables and figures from the JSON alone
    (tmp_path / "evaluation.md").unlink()
    argv = ["--render", str(tmp_path / "evaluation.json"), "--out", str(tmp_path)]
    assert evaluate.main(argv) == 0
    assert (tmp_path / "evaluation.md").read_text() == text
    assert "## double pendulum, ood: payload 2.5-3.5 kg, crane `configs/crane/lab_long_cable.yaml`" in text
    # a second call with the same grid takes every block from the cache
    monkeypatch.setattr(evaluate, "evaluate", lambda *a, **k: pytest.fail("ran an episode"))
    assert evaluate.run_grid(cfg, 1, False, cache) == json.loads(json.dumps(cells))
    # a grid that adds a regime reuses the blocks it shares (and runs none here)
    more = evaluate.GridConfig(
        agents=cfg.agents, baselines=("zv",), pendulums=cfg.pendulums, regimes={**regimes, "heavy": {}}, episodes=1
    )
    assert list(evaluate.run_grid(more, 1, False, cache, pendulums=())) == list(cells)
    # other seeds do not reuse them; with only one pendulum the other's blocks are left out
    other = evaluate.GridConfig(agents={}, baselines=("zv",), episodes=1, seed=4)
    assert evaluate.run_grid(other, 1, False, cache, pendulums=("double",)) == {}


def test_a_longer_grid_extends_an_earlier_result_with_only_the_seeds_it_lacks(tmp_path, monkeypatch):
    regimes = {"nominal": {"start_reserve_n": 50.0}}
    short = evaluate.GridConfig(agents={}, baselines=("zv",), regimes=regimes, episodes=1, seed=7)
    longer = evaluate.GridConfig(agents={}, baselines=("zv",), regimes=regimes, episodes=2, seed=7)
    fresh = evaluate.run_grid(longer, 1, False)
    earlier = {
        "command": "t",
        "commit": "old",
        "config": evaluate.asdict(short),
        "cells": evaluate.run_grid(short, 1, False),
    }
    played = []
    real = evaluate.evaluate
    monkeypatch.setattr(evaluate, "evaluate", lambda *a, **k: played.append(a[2:4]) or real(*a, **k))
    commits: dict[str, str] = {}
    cells = evaluate.run_grid(longer, 1, False, tmp_path, commits=commits, extend=[json.loads(json.dumps(earlier))])
    assert played == [(1, 8), (1, 8)]  # shield off and on: the second seed only
    assert commits["single / nominal"].startswith("old (seeds 7-7) + ")
    for arm in ("off", "on"):
        got, want = cells["single / nominal"]["zv"][arm], fresh["single / nominal"]["zv"][arm]
        assert got["records"] == want["records"] and got["episodes"] == 2
        assert got["success_rate"] == want["success_rate"] and got["mean_time_s"] == pytest.approx(want["mean_time_s"])
    # a call that leaves the block out returns the earlier one as it is, saying so
    kept: dict[str, str] = {}
    as_is = evaluate.run_grid(
        longer, 1, False, None, pendulums=(), commits=kept, extend=[json.loads(json.dumps(earlier))]
    )
    assert as_is == json.loads(json.dumps(earlier["cells"])) and kept == {"single / nominal": "old (seeds 7-7 only)"}
    data = {"command": "t", "commit": "new", "block_commits": kept, "config": evaluate.asdict(longer), "cells": as_is}
    assert "(**1 episodes per policy and model**, seeds 7..7" in evaluate.table(data)
    # the extended block is cached as the longer grid's; a grid with fewer episodes is not extended from it
    monkeypatch.setattr(evaluate, "evaluate", lambda *a, **k: pytest.fail("ran an episode"))
    assert evaluate.run_grid(longer, 1, False, tmp_path) == json.loads(json.dumps(cells))
    assert evaluate.run_grid(short, 1, False, tmp_path, pendulums=()) == {}


def test_a_grid_shields_with_its_backups_and_keys_its_blocks_by_them(tmp_path, monkeypatch, capsys):
    from crane_gym.wrappers import StabilityShield

    with pytest.raises(ConfigError) as err:
        evaluate.GridConfig(agents={}, backups=["brake_soft"])
    assert err.value.field == "backups"
    regimes = {"nominal": {"start_reserve_n": 50.0}}
    quarter = evaluate.GridConfig(
        agents={}, baselines=("zv",), regimes=regimes, episodes=1, seed=7, backups=["brake_full", "brake_quarter"]
    )
    assert quarter.backups == ("brake_quarter", "brake_full")  # gentlest first
    seen = []
    real = evaluate.evaluate
    monkeypatch.setattr(evaluate, "evaluate", lambda *a, **k: seen.append(k["backups"]) or real(*a, **k))
    cells = evaluate.run_grid(quarter, 1, False, tmp_path)
    assert seen == [quarter.backups] * 2  # shield off and on
    env, _ = evaluate.build(evaluate.EpisodeJob("zv", 20.0, "single", None, 0.0, 7, backups=quarter.backups))
    try:
        shielded = env
        while not isinstance(shielded, StabilityShield):
            shielded = shielded.env
        assert shielded.shield.backups == quarter.backups
    finally:
        env.close()

    def key(config):
        return evaluate._block_key(json.loads(json.dumps(config)), "single", "nominal")

    default = evaluate.GridConfig(agents={}, baselines=("zv",), regimes=regimes, episodes=1, seed=7)
    before = {k: v for k, v in evaluate.asdict(default).items() if k != "backups"}  # saved before the field
    assert default.backups == DEFAULT_BACKUPS
    assert key({**before, "backups": ["brake_half", "brake_full"]}) == key(before)  # UNNAMED_BACKUPS
    assert key(evaluate.asdict(default)) != key(before)  # the default has the quarter brake: not the old blocks
    assert key(evaluate.asdict(quarter)) != key(before)
    monkeypatch.setattr(evaluate, "evaluate", lambda *a, **k: pytest.fail("ran an episode"))
    assert evaluate.run_grid(quarter, 1, False, tmp_path) == json.loads(json.dumps(cells))
    assert evaluate.run_grid(default, 1, False, tmp_path, pendulums=()) == {}  # not the quarter's block
    data = {"command": "t", "commit": "x", "config": evaluate.asdict(quarter), "cells": cells}
    assert "buffer 20 N, backups brake_quarter, brake_full." in evaluate.table(data)
    with pytest.raises(SystemExit) as exit_:
        evaluate.main(["--policy", "zv", "--shield", "on", "--episodes", "1", "--backups", "brake_soft"])
    assert exit_.value.code == 2 and "--backups: unknown backup 'brake_soft'" in capsys.readouterr().err


def test_a_grid_shields_with_its_step_limit_and_keys_its_blocks_by_it_where_not_the_unnamed_one(capsys):
    from crane_gym.wrappers import StabilityShield

    with pytest.raises(ConfigError) as err:
        evaluate.GridConfig(agents={}, jerk_n_per_kg=-1.0)
    assert err.value.field == "jerk_n_per_kg"
    from crane_gym.experiments.shield import UNNAMED_JERK_N_PER_KG

    grid = dict(agents={}, baselines=("zv",), regimes={"nominal": {}}, episodes=1, seed=7)
    default = evaluate.GridConfig(**grid, jerk_n_per_kg=UNNAMED_JERK_N_PER_KG)
    lower = evaluate.GridConfig(**grid, jerk_n_per_kg=30.0)

    def key(cfg, shield=True):
        return evaluate._block_key(json.loads(json.dumps(evaluate.asdict(cfg))), "single", "nominal", shield=shield)

    saved = json.loads(json.dumps(evaluate.asdict(default)))
    before = {k: v for k, v in saved.items() if k != "jerk_n_per_kg"}  # saved before the field
    assert key(default) == evaluate._block_key(before, "single", "nominal") != key(lower)
    assert key(default, shield=False) == key(lower, shield=False)  # the unshielded arms are shared
    data = {"command": "t", "commit": "x", "config": evaluate.asdict(lower), "cells": {}}
    assert ", step limit 30 N/kg." in evaluate.table(data)
    assert "step limit" not in evaluate.table({**data, "config": before})
    env, _ = evaluate.build(evaluate.EpisodeJob("zv", 20.0, "single", None, 0.0, 7, jerk_n_per_kg=30.0))
    try:
        shielded = env
        while not isinstance(shielded, StabilityShield):
            shielded = shielded.env
        assert shielded.shield.jerk_n_per_kg == 30.0
    finally:
        env.close()
    with pytest.raises(SystemExit) as exit_:
        evaluate.main(["--policy", "zv", "--shield", "on", "--episodes", "1", "--jerk-n-per-kg", "0"])
    assert exit_.value.code == 2 and "--jerk-n-per-kg: expected" in capsys.readouterr().err


def test_a_grid_with_another_shield_plays_only_its_shielded_arms(tmp_path, monkeypatch):
    """A saved block that differs only in the shield (backups, buffer) gives its
    unshielded arms, and the block's commit says so; one of other seeds does not."""
    regimes = {"nominal": {"start_reserve_n": 50.0}}
    grid = dict(agents={}, baselines=("zv",), regimes=regimes, episodes=1, seed=7)
    half = evaluate.GridConfig(**grid, backups=["brake_half", "brake_full"])
    first = evaluate.run_grid(half, 1, False, tmp_path)
    played = []
    real = evaluate.evaluate
    monkeypatch.setattr(evaluate, "evaluate", lambda *a, **k: played.append(a[1]) or real(*a, **k))
    others = [{}, {"threshold_n": 15.0}, {"backups": ["brake_half", "brake_full"], "jerk_n_per_kg": 30.0}]
    for other in (evaluate.GridConfig(**{**grid, **changes}) for changes in others):
        played.clear()
        commits = {}
        cells = evaluate.run_grid(other, 1, False, tmp_path, commits=commits)
        (key,) = cells
        assert played == [other.threshold_n]  # the shielded arm only
        assert cells[key]["zv"]["off"] == json.loads(json.dumps(first[key]["zv"]["off"]))
        assert "(shield on; shield off: " in commits[key]
    played.clear()
    evaluate.run_grid(evaluate.GridConfig(**{**grid, "seed": 8}), 1, False, tmp_path)
    assert played == [None, 20.0]  # other seeds: both arms
    # from earlier results (``--extend``, repeatable), without a cache
    earlier = json.loads(
        json.dumps({"command": "t", "commit": "abc1234", "config": evaluate.asdict(half), "cells": first})
    )
    other = json.loads(json.dumps({**earlier, "config": {**earlier["config"], "seed": 8}}))
    played.clear()
    commits = {}
    cells = evaluate.run_grid(evaluate.GridConfig(**grid), 1, False, None, commits=commits, extend=[other, earlier])
    assert played == [20.0] and commits[key].endswith("shield off: abc1234)")


def test_extend_rejects_a_file_that_is_not_a_grid_result(tmp_path, capsys):
    bad = tmp_path / "x.json"
    bad.write_text("[1]")
    with pytest.raises(SystemExit) as exit_:
        evaluate.main(["--grid", "configs/eval/quick.yaml", "--extend", str(bad), "--out", str(tmp_path)])
    assert exit_.value.code == 2 and "--extend:" in capsys.readouterr().err


LONG_CABLE = "configs/crane/lab_long_cable.yaml"


def test_ood_regime_simulates_the_long_cable_and_plans_for_the_lab_crane():
    job = evaluate.EpisodeJob("zv", None, "double", (2.5, 3.5), 0.0, 5, crane=LONG_CABLE)
    env, policy = evaluate.build(job)
    try:
        assert env.unwrapped.params.l == pytest.approx(1.2) and env.unwrapped.params.l1 == pytest.approx(0.6)
        assert policy.p.l == pytest.approx(1.0) and policy.p.is_double  # planned for the lab crane
    finally:
        env.close()


@pytest.mark.parametrize(
    ("regimes", "field"),
    [
        ({"a": {"payload_mass": [3, 1]}}, "regimes.a.payload_mass"),
        ({"a": {"crane": "configs/crane/none.yaml"}}, "regimes.a.crane"),
        ({"a": {"mass": [1, 2]}}, "regimes.a.mass"),
        ({}, "regimes"),
    ],
)
def test_grid_regimes_name_the_bad_field(regimes, field):
    with pytest.raises(ConfigError) as err:
        evaluate.GridConfig(agents={}, regimes=regimes)
    assert err.value.field == field


def test_committed_grids_load_their_fields():
    for path in Path("configs/eval").glob("*.yaml"):
        evaluate.GridConfig(**yaml.safe_load(path.read_text()))  # load_grid would also check the models


@pytest.mark.parametrize(
    "argv",
    [
        ["--policy", "zv", "--shield", "maybe"],
        ["--policy", "pid"],
        ["--model", "/nonexistent"],
        ["--policy", "zv", "--episodes", "0"],
        ["--policy", "zv", "--payload-mass", "2", "1"],
        ["--policy", "zv", "--threshold", "nan"],
        ["--render", "/nonexistent.json"],
        ["--render", "pyproject.toml"],
    ],
)
def test_evaluate_cli_rejects_bad_input(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        evaluate.main(argv)
    assert exc.value.code == 2


def test_grid_config_rejects_missing_models(tmp_path):
    path = tmp_path / "grid.yaml"
    path.write_text(yaml.safe_dump({"agents": {"ppo": [str(tmp_path / "none")]}}))
    with pytest.raises(ConfigError, match=r"agents\.ppo"):
        evaluate.load_grid(path)


def test_gif_seeds_prefer_episodes_that_bucked_without_the_shield():
    cfg = evaluate.GridConfig(agents={"ppo": ("a", "b")}, episodes=5, seed=10, gifs=3)
    records = [
        Episode(seed, "bucking", 40, 1.7, -9.0, -1.0, 2.0, model=model).as_dict() for model, seed in ((0, 12), (1, 11))
    ]
    cells = {"ppo": {"off": {"records": records}}}
    assert evaluate.gif_seeds(cfg, cells) == [12, 10, 11]
    assert evaluate.gif_seeds(evaluate.GridConfig(agents={"ppo": ("a",)}), cells) == []
    with pytest.raises(ConfigError, match="gif_policy"):
        evaluate.GridConfig(agents={"ppo": ("a",)}, baselines=("zv",), gif_policy="bang-coast-bang")


def test_an_interrupted_run_is_loadable_and_resumes(tmp_path):
    """SIGTERM mid-training leaves a model that plays; --resume trains it on to the budget."""
    import os
    import signal
    import subprocess
    import sys
    import time

    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(
        yaml.safe_dump(
            {
                **yaml.safe_load(Path("configs/train/ppo_residual.yaml").read_text()),
                "total_timesteps": 200_000,
                "n_envs": 1,
                "eval_freq": 0,
                "checkpoint_freq": 0,
                "ppo": {"n_steps": 256, "batch_size": 64, "n_epochs": 1},
            }
        )
    )
    run = tmp_path / "run"
    argv = [sys.executable, "-m", "agents.train", "--config", str(cfg), "--out", str(run), "--no-progress"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and not (run / "episodes.csv").is_file():
        time.sleep(0.5)
    time.sleep(3.0)  # into the learning loop
    os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "--resume" in err.strip().splitlines()[-1] and "Traceback" not in err
    stopped = json.loads((run / "interrupted.json").read_text())
    assert stopped["signal"] == "SIGTERM" and 0 < stopped["timesteps"] < 200_000
    episodes = evaluate.evaluate(f"model:{run}", None, 1, 3, workers=1, progress=False)
    assert len(episodes) == 1  # the saved model plays
    target = stopped["timesteps"] + 512
    done = subprocess.run(
        [sys.executable, "-m", "agents.train", "--resume", str(run), "--timesteps", str(target), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["timesteps"] >= target and not (run / "interrupted.json").exists()
    assert len((run / "command.txt").read_text().splitlines()) == 2


def test_a_resumed_run_keeps_its_evaluations_and_monitor_log(tmp_path):
    """``resume``: the evaluations so far stay in ``evaluations.npz`` with the new ones
    after them, the first part's Monitor log is not overwritten (the resumed part's goes
    to ``monitor/resume1/``), and the summary's rate counts only the resumed steps."""
    import numpy as np

    from agents.train import train

    cfg = load_train_config("configs/train/ppo_full.yaml").replace(
        total_timesteps=256,
        n_envs=8,
        eval_freq=256,  # one evaluation per part (an episode runs to its time limit)
        eval_episodes=1,
        checkpoint_freq=0,
        ppo={"n_steps": 16, "batch_size": 64, "n_epochs": 1},
    )
    run = tmp_path / "run"
    train(cfg, run, "first", progress=False)
    first_monitor = (run / "monitor" / "monitor.csv").read_text()
    with np.load(run / "evaluations.npz") as data:
        before = data["timesteps"].tolist()
    summary = train(cfg.replace(total_timesteps=512), run, "second", progress=False, resume=True)
    with np.load(run / "evaluations.npz") as data:
        after, results = data["timesteps"].tolist(), data["results"]
    assert len(before) == 1 and after[:1] == before and len(after) == 2 and after[1] > before[0]
    assert results.shape == (2, 1)
    assert (run / "monitor" / "monitor.csv").read_text() == first_monitor
    assert (run / "monitor" / "resume1" / "monitor.csv").is_file()
    assert summary["resumed_at_timesteps"] == 256 and summary["timesteps"] == 512
    assert summary["steps_per_second"] == pytest.approx(256 / summary["seconds"], rel=0.05)
    assert (run / "command.txt").read_text().splitlines() == ["first", "second"]


def test_full_action_training_on_the_fast_env_plays_in_pybullet(tmp_path):
    """``fast: true``: PPO on the batched fast env; the run directory plays in the
    PyBullet env (the same observation, no wrapper)."""
    cfg = load_train_config("configs/train/ppo_full.yaml").replace(
        total_timesteps=1024,
        n_envs=16,
        eval_freq=512,
        eval_episodes=2,
        checkpoint_freq=0,
        ppo={"n_steps": 64, "batch_size": 256, "n_epochs": 1},
    )
    summary = train.train(cfg, tmp_path, "test", progress=False)
    assert summary["timesteps"] == 1024
    for name in ("model.zip", "vecnormalize.pkl", "episodes.csv", "evaluations.npz", "monitor/monitor.csv"):
        assert (tmp_path / name).is_file(), name
    rows = list(csv.DictReader((tmp_path / "episodes.csv").open()))
    assert rows and {r["end"] for r in rows} <= {"delivered", "time_limit", "bucking"}
    one = evaluate.evaluate(f"model:{tmp_path}", None, 1, 3, workers=1, progress=False)
    assert one == evaluate.evaluate(f"model:{tmp_path}", None, 1, 3, workers=1, progress=False)
    assert one[0].steps >= 1
    report = train.report(tmp_path, level=0.0, window=1)  # level 0: reached at the first episode
    assert report["training_episodes"] == len(rows)
    assert report["training_success_reached_at_steps"] == int(rows[0]["timesteps"])
    assert report["training_success_reached_at_s"] is not None and report["timesteps"] == 1024
    assert train.report(tmp_path, level=1.01)["training_success_reached_at_steps"] is None


def test_report_of_several_runs_counts_each_ones_buckings_and_plots_them(tmp_path, capsys):
    header = "timesteps,return,length,end,cost,interventions,min_margin_deg\n"
    ends = {"shielded/seed0": ["delivered"] * 4, "control/seed0": ["delivered", "bucking", "bucking", "time_limit"]}
    for name, rows in ends.items():
        run = tmp_path / name
        run.mkdir(parents=True)
        lines = [f"{64 * (k + 1)},1.0,10,{end},0.0,0,5.0\n" for k, end in enumerate(rows)]
        (run / "episodes.csv").write_text(header + "".join(lines))
    png = tmp_path / "curves.png"
    assert train.main(["--report", *(str(tmp_path / n) for n in ends), "--plot", str(png)]) == 0
    reports = json.loads(capsys.readouterr().out)
    assert [r["training_buckings"] for r in reports] == [0, 2] and [r["training_episodes"] for r in reports] == [4, 4]
    assert png.stat().st_size > 0
    with pytest.raises(SystemExit) as exit_:
        train.main(["--config", "configs/train/ppo_full.yaml", "--plot", str(png)])
    assert exit_.value.code == 2 and "--plot: only with --report" in capsys.readouterr().err


def test_full_action_training_through_the_batched_shield(tmp_path):
    """``fast: true`` with ``shield: true``: training runs through
    ``VectorStabilityShield``, and each env's info carries its shield report as
    ``StabilityShield``'s does (Python scalars, the executed action)."""
    cfg = load_train_config("configs/train/ppo_full.yaml").replace(
        shield=True,
        total_timesteps=256,
        n_envs=8,
        eval_freq=0,
        checkpoint_freq=0,
        ppo={"n_steps": 32, "batch_size": 128, "n_epochs": 1},
    )
    summary = train.train(cfg, tmp_path, "test", progress=False)
    assert summary["timesteps"] == 256
    venv = train.make_venv(cfg, 2, 0)
    venv.reset()
    _, _, _, infos = venv.step(np.ones((2, 4), np.float32))
    assert {"intervened", "executed", "backup", "replay"} <= set(infos[0]["shield"])
    assert isinstance(infos[0]["shield"]["intervened"], bool) and infos[0]["shield"]["executed"].shape == (4,)
    assert venv.venv.venv.shield.recover  # the default
    assert not train.make_venv(cfg.replace(shield_recover=False), 2, 0).venv.venv.shield.recover
    assert venv.venv.venv.shield.pushes  # the default
    assert not train.make_venv(cfg.replace(shield_pushes=False), 2, 0).venv.venv.shield.pushes
    assert venv.venv.venv.shield.backups == DEFAULT_BACKUPS
    quarter = train.make_venv(cfg.replace(shield_backups=["brake_full", "brake_quarter"]), 2, 0)
    assert quarter.venv.venv.shield.backups == ("brake_quarter", "brake_full")
    assert venv.venv.venv.shield.jerk_n_per_kg == JERK_N_PER_KG
    assert train.make_venv(cfg.replace(shield_jerk_n_per_kg=30.0), 2, 0).venv.venv.shield.jerk_n_per_kg == 30.0


def test_init_from_fine_tunes_the_named_run(tmp_path, capsys):
    """``init_from``: the run starts from the named run's weights and normalization
    statistics (with a negligible learning rate it stays there, where a fresh policy
    would not); a directory that is no run, or one of the other pendulum, is named."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    tiny = {"n_steps": 32, "batch_size": 128, "n_epochs": 1}
    cfg = load_train_config("configs/train/ppo_full.yaml").replace(
        total_timesteps=256, n_envs=8, eval_freq=0, checkpoint_freq=0, ppo=tiny
    )
    train.train(cfg, tmp_path / "a", "test", progress=False)
    slow = {**tiny, "learning_rate": 1e-9}
    train.train(cfg.replace(init_from=str(tmp_path / "a"), shield=True, seed=1, ppo=slow), tmp_path / "b", "t", False)
    train.train(cfg.replace(seed=1, ppo=slow), tmp_path / "c", "test", progress=False)  # the same, from scratch
    a, b, c = (PPO.load(tmp_path / run / "model.zip", device="cpu").policy.state_dict() for run in "abc")
    assert max(float(torch.max(torch.abs(a[k] - b[k]))) for k in a) < 1e-4
    assert max(float(torch.max(torch.abs(a[k] - c[k]))) for k in a) > 1e-2
    # init_log_std: the same start with the exploration reset, the other weights kept
    # (and a discount of its own, which its reward normalization takes)
    wide = cfg.replace(init_from=str(tmp_path / "a"), init_log_std=-0.25, seed=1, ppo={**slow, "gamma": 0.97})
    train.train(wide, tmp_path / "e", "t", False)
    e = PPO.load(tmp_path / "e" / "model.zip", device="cpu").policy.state_dict()
    assert VecNormalize.load(str(tmp_path / "e" / "vecnormalize.pkl"), train.make_venv(cfg, 1, 0)).gamma == 0.97
    assert torch.allclose(e["log_std"], torch.full_like(e["log_std"], -0.25), atol=1e-4)
    assert not torch.allclose(a["log_std"], e["log_std"], atol=1e-2)
    assert max(float(torch.max(torch.abs(a[k] - e[k]))) for k in a if k != "log_std") < 1e-4
    venv = train.make_venv(cfg, 1, 0)
    counts = [VecNormalize.load(str(tmp_path / run / "vecnormalize.pkl"), venv).obs_rms.count for run in "ab"]
    assert counts[1] == pytest.approx(2 * counts[0], abs=1e-3)  # b saw as many observations as a, on top of a's
    for init, message in ((tmp_path, "no model.zip"), (tmp_path / "a", "pendulum")):
        with pytest.raises(ConfigError, match=message) as err:
            cfg.replace(init_from=str(init), pendulum="double" if init != tmp_path else "single").check_init_from()
        assert err.value.field == "init_from"
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"fast": True, "residual": "none", "init_from": str(tmp_path / "none")}))
    with pytest.raises(SystemExit) as exit_:
        train.main(["--config", str(bad), "--out", str(tmp_path / "d")])
    assert exit_.value.code == 2 and "init_from" in capsys.readouterr().err and not (tmp_path / "d").exists()
