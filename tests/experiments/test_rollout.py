"""The one episode loop, record, runner and summary (crane_gym.experiments.rollout)."""

import json
from dataclasses import replace

import gymnasium
import numpy as np
import pytest

import crane_gym
from crane_gym.experiments.rollout import (
    OUTCOMES,
    Episode,
    by_model_and_seed,
    paired_times,
    play,
    run_parallel,
    summarize,
)


def ep(seed, outcome, time_s=10.0, model=0, margin=5.0, interventions=0, steps=240):
    return Episode(seed, outcome, steps, time_s, 1.0, margin, 1.0, interventions, 0, model)


def test_record_round_trips_through_json_keys():
    e = ep(3, "delivered", 12.3456789, model=2)
    d = e.as_dict()
    assert d["return"] == 1.0 and "return_" not in d and d["outcome"] == "delivered"
    assert Episode.from_dict(d) == e
    assert e.as_dict(4)["time_s"] == 12.3457
    with pytest.raises(ValueError, match="outcome"):
        ep(0, "time limit")  # the old spelling of record
    assert OUTCOMES == ("delivered", "bucking", "wheel_lift", "time_limit")


def test_summary_counts_and_rates():
    eps = [
        ep(0, "delivered", 10.0, margin=4.0),
        ep(1, "delivered", 14.0, margin=8.0),
        ep(2, "bucking", 3.0, margin=-1.0, steps=72),
        ep(3, "time_limit", 30.0, interventions=60, steps=720),
    ]
    s = summarize(eps)
    assert list(s)[:4] == ["episodes", "successes", "buckings", "mean_time_s"]
    assert (s["episodes"], s["successes"], s["buckings"], s["time_limits"]) == (4, 2, 1, 1)
    assert s["mean_time_s"] == 12.0 and s["median_time_s"] == 12.0
    assert s["success_rate"] == 0.5 and s["bucking_rate"] == 0.25
    assert s["min_margin_deg"]["min"] == -1.0 and s["min_margin_deg"]["median"] == 4.5
    assert s["interventions_per_step"] == pytest.approx(60 / (240 * 2 + 72 + 720))
    assert s["time_limit_distance_m"] is None  # not recorded
    far = [replace(e, final_distance_m=d) for e, d in zip(eps, (0.1, 0.1, 2.0, 1.5), strict=True)]
    assert summarize([*far, replace(far[3], final_distance_m=2.5)])["time_limit_distance_m"] == 2.0
    empty = summarize([])
    assert empty["episodes"] == 0 and empty["mean_time_s"] is None and list(empty) == list(s)


def test_outcome_agreement_pairs_by_key():
    from crane_gym.experiments.rollout import outcome_agreement

    a = [ep(0, "delivered"), ep(1, "bucking"), ep(2, "time_limit"), ep(3, "delivered")]
    b = [ep(0, "delivered"), ep(1, "time_limit"), ep(2, "time_limit"), ep(9, "bucking")]
    got = outcome_agreement(a, b)
    assert (got["episodes"], got["same"], got["rate"]) == (3, 2, 2 / 3)
    assert got["pairs"] == {"bucking/time_limit": 1, "delivered/delivered": 1, "time_limit/time_limit": 1}
    assert outcome_agreement(a, [])["rate"] is None


def test_paired_times_match_by_key():
    off = [ep(0, "delivered", 10.0), ep(1, "delivered", 12.0), ep(2, "bucking"), ep(0, "delivered", 20.0, model=1)]
    on = [ep(0, "delivered", 11.0), ep(1, "time_limit"), ep(2, "delivered", 9.0), ep(0, "delivered", 23.0, model=1)]
    assert paired_times(off[:3], on[:3]) == {
        "episodes": 1,
        "first_mean_time_s": 10.0,
        "second_mean_time_s": 11.0,
        "median_difference_s": 1.0,
        "p90_difference_s": 1.0,
    }
    both = paired_times(off, on, by_model_and_seed)
    assert both["episodes"] == 2 and both["first_mean_time_s"] == 15.0 and both["second_mean_time_s"] == 17.0
    assert both["median_difference_s"] == 2.0 and both["p90_difference_s"] == pytest.approx(2.8)  # of +1 and +3
    assert paired_times(off[2:3], on)["first_mean_time_s"] is None


