"""Shielded against unshielded on the same seeds (``crane-gym shield-eval``, ``shield-eval-all``)
and the choice of the shield's buffer (``crane-gym shield-calibrate``).

Every episode is one job (pendulum, policy, payload mass range, threshold or None for
unshielded, seed), played by :func:`crane_gym.experiments.rollout.play` in a process pool
(:func:`~crane_gym.experiments.rollout.run_parallel`), so the same seed gives the same
episode whatever the pool size. Summaries are :func:`~crane_gym.experiments.rollout.summarize`'s.
"""

from __future__ import annotations

import hashlib
import json
import re
import textwrap
from collections.abc import Callable, Hashable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from crane_gym.configio import ConfigError, as_choice, as_float, as_int, as_mass_range
from crane_gym.errors import UserError
from crane_gym.experiments import git_commit
from crane_gym.experiments.policies import SCRIPTED, check_policy
from crane_gym.experiments.rollout import (
    Episode,
    by_seed,
    outcome_agreement,
    paired_times,
    play,
    play_vector,
    run_parallel,
    summarize,
)
from crane_gym.fileio import save_figure, write_text
from crane_gym.params import PENDULUMS
from crane_gym.wrappers.shield import (
    DEFAULT_BACKUPS,
    DEFAULT_PUSHES,
    DEFAULT_RECOVER,
    DEFAULT_THRESHOLD_N,
    JERK_N_PER_KG,
    backup_names,
    check_jerk,
)


class Job(NamedTuple):
    pendulum: str
    policy: str  #: a spec of ``crane_gym.experiments.policies``
    payload_mass: tuple[float, float] | None
    threshold_n: float | None  #: None: unshielded
    seed: int
    recover: bool = DEFAULT_RECOVER  #: the shield's recovery (``SafetyFilter``)
    pushes: bool = DEFAULT_PUSHES  #: the shield's held pushes (``SafetyFilter``)
    backups: tuple[str, ...] = DEFAULT_BACKUPS  #: the shield's backups (``SafetyFilter``)
    jerk_n_per_kg: float = JERK_N_PER_KG  #: the shield's step limit's constant (``SafetyFilter``)


def run_episode(job: Job, trace: list[dict[str, Any]] | None = None, max_steps: int | None = None) -> Episode:
    """One episode of ``job`` (:func:`~crane_gym.experiments.rollout.play`; ``trace``: its
    rows, :func:`~crane_gym.experiments.rollout.trace_row`; ``max_steps``: cut after that
    many control steps)."""
    from crane_gym.experiments.policies import make

    kwargs = {} if job.payload_mass is None else {"payload_mass_range": tuple(job.payload_mass)}
    env, policy = make(
        job.policy,
        job.pendulum,
        job.threshold_n,
        kwargs,
        job.seed,
        recover=job.recover,
        pushes=job.pushes,
        backups=job.backups,
        jerk_n_per_kg=job.jerk_n_per_kg,
    )
    try:
        return play(env, policy, job.seed, max_steps=max_steps, trace=trace)
    finally:
        env.close()


def shield_trace(job: Job, fast: bool = False, max_steps: int | None = None) -> dict[str, Any]:
    """``job``'s episode step by step without the shield and with it at ``job.threshold_n``
    (``crane-gym shield-trace``), in PyBullet or, ``fast``, on the fast env (one env,
    :func:`fast_arm`), the first ``max_steps`` control steps (None: all): per arm the
    episode's record and its ``steps`` (rows of :func:`~crane_gym.experiments.rollout.trace_row`)."""
    out = {}
    for name, threshold in (("unshielded", None), ("shielded", job.threshold_n)):
        rows: list[dict[str, Any]] = []
        if fast:
            (episode,) = fast_arm(
                job.pendulum,
                job.policy,
                [job.seed],
                job.payload_mass,
                threshold,
                recover=job.recover,
                num_envs=1,
                progress=False,
                pushes=job.pushes,
                backups=job.backups,
                max_steps=max_steps,
                jerk_n_per_kg=job.jerk_n_per_kg,
                trace=rows,
            )
        else:
            episode = run_episode(job._replace(threshold_n=threshold), rows, max_steps)
        out[name] = {"record": episode.as_dict(4), "steps": rows}
    return out


def describe_trace(trace: dict[str, Any], every: int = 1) -> str:
    """A :func:`shield_trace` as text: each arm's outcome, then every ``every``-th step (and
    the last) of the shielded arm beside the unshielded arm's distance at that step: whether
    the shield passed the proposal or changed it (why: the refusals, and whether it
    recovered, replayed, pushed or was infeasible), the backup of the executed plan."""
    off, on = trace["unshielded"], trace["shielded"]
    lines = [
        f"{name}: {arm['record']['outcome']} after {arm['record']['time_s']:.2f} s, "
        f"{arm['record']['interventions']} interventions"
        for name, arm in trace.items()
    ]
    lines.append(
        "step | distance off / on [m] | reserve on [N] | level [N] | predicted [N] | shield | proposed -> executed"
    )
    steps = on["steps"]

    def num(x: float | None) -> str:
        return "-" if x is None else f"{x:.2f}"

    for k, row in enumerate(steps):
        if k % every and k != len(steps) - 1:
            continue
        other = off["steps"][k]["distance_m"] if k < len(off["steps"]) else None
        flags = [f for f in ("recovering", "replay", "push", "infeasible") if row[f]]
        why = "+".join([row["refused"], *flags] if row["refused"] else flags) or "changed"
        what = f"changed: {why}" if row["intervened"] else "passed"
        proposed, executed = (" ".join(f"{x:+.2f}" for x in row[name]) for name in ("proposed", "executed"))
        lines.append(
            f"{row['step']:4d} | {num(other)} / {num(row['distance_m'])} | {num(row['reserve_n'])} | "
            f"{row['level_n']:.1f} | {row['predicted_reserve_n']:.1f} | {what} ({row['backup'] or 'none'}) | "
            f"[{proposed}] -> [{executed}]"
        )
    return "\n".join(lines)


