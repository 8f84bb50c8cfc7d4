"""Shielded against unshielded on the same seeds (``crane-gym shield-eval``, ``shield-eval-all``)
and the choice of the shield's buffer (``crane-gym shield-calibrate``).

Every episode is one job (pendulum, policy, payload mass range, threshold or None for
unshielded, seed), so a batch runs in a process pool and the same seed gives the same
episode whatever the pool size.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, fields
from multiprocessing import Pool
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from crane_gym.configio import ConfigError, as_choice, as_float, as_int, as_mass_range, load_mapping, reject_unknown
from crane_gym.wrappers.shield import DEFAULT_THRESHOLD_N

ENV_IDS = {"single": "MobileBoomCrane-v0", "double": "MobileBoomCraneDoublePendulum-v0"}
SCRIPTED = ("random", "aggressive")


class Job(NamedTuple):
    pendulum: str
    policy: str
    payload_mass: tuple[float, float] | None
    threshold_n: float | None  #: None: unshielded
    seed: int


def run_episode(job: Job) -> dict[str, Any]:
    """One episode of ``job`` (:func:`play`)."""
    import gymnasium

    import crane_gym  # noqa: F401  (registers the ids in a fresh worker)
    from crane_gym.recording import load_policy
    from crane_gym.wrappers import StabilityShield

    kwargs = {} if job.payload_mass is None else {"payload_mass_range": tuple(job.payload_mass)}
    env = gymnasium.make(ENV_IDS[job.pendulum], **kwargs)
    if job.threshold_n is not None:
        env = StabilityShield(env, job.threshold_n)
    try:
        return play(env, load_policy(job.policy, env, job.seed), job.seed)
    finally:
        env.close()


def play(env: Any, act: Callable[[np.ndarray], Any], seed: int, frames: list | None = None) -> dict[str, Any]:
    """One episode from ``reset(seed=seed)``: how it ended, its length and return, the
    shield's activity (if shielded), the lowest margin; rendered frames appended to
    ``frames`` if given."""
    obs, info = env.reset(seed=seed)
    if frames is not None:
        frames.append(env.render())
    steps = interventions = infeasible = 0
    ret, lowest, done = 0.0, info["margin_deg"], False
    while not done:
        obs, reward, terminated, truncated, info = env.step(act(obs))
        if frames is not None:
            frames.append(env.render())
        steps += 1
        ret += float(reward)
        lowest = min(lowest, info["margin_deg"])
        if "shield" in info:
            interventions += info["shield"]["intervened"]
            infeasible += info["shield"]["infeasible"]
        done = terminated or truncated
    return {
        "seed": seed,
        "end": info.get("termination_reason", "time_limit"),
        "steps": steps,
        "time_s": steps * env.unwrapped.dt,
        "return": ret,
        "interventions": interventions,
        "infeasible": infeasible,
        "min_margin_deg": lowest,
        "payload_mass": info["payload_mass"],
    }


def run_jobs(
    jobs: Sequence[Any],
    workers: int,
    desc: str,
    progress: bool,
    stop_on_bucking: bool = False,
    episode: Callable[[Any], dict[str, Any]] = run_episode,
) -> list[dict[str, Any]]:
    """``episode(job)`` for each of ``jobs``, in order (``workers`` processes; 1: in this
    process; ``episode`` must be a module-level function). With ``stop_on_bucking`` the
    batch stops at the first bucking and returns what it has."""
    from tqdm import tqdm

    if workers < 1:
        raise ValueError(f"workers: must be at least 1, got {workers}")
    out: list[dict[str, Any]] = []
    with tqdm(total=len(jobs), desc=desc, unit="episode", disable=not progress, leave=False) as bar:
        pool = Pool(workers) if workers > 1 and len(jobs) > 1 else None
        try:
            results = pool.imap(episode, jobs) if pool else map(episode, jobs)
            for result in results:
                out.append(result)
                bar.update()
                if stop_on_bucking and result["end"] == "bucking":
                    break
        finally:
            if pool:
                pool.terminate()
                pool.join()
    return out


def summarize(episodes: Sequence[dict[str, Any]], shielded: bool) -> dict[str, Any]:
    """Counts and means of a batch (the issue's JSON keys first)."""
    times = [e["time_s"] for e in episodes if e["end"] == "delivered"]
    steps = sum(e["steps"] for e in episodes)
    out: dict[str, Any] = {
        "episodes": len(episodes),
        "tipovers": sum(e["end"] == "bucking" for e in episodes),
        "successes": len(times),
        "mean_time_s": float(np.mean(times)) if times else None,
        "min_margin_deg": float(min(e["min_margin_deg"] for e in episodes)) if episodes else None,
    }
    if shielded:
        out["interventions_per_step"] = sum(e["interventions"] for e in episodes) / max(steps, 1)
        out["infeasible_per_step"] = sum(e["infeasible"] for e in episodes) / max(steps, 1)
    return out


def delivered_pairs(
    first: Sequence[dict], second: Sequence[dict], key: Callable[[dict], Any] = lambda e: e["seed"]
) -> np.ndarray:
    """(n, 2) delivery times [s] of the episodes delivered in both lists, matched by ``key``
    (default: the seed; each of ``second`` meets the ``first`` episode with its key)."""
    done = {key(e): e["time_s"] for e in first if e["end"] == "delivered"}
    pairs = [(done[key(e)], e["time_s"]) for e in second if e["end"] == "delivered" and key(e) in done]
    return np.array(pairs, dtype=float).reshape(-1, 2)


def paired_times(unshielded: Sequence[dict], shielded: Sequence[dict]) -> dict[str, Any]:
    """Mean delivery time over the seeds delivered both with and without the shield."""
    pairs = delivered_pairs(unshielded, shielded)
    if not len(pairs):
        return {"episodes": 0, "unshielded_mean_time_s": None, "shielded_mean_time_s": None}
    a, b = pairs.T
    return {"episodes": len(pairs), "unshielded_mean_time_s": float(a.mean()), "shielded_mean_time_s": float(b.mean())}


def shield_eval(
    pendulum: str,
    policy: str,
    episodes: int,
    payload_mass: tuple[float, float] | None = None,
    threshold_n: float = DEFAULT_THRESHOLD_N,
    seed: int = 0,
    workers: int = 1,
    progress: bool = True,
) -> dict[str, Any]:
    """The same ``episodes`` seeds (from ``seed``) without and with the shield."""
    seeds = range(seed, seed + episodes)
    arms = {}
    for arm, threshold in (("unshielded", None), ("shielded", threshold_n)):
        jobs = [Job(pendulum, policy, payload_mass, threshold, s) for s in seeds]
        arms[arm] = run_jobs(jobs, workers, f"{arm} {pendulum} {policy}", progress)
    result = {arm: summarize(eps, arm == "shielded") for arm, eps in arms.items()}
    result["shielded"]["threshold_n"] = threshold_n
    result["delivered_both"] = paired_times(arms["unshielded"], arms["shielded"])
    return result


# ---------------------------------------------------------------------- configs
def _names(value: Any, field: str, choices: Iterable[str] | None) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, (list, tuple)) or not value:
        raise ConfigError(field, f"expected a non-empty list, got {value!r}")
    for k, v in enumerate(value):
        if choices is None:
            if not isinstance(v, str) or not (v in SCRIPTED or v.startswith("model:")):
                raise ConfigError(f"{field}[{k}]", f"expected random, aggressive or model:PATH, got {v!r}")
        else:
            as_choice(v, f"{field}[{k}]", choices)
    return tuple(value)