def test_paired_time_differences_show_a_cost_carried_by_few_pairs():
    """Nine pairs as fast as before and one 10 s slower: mean cost 1 s, median 0."""
    off = [ep(k, "delivered", 5.0) for k in range(10)]
    on = [ep(k, "delivered", 15.0 if k == 3 else 5.0) for k in range(10)]
    got = paired_times(off, on)
    assert got["second_mean_time_s"] - got["first_mean_time_s"] == pytest.approx(1.0)
    assert got["median_difference_s"] == 0.0 and got["p90_difference_s"] == pytest.approx(1.0)


def _square(x: int) -> int:
    return x * x


def test_run_parallel_keeps_order_and_stops():
    jobs = list(range(7))
    assert (
        run_parallel(_square, jobs, 1, "t", False)
        == run_parallel(_square, jobs, 2, "t", False)
        == [x * x for x in jobs]
    )
    assert run_parallel(_square, jobs, 2, "t", False, stop=lambda r: r >= 9) == [0, 1, 4, 9]
    with pytest.raises(ValueError, match="--workers"):
        run_parallel(_square, jobs, 0, "t", False)


def test_play_counts_steps_and_ends_at_max_steps():
    env = gymnasium.make("MobileBoomCrane-v0")
    env.action_space.seed(0)
    try:
        e = play(env, lambda obs: np.zeros(4, np.float32), seed=4, max_steps=5)
        again = play(env, lambda obs: np.zeros(4, np.float32), seed=4, max_steps=5)
        # the least reserve is that of the wheel loads the env reported, the start included
        reported = [env.reset(seed=4)[1]["wheel_forces"]]
        infos = [env.step(np.zeros(4, np.float32))[4] for _ in range(5)]
        reported += [info["wheel_forces"] for info in infos]
    finally:
        env.close()
    assert e == again  # same seed, same episode
    assert e.outcome == "time_limit" and e.steps == 5 and e.time_s == pytest.approx(5 / 24)
    assert e.seed == 4 and e.interventions == 0 and 0.5 <= e.payload_mass <= 2.5
    reserves = [min(f.sum() - f - np.roll(f, -1)) for f in reported]  # the wheels off each edge
    assert e.min_reserve_n == pytest.approx(min(reserves)) and e.min_reserve_n > 0.0
    assert e.final_distance_m == pytest.approx(infos[-1]["distance"]) and e.final_distance_m > 0.2  # not delivered


def test_a_trace_follows_the_episode_it_records(capsys):
    """``shield-trace``: each arm's rows are its episode's steps (one per control step,
    the last at its end), the shielded rows count its interventions and its refusals, and
    carry what the shield executed; the unshielded rows carry no shield; the text shows
    each arm's outcome and the chosen steps."""
    from crane_gym.cli import main
    from crane_gym.experiments.shield import Job, describe_trace, shield_trace

    trace = shield_trace(Job("single", "zv", (1.5, 2.5), 20.0, 3))
    for arm in ("unshielded", "shielded"):
        rows, record = trace[arm]["steps"], trace[arm]["record"]
        assert [r["step"] for r in rows] == list(range(1, record["steps"] + 1))
        assert rows[-1]["distance_m"] == pytest.approx(record["final_distance_m"], abs=1e-4)
        assert min(r["reserve_n"] for r in rows) >= record["min_reserve_n"] - 1e-4
    off, on = trace["unshielded"]["steps"], trace["shielded"]["steps"]
    assert "intervened" not in off[0]
    assert sum(r["intervened"] for r in on) == trace["shielded"]["record"]["interventions"] > 0
    refused = sum(len(r["refused"].split("+")) for r in on if r["refused"])
    assert refused == sum(trace["shielded"]["record"]["refusals"].values())
    changed = next(r for r in on if r["intervened"])
    assert changed["executed"] != changed["proposed"] and len(changed["executed"]) == 4
    assert json.loads(json.dumps(trace)) == trace  # what --json prints
    text = describe_trace(trace, every=50).splitlines()
    assert text[0].startswith("unshielded: ") and text[1].startswith("shielded: ")
    assert len(text) == 3 + len(range(0, len(on), 50)) + ((len(on) - 1) % 50 != 0)
    assert main(["shield-trace", "--policy", "zv", "--every", "0"]) == 2
    assert "--every" in capsys.readouterr().err