def _bucked(e: Episode) -> bool:
    return e.outcome == "bucking"


def arm(episodes: Sequence[Episode]) -> dict[str, Any]:
    """An arm's JSON: the summary and the per-episode ``records``."""
    return {**summarize(episodes), "records": [e.as_dict(4) for e in episodes]}


def fast_arm(
    pendulum: str,
    policy: str,
    seeds: Sequence[int],
    payload_mass: tuple[float, float] | None,
    threshold_n: float | None,
    recover: bool = DEFAULT_RECOVER,
    num_envs: int = 256,
    progress: bool = True,
    pushes: bool = DEFAULT_PUSHES,
    backups: tuple[str, ...] = DEFAULT_BACKUPS,
    stochastic_seed: int | None = None,
    max_steps: int | None = None,
    jerk_n_per_kg: float = JERK_N_PER_KG,
    trace: list[dict[str, Any]] | None = None,
) -> list[Episode]:
    """One episode per seed on the fast vector env (``MobileBoomCraneFastVecEnv``,
    ``num_envs`` at a time, :func:`~crane_gym.experiments.rollout.play_vector`), through
    :class:`~crane_gym.wrappers.shield.VectorStabilityShield` at ``threshold_n`` (None:
    unshielded; ``recover``, ``pushes``, ``backups``, ``jerk_n_per_kg``: its settings);
    ``policy`` one of :func:`crane_gym.experiments.policies.vector`'s (``stochastic_seed``:
    a model's actions sampled, as in training); ``max_steps``: each episode truncated
    after that many control steps (None: the env's time limit); ``trace``:
    the first seed's rows (:func:`~crane_gym.experiments.rollout.play_vector`)."""
    from crane_gym.envs.fast import DEFAULT_MAX_EPISODE_STEPS, MobileBoomCraneFastVecEnv
    from crane_gym.experiments.policies import vector
    from crane_gym.wrappers.shield import VectorStabilityShield

    kwargs = {} if payload_mass is None else {"payload_mass_range": tuple(payload_mass)}
    envs: Any = MobileBoomCraneFastVecEnv(
        num_envs=min(num_envs, len(seeds)),
        max_episode_steps=DEFAULT_MAX_EPISODE_STEPS if max_steps is None else max_steps,
        autoreset=False,
        pendulum=pendulum,
        **kwargs,
    )
    if threshold_n is not None:
        envs = VectorStabilityShield(
            envs, threshold_n, recover=recover, pushes=pushes, backups=backups, jerk_n_per_kg=jerk_n_per_kg
        )
    name = "unshielded" if threshold_n is None else "shielded"
    desc = f"fast {name} {pendulum} {policy}"
    return play_vector(envs, vector(policy, envs, stochastic_seed), seeds, desc, progress, trace)


def shield_eval(
    pendulum: str,
    policy: str,
    episodes: int,
    payload_mass: tuple[float, float] | None = None,
    threshold_n: float = DEFAULT_THRESHOLD_N,
    seed: int = 0,
    workers: int = 1,
    progress: bool = True,
    recover: bool = DEFAULT_RECOVER,
    fast_envs: int | None = None,
    pushes: bool = DEFAULT_PUSHES,
    backups: tuple[str, ...] = DEFAULT_BACKUPS,
    stochastic: bool = False,
    max_steps: int | None = None,
    jerk_n_per_kg: float = JERK_N_PER_KG,
) -> dict[str, Any]:
    """The same ``episodes`` seeds (from ``seed``) without and with the shield (``recover``,
    ``pushes``, ``backups``, ``jerk_n_per_kg``: with its recovery, its held pushes, those
    backups, that step limit's constant): each arm's summary and records,
    ``shield_time_cost`` (:func:`time_cost`) and ``kept_deliveries``. With
    ``fast_envs``, on the fast env, that many at a time (:func:`fast_arm`; in this
    process, ``workers`` unused), else in PyBullet. Fast env only: ``stochastic``, a
    model's actions sampled as in training (torch seeded with ``seed`` in each arm: a
    stress test of the shield under a learner's exploration); ``max_steps``, episodes
    truncated after that many control steps (recorded in each arm)."""
    check_policy(policy)
    if fast_envs is None and (stochastic or max_steps is not None):
        raise UserError(f"{'--stochastic' if stochastic else '--max-steps'}: only on the fast env (--fast-envs)")
    seeds = range(seed, seed + episodes)
    arms = {}
    for name, threshold in (("unshielded", None), ("shielded", threshold_n)):
        if fast_envs is not None:
            arms[name] = fast_arm(
                pendulum,
                policy,
                seeds,
                payload_mass,
                threshold,
                recover,
                fast_envs,
                progress,
                pushes,
                backups,
                seed if stochastic else None,
                max_steps,
                jerk_n_per_kg,
            )
            continue
        jobs = [
            Job(pendulum, policy, payload_mass, threshold, s, recover, pushes, backups, jerk_n_per_kg) for s in seeds
        ]
        arms[name] = run_parallel(run_episode, jobs, workers, f"{name} {pendulum} {policy}", progress)
    result: dict[str, Any] = {name: arm(eps) for name, eps in arms.items()}
    if fast_envs is not None:
        for name in arms:
            result[name].update(stochastic=stochastic, max_steps=max_steps)
    result["shielded"].update(
        threshold_n=threshold_n, recover=recover, pushes=pushes, backups=list(backups), jerk_n_per_kg=jerk_n_per_kg
    )
    result["shield_time_cost"] = time_cost(arms["unshielded"], arms["shielded"], threshold_n)
    result["kept_deliveries"] = kept_deliveries(arms["unshielded"], arms["shielded"], threshold_n)
    return result