@dataclass(frozen=True)
class EvalConfig:
    """``configs/shield/*.yaml`` for ``shield-eval-all``: every policy x pendulum cell."""

    policies: tuple[str, ...] = SCRIPTED
    pendulums: tuple[str, ...] = ("single", "double")
    episodes: int = 250  #: per cell and arm
    payload_mass: tuple[float, float] = (1.5, 2.5)
    seed: int = 100_000  #: first seed (clear of the calibration seeds)
    threshold_n: float = DEFAULT_THRESHOLD_N

    def __post_init__(self) -> None:
        object.__setattr__(self, "policies", _names(self.policies, "policies", None))
        object.__setattr__(self, "pendulums", _names(self.pendulums, "pendulums", ENV_IDS))
        as_int(self.episodes, "episodes")
        object.__setattr__(self, "payload_mass", as_mass_range(self.payload_mass, "payload_mass"))
        as_int(self.seed, "seed", 0)
        object.__setattr__(self, "threshold_n", as_float(self.threshold_n, "threshold_n"))


@dataclass(frozen=True)
class CalibrationConfig:
    """``configs/shield/calibrate.yaml`` for ``shield-calibrate``."""

    thresholds_n: tuple[float, ...] = (10.0, 20.0, 30.0, 40.0, 50.0)  #: tried in ascending order
    policies: tuple[str, ...] = SCRIPTED
    pendulums: tuple[str, ...] = ("single", "double")
    episodes: int = 25  #: calibration episodes per policy x pendulum and threshold
    held_out_episodes: int = 50  #: per policy x pendulum, at the chosen threshold
    payload_mass: tuple[float, float] = (1.5, 2.5)
    seed: int = 0  #: calibration seeds seed.., held-out seeds held_out_seed..
    held_out_seed: int = 10_000

    def __post_init__(self) -> None:
        t = self.thresholds_n
        if isinstance(t, str) or not isinstance(t, (list, tuple)) or not t:
            raise ConfigError("thresholds_n", f"expected a non-empty list of newtons, got {t!r}")
        values = tuple(as_float(v, f"thresholds_n[{k}]") for k, v in enumerate(t))
        if any(v < 0.0 for v in values) or list(values) != sorted(values):
            raise ConfigError("thresholds_n", f"must be non-negative and ascending, got {list(values)}")
        object.__setattr__(self, "thresholds_n", values)
        object.__setattr__(self, "policies", _names(self.policies, "policies", None))
        object.__setattr__(self, "pendulums", _names(self.pendulums, "pendulums", ENV_IDS))
        as_int(self.episodes, "episodes")
        as_int(self.held_out_episodes, "held_out_episodes")
        object.__setattr__(self, "payload_mass", as_mass_range(self.payload_mass, "payload_mass"))
        as_int(self.seed, "seed", 0)
        as_int(self.held_out_seed, "held_out_seed", 0)
        if self.held_out_seed < self.seed + self.episodes:
            raise ConfigError("held_out_seed", "held-out seeds must come after the calibration seeds")