def test_a_fast_env_trace_follows_its_first_seed():
    """``shield-trace --fast``: the rows of the vector loop's first seed are its episode's
    steps, its record is that of the same seed played alone (and, since each crane is
    predicted over its own horizon, that of the seed among others), and the shielded rows
    count its interventions."""
    from crane_gym.experiments.shield import Job, fast_arm, shield_trace

    trace = shield_trace(Job("single", "aggressive", (1.5, 2.5), 20.0, 5), fast=True, max_steps=120)
    for arm in ("unshielded", "shielded"):
        rows, record = trace[arm]["steps"], trace[arm]["record"]
        assert [r["step"] for r in rows] == list(range(1, record["steps"] + 1))
        assert rows[-1]["distance_m"] == pytest.approx(record["final_distance_m"], abs=1e-4)
    on = trace["shielded"]["steps"]
    assert sum(r["intervened"] for r in on) == trace["shielded"]["record"]["interventions"]
    assert json.loads(json.dumps(trace)) == trace
    alone = fast_arm("single", "aggressive", [5], (1.5, 2.5), 20.0, num_envs=1, progress=False, max_steps=120)
    assert alone[0].as_dict(4) == trace["shielded"]["record"]


def test_kept_deliveries_clear_of_the_buffer():
    from crane_gym.experiments.shield import kept_deliveries

    def at(seed, outcome, reserve):
        return Episode(seed, outcome, 240, 10.0, 1.0, 5.0, 1.0, min_reserve_n=reserve)

    off = [at(0, "delivered", 30.0), at(1, "delivered", 5.0), at(2, "delivered", 25.0), at(3, "bucking", -1.0)]
    on = [at(0, "delivered", 28.0), at(1, "time_limit", 21.0), at(2, "time_limit", 22.0), at(3, "delivered", 20.0)]
    assert kept_deliveries(off, on) == {"of": 3, "kept": 1, "rate": 1 / 3}
    clear = kept_deliveries(off, on, 20.0)
    assert (clear["clear_of"], clear["clear_kept"], clear["clear_rate"]) == (2, 1, 0.5)