def kept_deliveries(
    unshielded: Sequence[Episode],
    shielded: Sequence[Episode],
    buffer_n: float | None = None,
    key: Callable[[Episode], Hashable] = by_seed,
) -> dict[str, Any]:
    """Of the seeds the unshielded policy delivers (so without bucking), how many the
    shielded one delivers too: ``of``, ``kept`` and their ratio ``rate``. With
    ``buffer_n``, also of those whose simulated reserve never fell below it (deliveries
    that did not pass closer to tipping than the shield is asked to stay): ``clear_of``,
    ``clear_kept``, ``clear_rate``. Episodes are paired by ``key`` (default the seed;
    ``by_model_and_seed`` for a row that pools models)."""

    def count(done: set[Hashable]) -> tuple[int, int, float | None]:
        kept = sum(e.outcome == "delivered" and key(e) in done for e in shielded)
        return len(done), kept, kept / len(done) if done else None

    delivered = [e for e in unshielded if e.outcome == "delivered"]
    of, kept, rate = count({key(e) for e in delivered})
    out: dict[str, Any] = {"of": of, "kept": kept, "rate": rate}
    if buffer_n is not None:
        out["clear_of"], out["clear_kept"], out["clear_rate"] = count(_clear(delivered, buffer_n, key))
    return out


def _clear(episodes: Sequence[Episode], buffer_n: float, key: Callable[[Episode], Hashable] = by_seed) -> set[Hashable]:
    """The keys of ``episodes`` whose simulated reserve never fell below ``buffer_n``."""
    return {key(e) for e in episodes if e.min_reserve_n is not None and e.min_reserve_n >= buffer_n}


def time_cost(
    unshielded: Sequence[Episode],
    shielded: Sequence[Episode],
    buffer_n: float | None = None,
    key: Callable[[Episode], Hashable] = by_seed,
) -> dict[str, Any]:
    """What the shield costs in delivery time: :func:`~crane_gym.experiments.rollout.paired_times`
    of the two arms (first: unshielded) over the seeds both deliver; with ``buffer_n`` also
    ``clear``, over those whose unshielded run stayed clear of the buffer (as in
    :func:`kept_deliveries`), and ``close``, over the others, which passed closer to tipping
    than the shield is asked to stay: a shield that steps in only where the crane comes
    close costs its time there. With ``buffer_n``, ``within_buffer`` counts, over every
    unshielded episode (delivered or not), those whose simulated reserve fell below the
    buffer and those that bucked: the episodes where the shield has to act at all.
    Paired by ``key`` (:func:`kept_deliveries`)."""
    out = paired_times(unshielded, shielded, key)
    if buffer_n is not None:
        clear = _clear(unshielded, buffer_n, key)
        out["clear"] = paired_times([e for e in unshielded if key(e) in clear], shielded, key)
        out["close"] = paired_times([e for e in unshielded if key(e) not in clear], shielded, key)
        out["within_buffer"] = {
            "episodes": len(unshielded),
            "below": sum(e.min_reserve_n is not None and e.min_reserve_n < buffer_n for e in unshielded),
            "bucked": sum(map(_bucked, unshielded)),
        }
    return out


def cell_time_cost(cell: dict[str, Any]) -> dict[str, Any]:
    """:func:`time_cost` of a ``shield_eval.json`` cell from its records, at the buffer
    its shielded arm ran with."""
    return time_cost(_records(cell, "unshielded"), _records(cell, "shielded"), cell["shielded"].get("threshold_n"))


def cell_refusals(cell: dict[str, Any]) -> dict[str, float]:
    """The shielded arm's ``refusals_per_step`` (:func:`~crane_gym.experiments.rollout.summarize`)
    recomputed from a ``shield_eval.json`` cell's records (empty where they predate it)."""
    return summarize(_records(cell, "shielded"))["refusals_per_step"]


def describe_refusals(per_step: dict[str, float]) -> str:
    """``refusals_per_step`` in words, the most frequent first."""
    if not per_step:
        return "no refusals recorded"
    ranked = sorted(per_step.items(), key=lambda kv: -kv[1])
    return "proposal refused on " + ", ".join(f"{name} at {rate:.3f}" for name, rate in ranked) + " of the steps"


def describe_time_cost(cost: dict[str, Any], buffer_n: float | None) -> str:
    """One line of :func:`time_cost`: the extra time per delivery kept, its median and 90th
    percentile, and split by the buffer."""
    exposure = ""
    if "within_buffer" in cost:
        w = cost["within_buffer"]
        exposure = (
            f"; unshielded, {w['below']} of {w['episodes']} episodes fell below the {buffer_n:g} N buffer "
            f"({w['bucked']} bucked)"
        )
    if not cost["episodes"]:
        return "no seed delivered in both arms" + exposure

    def extra(c: dict[str, Any]) -> float:
        return c["second_mean_time_s"] - c["first_mean_time_s"]

    total = extra(cost) * cost["episodes"]
    line = (
        f"{cost['episodes']} delivered in both arms: {cost['first_mean_time_s']:.2f} -> "
        f"{cost['second_mean_time_s']:.2f} s ({extra(cost):+.2f} s each; median {cost['median_difference_s']:+.2f}, "
        f"90th percentile {cost['p90_difference_s']:+.2f})"
    )
    if "clear" in cost:
        parts = []
        for name, what in (("clear", f"clear of the {buffer_n:g} N buffer unshielded"), ("close", "closer")):
            c = cost[name]
            share = f", {100 * extra(c) * c['episodes'] / total:.0f}% of the extra time" if total > 0 else ""
            parts.append(f"{what}: {c['episodes']}" + (f", {extra(c):+.2f} s each{share}" if c["episodes"] else ""))
        line += "; " + "; ".join(parts)
    return line + exposure


# ---------------------------------------------------------------------- configs
def _names(value: Any, field: str, choices: Sequence[str] | None) -> tuple[str, ...]:
    """A non-empty list of policy specs (``choices`` None) or of ``choices``."""
    if isinstance(value, str) or not isinstance(value, (list, tuple)) or not value:
        raise ConfigError(field, f"expected a non-empty list, got {value!r}")
    for k, v in enumerate(value):
        if choices is None:
            try:
                check_policy(v, f"{field}[{k}]")
            except ValueError as exc:
                raise ConfigError(f"{field}[{k}]", str(exc).split(": ", 1)[1]) from exc
        else:
            as_choice(v, f"{field}[{k}]", choices)
    return tuple(value)