def load_config(cls: type, path: str | Path) -> Any:
    """A config dataclass from YAML (``yaml.safe_load``; unknown keys rejected)."""
    data = load_mapping(path)
    reject_unknown(data, [f.name for f in fields(cls)], "")
    return cls(**data)


def _cells(policies: Sequence[str], pendulums: Sequence[str]) -> list[tuple[str, str]]:
    return [(pend, pol) for pend in pendulums for pol in policies]


def calibrate(cfg: CalibrationConfig, workers: int = 2, progress: bool = True) -> dict[str, Any]:
    """The smallest buffer of ``cfg.thresholds_n`` under which no calibration episode
    bucks (each threshold's batch stops at its first bucking), then that buffer on the
    held-out seeds."""
    tried, chosen = [], None
    for threshold in cfg.thresholds_n:
        jobs = [
            Job(pend, pol, cfg.payload_mass, threshold, s)
            for pend, pol in _cells(cfg.policies, cfg.pendulums)
            for s in range(cfg.seed, cfg.seed + cfg.episodes)
        ]
        episodes = run_jobs(jobs, workers, f"calibrate {threshold:g} N", progress, stop_on_bucking=True)
        bucked = [e for e in episodes if e["end"] == "bucking"]
        tried.append({"threshold_n": threshold, "episodes": len(episodes), "of": len(jobs), "bucked": bool(bucked)})
        if not bucked:
            chosen = threshold
            break
    out: dict[str, Any] = {"config": asdict(cfg), "tried": tried, "chosen_threshold_n": chosen}
    if chosen is not None:
        held = {}
        for pend, pol in _cells(cfg.policies, cfg.pendulums):
            seeds = range(cfg.held_out_seed, cfg.held_out_seed + cfg.held_out_episodes)
            jobs = [Job(pend, pol, cfg.payload_mass, chosen, s) for s in seeds]
            held[f"{pend}/{pol}"] = summarize(run_jobs(jobs, workers, f"held-out {pend} {pol}", progress), True)
        out["held_out"] = held
    return out