def test_time_cost_tells_the_seeds_close_to_the_buffer_from_the_clear_ones():
    """The shield's extra time over the seeds both arms deliver, split by whether the
    unshielded run stayed clear of the buffer: here +1 s where it did, +9 s where not."""
    from crane_gym.experiments.shield import describe_time_cost, time_cost

    def at(seed, outcome, time_s, reserve):
        return Episode(seed, outcome, 240, time_s, 1.0, 5.0, 1.0, min_reserve_n=reserve)

    off = [at(0, "delivered", 5.0, 30.0), at(1, "delivered", 5.0, 25.0), at(2, "delivered", 6.0, 4.0)]
    off.append(at(3, "delivered", 6.0, 30.0))
    on = [at(0, "delivered", 6.0, 30.0), at(1, "delivered", 6.0, 25.0), at(2, "delivered", 15.0, 20.0)]
    on.append(at(3, "time_limit", 30.0, 29.0))  # not delivered shielded: not paired
    got = time_cost(off, on, 20.0)
    assert got["episodes"] == 3 and got["second_mean_time_s"] - got["first_mean_time_s"] == pytest.approx(11 / 3)
    assert got["median_difference_s"] == 1.0
    clear, close = got["clear"], got["close"]
    assert (clear["episodes"], clear["first_mean_time_s"], clear["second_mean_time_s"]) == (2, 5.0, 6.0)
    assert (close["episodes"], close["first_mean_time_s"], close["second_mean_time_s"]) == (1, 6.0, 15.0)
    line = describe_time_cost(got, 20.0)
    assert "clear of the 20 N buffer unshielded: 2, +1.00 s each, 18% of the extra time" in line
    assert "closer: 1, +9.00 s each, 82% of the extra time" in line
    # where the shield has to act at all: every unshielded episode below the buffer (seed 2)
    off.append(Episode(4, "bucking", 100, 2.5, -1.0, -1.0, 1.0, min_reserve_n=0.0))
    got = time_cost(off, on, 20.0)
    assert got["within_buffer"] == {"episodes": 5, "below": 2, "bucked": 1}
    assert describe_time_cost(got, 20.0).endswith("; unshielded, 2 of 5 episodes fell below the 20 N buffer (1 bucked)")
    assert "clear" not in time_cost(off, on) and "within_buffer" not in time_cost(off, on)
    assert describe_time_cost(time_cost(off[:1], on[3:], 20.0), 20.0) == (
        "no seed delivered in both arms; unshielded, 0 of 1 episodes fell below the 20 N buffer (0 bucked)"
    )


def test_kept_deliveries_pair_a_pooled_row_by_model_and_seed():
    """Two models on the same seeds: paired by seed alone, model 1's delivery would count
    for model 0's lost one; paired by model and seed it does not."""
    from crane_gym.experiments.rollout import by_model_and_seed
    from crane_gym.experiments.shield import kept_deliveries, time_cost

    def at(seed, model, outcome, reserve=30.0):
        return Episode(seed, outcome, 240, 10.0, 1.0, 5.0, 1.0, model=model, min_reserve_n=reserve)

    off = [at(0, 0, "delivered"), at(0, 1, "delivered", 5.0), at(1, 0, "delivered"), at(1, 1, "bucking")]
    on = [at(0, 0, "time_limit"), at(0, 1, "delivered"), at(1, 0, "delivered"), at(1, 1, "delivered")]
    got = kept_deliveries(off, on, 20.0, by_model_and_seed)
    assert (got["of"], got["kept"], got["clear_of"], got["clear_kept"]) == (3, 2, 2, 1)
    assert kept_deliveries(off, on)["of"] == 2  # by seed: the models' seeds merge
    cost = time_cost(off, on, 20.0, by_model_and_seed)
    assert (cost["episodes"], cost["clear"]["episodes"], cost["close"]["episodes"]) == (2, 1, 1)


def _dies_on_three(x: int) -> int:
    if x == 3:
        import os

        os._exit(1)  # as a worker killed by the OOM killer would
    return x


def test_a_dead_worker_names_its_job():
    from crane_gym.experiments.rollout import WorkerDied

    with pytest.raises(WorkerDied, match=r"a worker process died running job 3 of 6: 3"):
        run_parallel(_dies_on_three, list(range(6)), 2, "test batch", False)


def test_a_dead_worker_leaves_no_results_file(tmp_path, monkeypatch):
    """shield-eval-all writes its files only once every episode is in, each atomically."""
    from crane_gym.experiments import shield
    from crane_gym.experiments.rollout import WorkerDied

    monkeypatch.setattr(shield, "run_episode", _dies_on_three)
    # the job is its seed
    monkeypatch.setattr(shield, "Job", lambda pendulum, policy, mass, threshold, seed, *rest: seed)
    cfg = shield.EvalConfig(policies=("random",), pendulums=("single",), episodes=6, seed=0)
    with pytest.raises(WorkerDied):
        shield.evaluate_all(cfg, tmp_path, "test", workers=2, progress=False)
    assert list(tmp_path.iterdir()) == []