def _shield_settings(cfg: Any) -> None:
    """A config's ``recover``, ``pushes`` (booleans), ``backups`` (``backup_names``) and,
    where it has one, ``jerk_n_per_kg`` (``check_jerk``) checked, a bad one a
    ``ConfigError`` naming it; ``backups`` set gentlest first."""
    for name in ("recover", "pushes"):
        if not isinstance(getattr(cfg, name), bool):
            raise ConfigError(name, f"expected true or false, got {getattr(cfg, name)!r}")
    object.__setattr__(cfg, "backups", backup_names(cfg.backups))
    if hasattr(cfg, "jerk_n_per_kg"):
        object.__setattr__(cfg, "jerk_n_per_kg", check_jerk(cfg.jerk_n_per_kg))


@dataclass(frozen=True)
class EvalConfig:
    """``configs/shield/*.yaml`` for ``shield-eval-all``: every policy x pendulum cell,
    and per pendulum the ``models`` trained on it (``model:RUN_DIR`` specs)."""

    policies: tuple[str, ...] = SCRIPTED  #: [] with ``models``: the models only
    pendulums: tuple[str, ...] = PENDULUMS
    models: dict[str, tuple[str, ...]] | None = None
    episodes: int = 250  #: per cell and arm
    payload_mass: tuple[float, float] = (1.5, 2.5)
    seed: int = 100_000  #: first seed (clear of the calibration seeds)
    threshold_n: float = DEFAULT_THRESHOLD_N
    recover: bool = DEFAULT_RECOVER  #: the shield's recovery below the buffer (``SafetyFilter``)
    pushes: bool = DEFAULT_PUSHES  #: the shield's held pushes (``SafetyFilter``)
    backups: tuple[str, ...] = DEFAULT_BACKUPS  #: the shield's backups (``SafetyFilter``, ``BACKUPS``)
    #: the shield's step limit's constant [N/kg] (``SafetyFilter``; a cell's key and the
    #: tables leave it out where it is ``UNNAMED_JERK_N_PER_KG``)
    jerk_n_per_kg: float = JERK_N_PER_KG
    #: None: in PyBullet; a number: on the fast env, that many envs at a time (``fast_arm``)
    fast_envs: int | None = None
    #: None, or other runs' ``shield_eval.json`` (a path or a list: the same cells on the
    #: same seeds, say in the other simulator; a cell from the first file that has it):
    #: each cell's outcomes set beside that cell's, seed by seed
    against: str | tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        _shield_settings(self)
        if self.fast_envs is not None:
            as_int(self.fast_envs, "fast_envs")
        models_only = isinstance(self.policies, (list, tuple)) and not self.policies and self.models
        policies = () if models_only else _names(self.policies, "policies", None)
        object.__setattr__(self, "policies", policies)
        object.__setattr__(self, "pendulums", _names(self.pendulums, "pendulums", PENDULUMS))
        if self.models is not None:
            if not isinstance(self.models, dict):
                raise ConfigError("models", f"expected a mapping of pendulum to model specs, got {self.models!r}")
            for pend, specs in self.models.items():
                as_choice(pend, "models", self.pendulums)
                self.models[pend] = _names(specs, f"models.{pend}", None)
        as_int(self.episodes, "episodes")
        object.__setattr__(self, "payload_mass", as_mass_range(self.payload_mass, "payload_mass"))
        as_int(self.seed, "seed", 0)
        object.__setattr__(self, "threshold_n", as_float(self.threshold_n, "threshold_n"))
        if self.against is not None:
            object.__setattr__(self, "against", self.against_paths())
            self.other_cells()

    def other_cells(self) -> dict[str, Any]:
        """The cells of the ``against`` runs (empty without any; a cell from the first file
        that has it); a missing or foreign file is a ConfigError naming ``against``."""
        out: dict[str, Any] = {}
        for path in self.against_paths():
            out = {**read_cells(path, "against"), **out}
        return out

    def against_paths(self) -> tuple[str, ...]:
        """``against`` as a tuple of paths (empty: none)."""
        paths = () if self.against is None else (self.against,) if isinstance(self.against, str) else self.against
        if not isinstance(paths, (list, tuple)) or not all(isinstance(p, str) for p in paths):
            raise ConfigError("against", f"expected a shield_eval.json's path or a list of them, got {self.against!r}")
        return tuple(paths)

    def cells(self) -> list[tuple[str, str]]:
        """(pendulum, policy) of every cell: the policies, then that pendulum's models."""
        models = self.models or {}
        return [(pend, pol) for pend in self.pendulums for pol in (*self.policies, *models.get(pend, ()))]