def evaluate_all(cfg: EvalConfig, out_dir: Path, command: str, workers: int = 2, progress: bool = True) -> list[Path]:
    """Every cell of ``cfg`` with and without the shield: ``shield_eval.json``,
    ``shield_eval.md`` (the table) and ``shield_eval.png`` in ``out_dir``."""
    cells = {}
    for pend, pol in _cells(cfg.policies, cfg.pendulums):
        cells[f"{pend}/{pol}"] = shield_eval(
            pend, pol, cfg.episodes, cfg.payload_mass, cfg.threshold_n, cfg.seed, workers, progress
        )
    out_dir.mkdir(parents=True, exist_ok=True)
    data = {"command": command, "config": asdict(cfg), "cells": cells}
    (out_dir / "shield_eval.json").write_text(json.dumps(data, indent=1) + "\n")
    rows = [
        f"Generated by `{command}`: payload {cfg.payload_mass[0]:g}-{cfg.payload_mass[1]:g} kg, "
        f"{cfg.episodes} episodes per cell and arm on seeds {cfg.seed}.., shield buffer {cfg.threshold_n:g} N.",
        "",
        "| cell | tip-overs unshielded | tip-overs shielded | delivered unshielded | delivered shielded "
        "| interventions / step | infeasible / step | lowest margin shielded [deg] | time both delivered [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in cells.items():
        u, s, both = r["unshielded"], r["shielded"], r["delivered_both"]
        time = (
            f"{both['unshielded_mean_time_s']:.2f} vs {both['shielded_mean_time_s']:.2f} ({both['episodes']})"
            if both["episodes"]
            else "-"
        )
        rows.append(
            f"| {name} | {u['tipovers']}/{u['episodes']} | {s['tipovers']}/{s['episodes']} | {u['successes']} "
            f"| {s['successes']} | {s['interventions_per_step']:.2f} | {s['infeasible_per_step']:.2f} "
            f"| {s['min_margin_deg']:.1f} | {time} |"
        )
    (out_dir / "shield_eval.md").write_text("\n".join(rows) + "\n")
    _plot(cells, out_dir / "shield_eval.png", command)
    return [out_dir / "shield_eval.json", out_dir / "shield_eval.md", out_dir / "shield_eval.png"]


def _plot(cells: dict[str, Any], path: Path, command: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(cells)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(1.8 * len(names) + 2, 3.6))
    for k, arm in enumerate(("unshielded", "shielded")):
        rate = [100.0 * cells[n][arm]["tipovers"] / cells[n][arm]["episodes"] for n in names]
        bars = ax.bar(x + (k - 0.5) * 0.38, rate, 0.38, label=arm, color=("tab:red", "tab:green")[k])
        ax.bar_label(bars, fmt="%.0f%%", fontsize=8)
    ax.set_xticks(x, names)
    ax.set_ylabel("episodes that tip over [%]")
    ax.set_ylim(0, 110)
    ax.legend()
    ax.set_title("Stability shield: tip-overs on the same seeds", fontsize=10)
    fig.text(0.01, 0.01, command, fontsize=6, color="gray")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)