def test_shield_eval_all_resumes_from_its_cache(tmp_path, monkeypatch):
    """Each finished cell of shield-eval-all is saved in its cache and reused by a later
    run of the same cell on the same seeds and shield, so a run cut off in its second
    cell resumes there with the same files as a run in one go; other seeds run again,
    and a cell from another commit is named in the table."""
    import json

    from crane_gym.experiments import shield

    ran, dead = [], {"zv"}

    def episode(job):
        if job.policy in dead:
            raise KeyboardInterrupt  # as a run cut off in this cell
        ran.append((job.policy, job.seed, job.threshold_n))
        return Episode(job.seed, "delivered", 240, 10.0 + job.seed + (job.threshold_n is not None), 1.0, 5.0, 1.0)

    monkeypatch.setattr(shield, "run_episode", episode)
    cfg = shield.EvalConfig(policies=("random", "zv"), pendulums=("single",), episodes=2, seed=0)
    cache = tmp_path / "cache"
    with pytest.raises(KeyboardInterrupt):
        shield.evaluate_all(cfg, tmp_path / "a", "test", workers=1, progress=False, cache=cache)
    assert len(ran) == 4 and not (tmp_path / "a").exists()
    dead.clear()
    ran.clear()
    shield.evaluate_all(cfg, tmp_path / "a", "test", workers=1, progress=False, cache=cache)
    assert sorted({p for p, _, _ in ran}) == ["zv"] and len(ran) == 4  # random came from the cache
    shield.evaluate_all(cfg, tmp_path / "b", "test", workers=1, progress=False)
    for name in ("shield_eval.json", "shield_eval.md"):
        assert (tmp_path / "a" / name).read_text() == (tmp_path / "b" / name).read_text()
    ran.clear()
    other = shield.EvalConfig(policies=("random",), pendulums=("single",), episodes=2, seed=5)
    shield.evaluate_all(other, tmp_path / "c", "test", workers=1, progress=False, cache=cache)
    assert [s for _, s, _ in ran] == [5, 6, 5, 6]
    (saved,) = cache.glob("single_zv_*.json")
    saved.write_text(saved.read_text().replace(json.loads(saved.read_text())["commit"], "0123abc"))
    ran.clear()
    shield.evaluate_all(cfg, tmp_path / "d", "test", workers=1, progress=False, cache=cache)
    assert ran == []
    assert json.loads((tmp_path / "d" / "shield_eval.json").read_text())["cell_commits"]["single/zv"] == "0123abc"
    assert "Cell single/zv ran at `0123abc` (from the cache)." in (tmp_path / "d" / "shield_eval.md").read_text()


def test_a_cell_saved_without_backups_is_keyed_as_half_and_full_braking():
    """A cached cell from before the shield's backups were a choice has no ``backups``:
    its key is that of UNNAMED_BACKUPS (half and full braking) named, whatever the
    default, and differs from the key with the quarter brake."""
    from crane_gym.experiments import shield

    old = {"seed": 0, "threshold_n": 20.0, "policies": ["zv"]}
    named = {**old, "backups": ["brake_half", "brake_full"]}
    quarter = {**old, "backups": ["brake_quarter", "brake_half", "brake_full"]}
    assert shield._cell_key(old, "single/zv") == shield._cell_key(named, "single/zv")
    assert shield._cell_key(quarter, "single/zv") != shield._cell_key(old, "single/zv")
    assert shield.unnamed_backups(old) and not shield.unnamed_backups(quarter)