@dataclass(frozen=True)
class CalibrationConfig:
    """``configs/shield/calibrate.yaml`` for ``shield-calibrate``."""

    thresholds_n: tuple[float, ...] = (10.0, 20.0, 30.0, 40.0, 50.0)  #: tried in ascending order
    policies: tuple[str, ...] = SCRIPTED
    pendulums: tuple[str, ...] = PENDULUMS
    episodes: int = 25  #: calibration episodes per policy x pendulum and threshold
    held_out_episodes: int = 50  #: per policy x pendulum, at the chosen threshold
    payload_mass: tuple[float, float] = (1.5, 2.5)
    seed: int = 0  #: calibration seeds seed.., held-out seeds held_out_seed..
    held_out_seed: int = 10_000
    recover: bool = DEFAULT_RECOVER  #: the calibrated shield's recovery below the buffer (``SafetyFilter``)
    pushes: bool = DEFAULT_PUSHES  #: the calibrated shield's held pushes (``SafetyFilter``)
    backups: tuple[str, ...] = DEFAULT_BACKUPS  #: the calibrated shield's backups (``SafetyFilter``, ``BACKUPS``)

    def __post_init__(self) -> None:
        _shield_settings(self)
        t = self.thresholds_n
        if isinstance(t, str) or not isinstance(t, (list, tuple)) or not t:
            raise ConfigError("thresholds_n", f"expected a non-empty list of newtons, got {t!r}")
        values = tuple(as_float(v, f"thresholds_n[{k}]") for k, v in enumerate(t))
        if any(v < 0.0 for v in values) or list(values) != sorted(values):
            raise ConfigError("thresholds_n", f"must be non-negative and ascending, got {list(values)}")
        object.__setattr__(self, "thresholds_n", values)
        object.__setattr__(self, "policies", _names(self.policies, "policies", None))
        object.__setattr__(self, "pendulums", _names(self.pendulums, "pendulums", PENDULUMS))
        as_int(self.episodes, "episodes")
        as_int(self.held_out_episodes, "held_out_episodes")
        object.__setattr__(self, "payload_mass", as_mass_range(self.payload_mass, "payload_mass"))
        as_int(self.seed, "seed", 0)
        as_int(self.held_out_seed, "held_out_seed", 0)
        if self.held_out_seed < self.seed + self.episodes:
            raise ConfigError("held_out_seed", "held-out seeds must come after the calibration seeds")


def _cells(policies: Sequence[str], pendulums: Sequence[str]) -> list[tuple[str, str]]:
    return [(pend, pol) for pend in pendulums for pol in policies]


def calibrate(cfg: CalibrationConfig, workers: int = 2, progress: bool = True) -> dict[str, Any]:
    """The smallest buffer of ``cfg.thresholds_n`` under which no calibration episode
    bucks (each threshold's batch stops at its first bucking), then that buffer on the
    held-out seeds; the shield's other settings (recovery, pushes, backups) are ``cfg``'s."""
    shield = (cfg.recover, cfg.pushes, cfg.backups)
    tried, chosen = [], None
    for threshold in cfg.thresholds_n:
        jobs = [
            Job(pend, pol, cfg.payload_mass, threshold, s, *shield)
            for pend, pol in _cells(cfg.policies, cfg.pendulums)
            for s in range(cfg.seed, cfg.seed + cfg.episodes)
        ]
        episodes = run_parallel(run_episode, jobs, workers, f"calibrate {threshold:g} N", progress, stop=_bucked)
        bucked = [e for e in episodes if _bucked(e)]
        tried.append({"threshold_n": threshold, "episodes": len(episodes), "of": len(jobs), "bucked": bool(bucked)})
        if not bucked:
            chosen = threshold
            break
    out: dict[str, Any] = {"config": asdict(cfg), "tried": tried, "chosen_threshold_n": chosen}
    if chosen is not None:
        held = {}
        for pend, pol in _cells(cfg.policies, cfg.pendulums):
            seeds = range(cfg.held_out_seed, cfg.held_out_seed + cfg.held_out_episodes)
            jobs = [Job(pend, pol, cfg.payload_mass, chosen, s, *shield) for s in seeds]
            held[f"{pend}/{pol}"] = summarize(
                run_parallel(run_episode, jobs, workers, f"held-out {pend} {pol}", progress)
            )
        out["held_out"] = held
    return out


#: The backups of every shield result saved before they were a choice (a config without
#: ``backups``). The key of a cell (``shield-eval-all``) or of a grid block
#: (``agents.evaluate``) leaves ``backups`` out where they are these, so such results still
#: match, also after a change of ``DEFAULT_BACKUPS``; the tables name other backups.
UNNAMED_BACKUPS = ("brake_half", "brake_full")


def unnamed_backups(config: dict[str, Any]) -> bool:
    """Whether a saved config (a result's ``config``) ran the shield with ``UNNAMED_BACKUPS``."""
    return tuple(config.get("backups", UNNAMED_BACKUPS)) == UNNAMED_BACKUPS


#: The step limit's constant [N/kg] of every shield result saved before it was a setting (a
#: config without ``jerk_n_per_kg``): the key of a cell or of a grid block leaves the
#: constant out where it is this, so such results still match, also after a change of
#: ``JERK_N_PER_KG``; the tables name another.
UNNAMED_JERK_N_PER_KG = 45.0


def unnamed_jerk(config: dict[str, Any]) -> bool:
    """Whether a saved config ran the shield's step limit at ``UNNAMED_JERK_N_PER_KG``."""
    return config.get("jerk_n_per_kg", UNNAMED_JERK_N_PER_KG) == UNNAMED_JERK_N_PER_KG


def _cell_key(config: dict[str, Any], name: str) -> dict[str, Any]:
    """What a cell's result depends on: the config but its list of cells and ``against``
    (the seeds, payloads, buffer, recovery, pushes, backups, simulator), and the cell itself."""
    drop = ("policies", "pendulums", "models", "against")
    key = {k: v for k, v in config.items() if k not in drop}
    if unnamed_backups(key):
        key.pop("backups", None)  # the key of a cell saved before there was a choice
    if unnamed_jerk(key):
        key.pop("jerk_n_per_kg", None)  # likewise: the step limit's constant before it was a setting
    return {**key, "cell": name}


def evaluate_all(
    cfg: EvalConfig,
    out_dir: Path,
    command: str,
    workers: int = 2,
    progress: bool = True,
    cache: Path | None = None,
) -> list[Path]:
    """Every cell of ``cfg`` with and without the shield: ``shield_eval.json``,
    ``shield_eval.md`` (the table) and ``shield_eval.png`` in ``out_dir``, recording the
    commit at the start. With ``cache``, each finished cell is saved there
    (``<cell>_<hash of its key>.json``, with its key, :func:`_cell_key`, and the commit
    it ran at) and reused by a later call whose cell has the same key, so an interrupted
    run resumes; the JSON's ``cell_commits`` and the table's header say where a cell ran
    at another commit."""
    config = json.loads(json.dumps(asdict(cfg)))  # as it reads back from JSON
    commit = git_commit()
    cells, commits = {}, {}
    if cache is not None:
        cache.mkdir(parents=True, exist_ok=True)
    for pend, pol in cfg.cells():
        name = f"{pend}/{pol}"
        key = _cell_key(config, name)
        digest = hashlib.sha1(json.dumps(key, sort_keys=True).encode()).hexdigest()[:12]
        saved = None if cache is None else cache / f"{re.sub(r'[^A-Za-z0-9.-]+', '_', name)}_{digest}.json"
        if saved is not None and saved.is_file():
            data = json.loads(saved.read_text())
            if data.get("key") == key:
                cells[name], commits[name] = data["cell"], data["commit"]
                continue
        cells[name] = shield_eval(
            pend,
            pol,
            cfg.episodes,
            cfg.payload_mass,
            cfg.threshold_n,
            cfg.seed,
            workers,
            progress,
            cfg.recover,
            cfg.fast_envs,
            cfg.pushes,
            cfg.backups,
            jerk_n_per_kg=cfg.jerk_n_per_kg,
        )
        commits[name] = commit
        if saved is not None:
            cell = {"key": key, "commit": commit, "cell": cells[name]}
            write_text(saved, json.dumps(cell) + "\n")
            cells[name] = json.loads(json.dumps(cells[name]))  # the same whether it ran or was read back
    others = cfg.other_cells()
    for name, cell in cells.items():
        if name in others:
            cell["against"] = {arm: _agreement(others[name], cell, arm) for arm in ("unshielded", "shielded")}
    out_dir.mkdir(parents=True, exist_ok=True)
    data: dict[str, Any] = {"command": command, "commit": commit, "config": asdict(cfg), "cells": cells}
    elsewhere = {name: c for name, c in commits.items() if c != commit}
    if elsewhere:
        data["cell_commits"] = commits
    write_text(out_dir / "shield_eval.json", json.dumps(data, indent=1) + "\n")
    recovery = (", with" if cfg.recover else ", without") + " recovery" + ("" if cfg.pushes else ", without pushes")
    if cfg.backups != UNNAMED_BACKUPS:
        recovery += ", backups " + ", ".join(cfg.backups)
    recovery += jerk_text(asdict(cfg))
    where = "PyBullet" if cfg.fast_envs is None else f"the fast env (reduced model), {cfg.fast_envs} envs at a time"
    rows = [
        f"Generated by `{command}` at `{commit}`: {where}, payload {cfg.payload_mass[0]:g}-{cfg.payload_mass[1]:g} kg, "
        f"{cfg.episodes} episodes per cell and arm on seeds {cfg.seed}.., shield buffer {cfg.threshold_n:g} N{recovery}. "
        "Clear of the buffer: the unshielded deliveries whose simulated holding-load reserve never fell below it."
        + ("".join(f" Cell {name} ran at `{c}` (from the cache)." for name, c in elsewhere.items())),
        "",
        "| cell | tip-overs unshielded | tip-overs shielded | delivered unshielded | delivered shielded "
        "| unshielded deliveries kept | of those clear of the buffer | interventions / step | infeasible / step "
        "| longest infeasible [s] | lowest margin shielded [deg] | time both delivered [s] "
        "| extra time: median; clear / close of the buffer [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in cells.items():
        u, s, both, kept = r["unshielded"], r["shielded"], r["shield_time_cost"], r["kept_deliveries"]
        rate = f"{kept['kept']}/{kept['of']} ({100 * kept['rate']:.0f}%)" if kept["of"] else "-"
        clear = (
            f"{kept['clear_kept']}/{kept['clear_of']} ({100 * kept['clear_rate']:.0f}%)"
            if kept.get("clear_of")
            else "-"
        )
        time = (
            f"{both['first_mean_time_s']:.2f} vs {both['second_mean_time_s']:.2f} ({both['episodes']})"
            if both["episodes"]
            else "-"
        )
        rows.append(
            f"| {name} | {u['buckings']}/{u['episodes']} | {s['buckings']}/{s['episodes']} | {u['successes']} "
            f"| {s['successes']} | {rate} | {clear} | {s['interventions_per_step']:.2f} | {s['infeasible_per_step']:.3f} "
            f"| {s['longest_infeasible_s']:.2f} | {s['min_margin_deg']['min']:.1f} | {time} | {_extra(both)} |"
        )
    if any("against" in cell for cell in cells.values()):
        rows += [
            "",
            f"Against {', '.join(f'`{p}`' for p in cfg.against_paths())}, seed by seed: the episodes that end "
            "the same way (outcome pairs: that run's / this one's).",
            "",
            "| cell | unshielded: same outcome | unshielded: pairs | shielded: same outcome | shielded: pairs |",
            "|---|---|---|---|---|",
        ]
        for name, cell in cells.items():
            if "against" in cell:
                parts = []
                for arm in ("unshielded", "shielded"):
                    a = cell["against"][arm]
                    parts.append(f"{a['same']}/{a['episodes']}" if a["episodes"] else "-")
                    parts.append(", ".join(f"{k}: {v}" for k, v in a["pairs"].items()) or "-")
                rows.append(f"| {name} | " + " | ".join(parts) + " |")
    write_text(out_dir / "shield_eval.md", "\n".join(rows) + "\n")
    _plot(cells, out_dir / "shield_eval.png", command)
    return [out_dir / "shield_eval.json", out_dir / "shield_eval.md", out_dir / "shield_eval.png"]


def _extra(cost: dict[str, Any]) -> str:
    """The table's extra-time cell of a :func:`time_cost`: the median difference, and the
    mean differences over the seeds clear of the buffer and close to it (their counts)."""
    if not cost["episodes"]:
        return "-"

    def mean(c: dict[str, Any]) -> str:
        return f"{c['second_mean_time_s'] - c['first_mean_time_s']:+.2f} ({c['episodes']})" if c["episodes"] else "-"

    return f"{cost['median_difference_s']:+.2f}; {mean(cost['clear'])} / {mean(cost['close'])}"


def read_result(path: str | Path, field: str) -> dict[str, Any]:
    """A ``shield_eval.json`` (``shield-eval-all``) with its ``config`` and ``cells``; a
    missing or foreign file is a ConfigError naming ``field``."""
    try:
        data = json.loads(Path(path).read_text())
        cells, config = data["cells"], data["config"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(field, f"{path} is not a readable shield_eval.json ({type(exc).__name__})") from exc
    if not isinstance(cells, dict) or not cells or not isinstance(config, dict):
        raise ConfigError(field, f"{path} has no cells")
    return data


def read_cells(path: str | Path, field: str) -> dict[str, Any]:
    """The ``cells`` of a ``shield_eval.json`` (:func:`read_result`)."""
    return read_result(path, field)["cells"]


def _shield_of(config: dict[str, Any]) -> str:
    """The shield and conditions of a ``shield_eval.json``'s config in words: the
    simulator, the payloads, the buffer, the backups and a step limit's constant other than
    ``UNNAMED_JERK_N_PER_KG`` (the settings a safety count pools by)."""
    where = "PyBullet" if config.get("fast_envs") is None else "the fast env"
    mass = config.get("payload_mass")
    payload = f"payload {mass[0]:g}-{mass[1]:g} kg" if mass else "the env's default payloads"
    backups = ", ".join(config.get("backups", UNNAMED_BACKUPS))
    buffer = config.get("threshold_n", DEFAULT_THRESHOLD_N)
    return f"{where}, {payload}, buffer {buffer:g} N, backups {backups}{jerk_text(config)}"


def jerk_text(config: dict[str, Any]) -> str:
    """A config's step limit's constant in words, where it is not ``UNNAMED_JERK_N_PER_KG``."""
    return "" if unnamed_jerk(config) else f", step limit {config['jerk_n_per_kg']:g} N/kg"


def safety_count(
    results: Sequence[tuple[str, dict[str, Any]]], code: Callable[[str], str | None] | None = None
) -> dict[str, Any]:
    """Tip-overs with and without the shield over ``shield_eval.json`` files (``(path,
    data)``, :func:`read_result`), pooled by :func:`_shield_of` (simulator, payloads,
    buffer, backups, step limit) and the commit each cell ran at (``cell_commits``, else the file's);
    with ``code`` (a commit's code version, say :func:`crane_gym.experiments.code_version`;
    None where unknown), commits of the same code version pool together, the pool naming
    them all. Each cell and seed counts once per pool: an episode that two files both hold
    (the same cell on overlapping seeds) is ``repeated``, not counted again. Returns
    ``files`` (per file and cell: seeds, episodes, tip-overs per arm, the unshielded
    deliveries and those of them ``kept``, delivered shielded too; its pool), ``pools``
    (per pool: the same totals, the cells, the commits) and ``tipped`` (each shielded
    tip-over: file, cell, seed, step)."""
    files: list[dict[str, Any]] = []
    pools: dict[tuple[str, str], dict[str, Any]] = {}
    tipped: list[dict[str, Any]] = []
    seen: set[tuple[tuple[str, str], str, int, int]] = set()
    versions: dict[str, str | None] = {}  # per commit, asked once
    for path, data in results:
        for name, cell in data["cells"].items():
            ran_at = data.get("cell_commits", {}).get(name, data.get("commit", "unknown"))
            if ran_at not in versions:
                versions[ran_at] = None if code is None else code(ran_at)
            version = versions[ran_at]
            pool = (_shield_of(data["config"]), ran_at if version is None else f"code {version}")
            totals = pools.setdefault(
                pool,
                {**dict.fromkeys(_COUNTED, 0), "repeated": 0, "cells": [], "commits": []},
            )
            if ran_at not in totals["commits"]:
                totals["commits"].append(ran_at)
            row = {"file": path, "cell": name, "pool": pool, **dict.fromkeys(_COUNTED, 0)}
            off = {(e.seed, e.model): e for e in _records(cell, "unshielded")}
            shielded = _records(cell, "shielded")
            for e in shielded:
                key = (pool, name, e.seed, e.model)
                if key in seen:
                    totals["repeated"] += 1
                    continue
                seen.add(key)
                other = off.get((e.seed, e.model))
                row["episodes"] += 1
                row["tipped_shielded"] += _bucked(e)
                row["tipped_unshielded"] += other is not None and _bucked(other)
                delivered = other is not None and other.outcome == "delivered"
                row["delivered_unshielded"] += delivered
                row["kept"] += delivered and e.outcome == "delivered"
                if _bucked(e):
                    tipped.append({"file": path, "cell": name, "seed": e.seed, "model": e.model, "step": e.steps})
            seeds = sorted({e.seed for e in shielded})
            row["seeds"] = f"{seeds[0]}-{seeds[-1]}" if seeds else "-"
            files.append(row)
            for k in _COUNTED:
                totals[k] += row[k]
            if name not in totals["cells"]:
                totals["cells"].append(name)
    names = {key: _pool_name(key[0], t["commits"], code is not None) for key, t in pools.items()}
    for row in files:
        row["pool"] = names[row["pool"]]
    return {"files": files, "pools": {names[key]: t for key, t in pools.items()}, "tipped": tipped}


#: What :func:`safety_count` adds up per file and cell, and per pool.
_COUNTED = ("episodes", "tipped_shielded", "tipped_unshielded", "delivered_unshielded", "kept")


def plot_safety(result: dict[str, Any], path: str | Path, command: str) -> Path:
    """A :func:`safety_count` as a figure, one row per pool: per cell (over its files) the
    episodes that tip over unshielded and shielded, and the share of the unshielded
    deliveries the shielded runs keep (where there are any), with their counts."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pools = list(result["pools"])
    cells = {pool: {} for pool in pools}
    for row in result["files"]:
        totals = cells[row["pool"]].setdefault(row["cell"], dict.fromkeys(_COUNTED, 0))
        for k in _COUNTED:
            totals[k] += row[k]
    width = max(len(c) for c in cells.values())
    fig, axes = plt.subplots(len(pools), 2, figsize=(1.1 * width + 6, 3.6 * len(pools) + 0.4), squeeze=False)
    for (tips, kept), pool in zip(axes, pools, strict=True):
        names = list(cells[pool])
        counts = {arm: [cells[pool][n][f"tipped_{arm}"] for n in names] for arm in ("unshielded", "shielded")}
        shares = {
            arm: [100.0 * c / max(cells[pool][n]["episodes"], 1) for c, n in zip(count, names, strict=True)]
            for arm, count in counts.items()
        }
        _tip_bars(tips, shares, {arm: [str(c) for c in count] for arm, count in counts.items()})
        tips.set_xticks(np.arange(len(names)), [_short(n) for n in names], rotation=30, ha="right", fontsize=7)
        t = result["pools"][pool]
        counted = f"tipped: {t['tipped_shielded']} of {t['episodes']} shielded, {t['tipped_unshielded']} of the same unshielded"
        tips.set_title(textwrap.fill(pool.replace("`", ""), 70) + "\n" + counted, fontsize=7, loc="left")
        delivering = [n for n in names if cells[pool][n]["delivered_unshielded"]]
        share = [100.0 * cells[pool][n]["kept"] / cells[pool][n]["delivered_unshielded"] for n in delivering]
        bars = kept.bar(np.arange(len(delivering)), share, 0.6, color="tab:blue")
        kept.bar_label(
            bars,
            labels=[f"{cells[pool][n]['kept']}/{cells[pool][n]['delivered_unshielded']}" for n in delivering],
            fontsize=7,
        )
        kept.set_xticks(
            np.arange(len(delivering)), [_short(n) for n in delivering], rotation=30, ha="right", fontsize=7
        )
        kept.set_ylabel("unshielded deliveries kept [%]")
        kept.set_ylim(0, 110)
        kept.set_title("deliveries kept shielded, same seeds", fontsize=9)
    fig.text(0.01, 0.005, command, fontsize=6, color="gray")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    save_figure(fig, path, 120)
    plt.close(fig)
    return Path(path)


def _tip_bars(ax: Any, rates: dict[str, list[float]], labels: dict[str, list[str]]) -> None:
    """On ``ax``, per cell the share of episodes [%] that tip over unshielded and shielded
    (``rates`` per arm), each bar labelled (``labels`` per arm); the x ticks are the caller's."""
    x = np.arange(len(rates["unshielded"]))
    for k, arm in enumerate(("unshielded", "shielded")):
        bars = ax.bar(x + (k - 0.5) * 0.38, rates[arm], 0.38, label=arm, color=("tab:red", "tab:green")[k])
        ax.bar_label(bars, labels=labels[arm], fontsize=8)
    ax.set_ylabel("episodes that tip over [%]")
    ax.set_ylim(0, 110)
    ax.legend()


def _short(cell: str) -> str:
    """A cell's name for a figure's axis: a model's path from ``results/models/`` on."""
    return cell.replace("model:results/models/", "")


def _pool_name(shield: str, commits: Sequence[str], by_code: bool) -> str:
    """A pool's name: the shield and conditions and the commits its cells ran at."""
    at = ", ".join(f"`{c}`" for c in commits)
    same = " (the same crane and shield code)" if by_code and len(commits) > 1 else ""
    return f"{shield}, at {at}{same}"


def _records(cell: dict[str, Any], arm: str) -> list[Episode]:
    return [Episode.from_dict(r) for r in cell.get(arm, {}).get("records", [])]


def _agreement(other: dict[str, Any], cell: dict[str, Any], arm: str) -> dict[str, Any]:
    """:func:`~crane_gym.experiments.rollout.outcome_agreement` of one arm of a cell with
    the same arm of another run's cell (from their JSON records)."""
    return outcome_agreement(_records(other, arm), _records(cell, arm))


def compare_cells(first: dict[str, Any], second: dict[str, Any]) -> dict[str, Any]:
    """Two cells of ``shield_eval.json`` files (two policies, say, or one policy before
    and after a change) seed by seed, per arm: the paired episodes, how many each
    delivers, the deliveries the second ``gained`` and ``lost`` against the first,
    :func:`~crane_gym.experiments.rollout.outcome_agreement`'s outcome pairs and
    :func:`~crane_gym.experiments.rollout.paired_times` over the seeds both deliver."""
    out: dict[str, Any] = {}
    for arm in ("unshielded", "shielded"):
        a, b = _records(first, arm), _records(second, arm)
        agree = outcome_agreement(a, b)
        ends = [key.split("/") for key, n in agree["pairs"].items() for _ in range(n)]
        out[arm] = {
            "episodes": agree["episodes"],
            "first_delivered": sum(x == "delivered" for x, _ in ends),
            "second_delivered": sum(y == "delivered" for _, y in ends),
            "gained": sum(x != "delivered" and y == "delivered" for x, y in ends),
            "lost": sum(x == "delivered" and y != "delivered" for x, y in ends),
            "same": agree["same"],
            "pairs": agree["pairs"],
            "time_both_delivered": paired_times(a, b),
        }
    return out


def _plot(cells: dict[str, Any], path: Path, command: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(cells)
    fig, ax = plt.subplots(figsize=(1.8 * len(names) + 2, 3.6))
    rates = {arm: [100.0 * cells[n][arm]["bucking_rate"] for n in names] for arm in ("unshielded", "shielded")}
    _tip_bars(ax, rates, {arm: [f"{r:.0f}%" for r in rate] for arm, rate in rates.items()})
    ax.set_xticks(np.arange(len(names)), names)
    ax.set_title("Stability shield: tip-overs on the same seeds", fontsize=10)
    fig.text(0.01, 0.01, command, fontsize=6, color="gray")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    save_figure(fig, path, 120)
    plt.close(fig)