def test_a_cell_saved_without_a_step_limit_constant_is_keyed_as_the_unnamed_one():
    """A cell saved before the step limit's constant was a setting (no ``jerk_n_per_kg``)
    has the key of one at ``UNNAMED_JERK_N_PER_KG``, whatever the default; another constant
    keys a cell apart, and its shield's words (the tables, the safety count's pools) name it."""
    from crane_gym.experiments import shield

    old = {"seed": 0, "threshold_n": 20.0, "backups": ["brake_quarter", "brake_half", "brake_full"]}
    named, lower = {**old, "jerk_n_per_kg": shield.UNNAMED_JERK_N_PER_KG}, {**old, "jerk_n_per_kg": 30.0}
    assert shield.UNNAMED_JERK_N_PER_KG == 45.0  # the constant before it was a setting: never changes
    assert shield._cell_key(named, "single/zv") == shield._cell_key(old, "single/zv")
    assert shield._cell_key(lower, "single/zv") != shield._cell_key(old, "single/zv")
    assert shield._shield_of(named) == shield._shield_of(old)
    assert shield._shield_of(lower) == shield._shield_of(old) + ", step limit 30 N/kg"
    assert shield.unnamed_jerk(old) and not shield.unnamed_jerk(lower)


@pytest.mark.parametrize("shielded", [False, True])
def test_play_vector_gives_each_seed_its_episode_whatever_the_batch(shielded):
    """An episode of the vector loop depends on its seed alone: 5 seeds played 2 envs at a
    time (envs reset with the next seed as they end) give the records of 5 at once and of
    one at a time, random actions seeded per episode, with and without the shield."""
    from crane_gym.envs.fast import MobileBoomCraneFastVecEnv
    from crane_gym.experiments.policies import vector
    from crane_gym.experiments.rollout import play_vector
    from crane_gym.wrappers.shield import VectorStabilityShield

    def records(num_envs):
        envs = MobileBoomCraneFastVecEnv(
            num_envs=num_envs, max_episode_steps=30, autoreset=False, payload_mass_range=(1.5, 2.5)
        )
        if shielded:
            envs = VectorStabilityShield(envs)
        return [e.as_dict() for e in play_vector(envs, vector("random", envs), range(7, 12), progress=False)]

    two = records(2)
    assert [r["seed"] for r in two] == list(range(7, 12))
    assert two == records(5) == records(1)
    assert all(r["outcome"] in ("bucking", "time_limit") and 0 < r["steps"] <= 30 for r in two)
    assert any(r["interventions"] for r in two) == shielded
    # each intervention follows a refusal, counted per check (none unshielded)
    assert any(r["refusals"] for r in two) == shielded
    assert all(sum(r["refusals"].values()) >= r["interventions"] for r in two)
    assert all(r["final_distance_m"] > 0.0 for r in two)
    with pytest.raises(crane_gym.UserError, match="num_envs"):
        play_vector(MobileBoomCraneFastVecEnv(num_envs=3, autoreset=False), lambda o: np.zeros((3, 4)), [0, 1])


def test_a_long_shielded_episode_is_the_same_in_any_batch():
    """Through ``VectorStabilityShield`` a crane's plans are predicted over its own horizon
    and switch times: 200 steps of the aggressive policy on the double pendulum, payloads
    0.2-2.5 kg, give the same records in a batch of 3 as one at a time (with the batch's
    horizon, 1 of these 3 was)."""
    from crane_gym.envs.fast import MobileBoomCraneFastVecEnv
    from crane_gym.experiments.policies import vector
    from crane_gym.experiments.rollout import play_vector
    from crane_gym.wrappers.shield import VectorStabilityShield

    def records(num_envs):
        envs = VectorStabilityShield(
            MobileBoomCraneFastVecEnv(
                num_envs=num_envs,
                max_episode_steps=200,
                autoreset=False,
                payload_mass_range=(0.2, 2.5),
                pendulum="double",
            )
        )
        return [e.as_dict() for e in play_vector(envs, vector("aggressive", envs), range(7, 10), progress=False)]

    together = records(3)
    assert all(r["interventions"] > 0 for r in together)
    assert together == records(1)
