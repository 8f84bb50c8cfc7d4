"""The fast env against PyBullet on the same actions (``crane-gym agree``, ``agree-all``).

Each episode is played in ``MobileBoomCrane-v0`` (or its double twin) by the policy, from
``reset(seed=...)``; its start (payload mass, luff, slew, heading, target) and its action
sequence are recorded, and the PyBullet episode runs on ``BUCKING_WINDOW_S`` past a
bucking so the other model has the actions to buck on too. Then every recorded sequence
of a pendulum is replayed at once in one :class:`MobileBoomCraneFastVecEnv` (one env per
episode, ``reset(options=...)`` with the recorded starts, no autoreset). Compared over
the steps before either model bucks: the payload's horizontal position, the swing angles
(each segment's phi, theta), the least holding-load reserve over the support edges
(PyBullet: from its simulated wheel forces, the load of the wheels off each edge; fast:
from its own wheel loads). Bucking agrees when both buck within ``BUCKING_WINDOW_S`` of
each other, or neither does; where they do not, ``near_miss_reserve_n`` is the least
reserve (at the control steps, within that window of the bucking) of the model that
did not buck then: how near it came.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from crane_gym.configio import ConfigError, as_choice, as_int, as_mass_range, reject_unknown
from crane_gym.dynamics import far_wheel_reserves
from crane_gym.errors import UserError
from crane_gym.experiments import git_commit
from crane_gym.experiments.policies import NAMES
from crane_gym.experiments.rollout import run_parallel
from crane_gym.fileio import write_text
from crane_gym.params import PENDULUMS

#: Policies the agreement can play: the named ones of the registry (not models: a model's
#: env wraps the crane env in its training wrappers, whose actions the replay lacks).
POLICIES = NAMES
#: Two buckings this close [s] agree; PyBullet runs on this long past its bucking.
BUCKING_WINDOW_S = 0.5


class AgreeJob(NamedTuple):
    policy: str
    pendulum: str
    payload_mass: tuple[float, float] | None  #: None: the env's default range
    seed: int


def _swing(state: Any, double: bool) -> list[float]:
    return [state.phi, state.theta, state.phi2, state.theta2] if double else [state.phi, state.theta]


def play_pybullet(job: AgreeJob) -> dict[str, Any]:
    """One PyBullet episode of ``job``: its start, actions and per-step series (the
    state after reset first), and the step of its first bucking (None: none)."""
    import gymnasium

    import crane_gym
    from crane_gym.experiments.policies import scripted

    kwargs = {} if job.payload_mass is None else {"payload_mass_range": tuple(job.payload_mass)}
    env = gymnasium.make(crane_gym.env_id(job.pendulum), **kwargs)
    try:
        base = env.unwrapped
        double = base.params.is_double
        act = scripted(job.policy, env, job.seed)
        obs, info = env.reset(seed=job.seed)
        s = base.crane_state()
        start = {
            "payload_mass": info["payload_mass"],
            "alpha": s.alpha,
            "beta": s.beta,
            "heading": s.psi,
            "target": [float(x) for x in info["target"]],
        }
        window = round(BUCKING_WINDOW_S / base.dt)
        actions, xy, swing, reserve = [], [s.payload_position[:2]], [_swing(s, double)], [_least_reserve(s)]
        bucked_at, end, steps = None, "time_limit", 0
        while True:
            a = np.asarray(act(obs), dtype=np.float32)
            obs, _, terminated, truncated, info = base.step(a) if bucked_at is not None else env.step(a)
            steps += 1
            s = base.crane_state()
            actions.append(a.tolist())
            xy.append(s.payload_position[:2])
            swing.append(_swing(s, double))
            reserve.append(_least_reserve(s))
            if bucked_at is None and terminated and info.get("termination_reason") == "bucking":
                bucked_at, end = steps, "bucking"
            elif bucked_at is None and (terminated or truncated):
                end = info.get("termination_reason", "time_limit")
                break
            if bucked_at is not None and steps >= bucked_at + window:
                break
        return {
            "seed": job.seed,
            "dt": base.dt,
            "policy": job.policy,
            "pendulum": job.pendulum,
            "start": start,
            "actions": actions,
            "end": end,
            "bucked_step": bucked_at,
            "payload_xy": np.array(xy).tolist(),
            "swing": swing,
            "reserve_n": reserve,
        }
    finally:
        env.close()


def _least_reserve(state: Any) -> float:
    """Least load [N] on the wheels off a support edge, from the simulated wheel forces."""
    return float(far_wheel_reserves(np.array(state.wheel_forces)[:, None]).min())


def replay_fast(episodes: Sequence[dict[str, Any]], pendulum: str, tyre_springs: bool = True) -> list[dict[str, Any]]:
    """Replay the recorded episodes (one pendulum) in one fast vector env: per episode
    the same series as :func:`play_pybullet` and the step of its first bucking."""
    from crane_gym.envs.fast import MobileBoomCraneFastVecEnv

    n = len(episodes)
    env = MobileBoomCraneFastVecEnv(
        num_envs=n, max_episode_steps=None, autoreset=False, pendulum=pendulum, tyre_springs=tyre_springs
    )
    keys = ("payload_mass", "alpha", "beta", "heading", "target")
    options = {k: np.array([e["start"][k] for e in episodes]) for k in keys}
    env.reset(seed=0, options=options)
    lengths = np.array([len(e["actions"]) for e in episodes])
    actions = np.zeros((int(lengths.max()), n, 4))
    for k, e in enumerate(episodes):
        actions[: lengths[k], k] = e["actions"]
    series = [_fast_sample(env)]
    bucked = np.full(n, -1)
    for t, a in enumerate(actions, start=1):
        _, _, terminated, _, info = env.step(a)
        first = (bucked < 0) & terminated & (info["termination_reason"] == "bucking") & (t <= lengths)
        bucked[first] = t
        series.append(_fast_sample(env))
    out = []
    for k in range(n):
        steps = lengths[k] + 1
        out.append(
            {
                "payload_xy": [s[0][k].tolist() for s in series[:steps]],
                "swing": [s[1][k].tolist() for s in series[:steps]],
                "reserve_n": [float(s[2][k]) for s in series[:steps]],
                "bucked_step": int(bucked[k]) if bucked[k] >= 0 else None,
            }
        )
    return out


def _fast_sample(env: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r = env.crane.readout()
    angles = r.swing[:2] if not env.params.is_double else (*r.swing[:2], *r.swing[4:6])
    return np.stack(r.payload_position[:2], axis=1), np.stack(angles, axis=1), r.loads.reserves.min(axis=0)


def compare(pybullet: dict[str, Any], fast: dict[str, Any]) -> dict[str, Any]:
    """Per-episode errors over the steps before either bucks, and the bucking verdict."""
    dt = pybullet["dt"]
    marks = [b for b in (pybullet["bucked_step"], fast["bucked_step"]) if b is not None]
    upto = min(marks) if marks else len(pybullet["payload_xy"])  # samples 0..upto-1: both upright
    xy_p, xy_f = np.array(pybullet["payload_xy"][:upto]), np.array(fast["payload_xy"][:upto])
    sw_p, sw_f = np.array(pybullet["swing"][:upto]), np.array(fast["swing"][:upto])
    res_p, res_f = np.array(pybullet["reserve_n"][:upto]), np.array(fast["reserve_n"][:upto])
    bp, bf = pybullet["bucked_step"], fast["bucked_step"]
    agree = (bp is None and bf is None) or (
        bp is not None and bf is not None and abs(bp - bf) * dt <= BUCKING_WINDOW_S + 1e-9
    )
    near_miss = None
    if not agree:  # how close the model that did not buck (in time) came: its least reserve near the bucking
        first, other = (bp, fast) if bf is None or (bp is not None and bp < bf) else (bf, pybullet)
        window = round(BUCKING_WINDOW_S / dt)
        near = other["reserve_n"][max(first - window, 0) : first + window + 1]
        near_miss = float(min(near)) if near else None
    return {
        "seed": pybullet["seed"],
        "end": pybullet["end"],
        "samples": upto,
        "bucked_pybullet_s": None if bp is None else bp * dt,
        "bucked_fast_s": None if bf is None else bf * dt,
        "bucking_agrees": bool(agree),
        "payload_sq_err_sum": float(np.sum((xy_p - xy_f) ** 2)),
        "swing_sq_err_sum": float(np.sum((sw_p - sw_f) ** 2)),
        "swing_values": int(sw_p.size),
        "reserve_sq_err_sum": float(np.sum((res_p - res_f) ** 2)),
        "reserve_at_rest_error_n": float(res_f[0] - res_p[0]),
        "near_miss_reserve_n": near_miss,
    }


def summarize(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Pooled RMS errors and bucking counts of a batch of compared episodes."""
    samples = sum(r["samples"] for r in records)
    misses = [r["near_miss_reserve_n"] for r in records if r["near_miss_reserve_n"] is not None]
    return {
        "episodes": len(records),
        "payload_position_rmse_m": math.sqrt(sum(r["payload_sq_err_sum"] for r in records) / max(samples, 1)),
        "swing_rmse_rad": math.sqrt(
            sum(r["swing_sq_err_sum"] for r in records) / max(sum(r["swing_values"] for r in records), 1)
        ),
        "reserve_rmse_n": math.sqrt(sum(r["reserve_sq_err_sum"] for r in records) / max(samples, 1)),
        "reserve_at_rest_max_abs_error_n": max((abs(r["reserve_at_rest_error_n"]) for r in records), default=None),
        "bucking_agreement": sum(r["bucking_agrees"] for r in records) / max(len(records), 1),
        "bucked_pybullet": sum(r["bucked_pybullet_s"] is not None for r in records),
        "bucked_fast": sum(r["bucked_fast_s"] is not None for r in records),
        "bucked_fast_only": sum(r["bucked_pybullet_s"] is None and r["bucked_fast_s"] is not None for r in records),
        "bucked_pybullet_only": sum(r["bucked_fast_s"] is None and r["bucked_pybullet_s"] is not None for r in records),
        "near_miss_reserve_n_max": max(misses) if misses else None,
        "near_miss_reserve_n_median": float(np.median(misses)) if misses else None,
    }


@dataclass(frozen=True)
class AgreeCell:
    """One cell: ``episodes`` seeds from ``seed`` of a policy, pendulum and payload range."""

    policy: str
    pendulum: str
    episodes: int
    payload_mass: tuple[float, float] | None = None
    seed: int = 0


def agree(
    policy: str,
    episodes: int,
    seed: int = 0,
    pendulum: str = "single",
    payload_mass: tuple[float, float] | None = None,
    workers: int = 1,
    tyre_springs: bool = True,
    progress: bool = True,
) -> dict[str, Any]:
    """``episodes`` seeds from ``seed`` in both models: :func:`summarize` of them, with
    the per-episode ``records``."""
    from crane_gym.envs.common import value_range

    as_choice(policy, "--policy", POLICIES)
    as_choice(pendulum, "--pendulum", PENDULUMS)
    if episodes < 1 or workers < 1:
        raise UserError(f"--episodes and --workers: must be at least 1, got {episodes}, {workers}")
    if payload_mass is not None:
        payload_mass = value_range(payload_mass, "--payload-mass", 1e-3)
    played = play_all(AgreeCell(policy, pendulum, episodes, payload_mass, seed), workers, progress)
    records = [compare(p, f) for p, f in zip(played, replay_fast(played, pendulum, tyre_springs), strict=True)]
    out = summarize(records)
    out.update(policy=policy, pendulum=pendulum, payload_mass=payload_mass, seed=seed, tyre_springs=tyre_springs)
    out["records"] = records
    return out


def play_all(cell: AgreeCell, workers: int, progress: bool) -> list[dict[str, Any]]:
    """:func:`play_pybullet` for every seed of ``cell`` (``workers`` processes)."""

    seeds = range(cell.seed, cell.seed + cell.episodes)
    jobs = [AgreeJob(cell.policy, cell.pendulum, cell.payload_mass, s) for s in seeds]
    return run_parallel(play_pybullet, jobs, workers, f"{cell.pendulum} {cell.policy} (PyBullet)", progress)


def _series(e: dict[str, Any]) -> dict[str, Any]:
    return {k: e[k] for k in ("payload_xy", "swing", "reserve_n", "bucked_step")}


# ---------------------------------------------------------------------- agree-all
@dataclass(frozen=True)
class AgreeConfig:
    """``configs/fast/agree.yaml``: the cells of ``agree-all``; ``tyre_springs`` lists
    the wheel-load models to compare (True: the default springs; False: quasi-static)."""

    cells: tuple[AgreeCell, ...]
    tyre_springs: tuple[bool, ...] = (True, False)
    overlays: int = 3  #: episodes per cell whose series are kept for the overlay figure

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "") -> AgreeConfig:
        """From a YAML mapping (``crane_gym.configio.load(AgreeConfig, path)``)."""
        reject_unknown(data, ("cells", "tyre_springs", "overlays"), where)
        raw = data.get("cells")
        if not isinstance(raw, list) or not raw:
            raise ConfigError("cells", f"expected a non-empty list, got {raw!r}")
        cells = []
        for k, c in enumerate(raw):
            where = f"cells[{k}]"
            if not isinstance(c, dict):
                raise ConfigError(where, f"expected a mapping, got {c!r}")
            reject_unknown(c, ("policy", "pendulum", "episodes", "payload_mass", "seed"), where)
            mass = c.get("payload_mass")
            cells.append(
                AgreeCell(
                    as_choice(c.get("policy"), f"{where}.policy", POLICIES),
                    as_choice(c.get("pendulum", "single"), f"{where}.pendulum", PENDULUMS),
                    as_int(c.get("episodes"), f"{where}.episodes"),
                    None if mass is None else as_mass_range(mass, f"{where}.payload_mass"),
                    as_int(c.get("seed", 0), f"{where}.seed", 0),
                )
            )
        springs = data.get("tyre_springs", [True, False])
        if not isinstance(springs, list) or not springs or not all(isinstance(s, bool) for s in springs):
            raise ConfigError("tyre_springs", f"expected a list of true/false, got {springs!r}")
        return cls(tuple(cells), tuple(springs), as_int(data.get("overlays", 3), "overlays", 0))


def agree_all(cfg: AgreeConfig, out_dir: Path, command: str, workers: int = 2, progress: bool = True) -> list[Path]:
    """Every cell with each wheel-load model: ``agreement.json``, ``agreement.md``,
    ``overlays.png`` and ``bucking.png`` in ``out_dir``."""
    results, series = [], {}
    for cell in cfg.cells:
        played = play_all(cell, workers, progress)
        dt = played[0]["dt"]
        for springs in cfg.tyre_springs:
            replayed = replay_fast(played, cell.pendulum, springs)
            records = [compare(p, f) for p, f in zip(played, replayed, strict=True)]
            results.append({**asdict(cell), "tyre_springs": springs, **summarize(records), "records": records})
            if springs == cfg.tyre_springs[0] and cfg.overlays:
                series[f"{cell.pendulum}/{cell.policy}"] = [
                    {"seed": p["seed"], "pybullet": _series(p), "fast": _series(f)}
                    for p, f in zip(played[: cfg.overlays], replayed[: cfg.overlays], strict=True)
                ]
    out_dir.mkdir(parents=True, exist_ok=True)
    data = {"command": command, "commit": git_commit(), "dt": dt, "cells": results}
    write_text(out_dir / "agreement.json", json.dumps(data, indent=1) + "\n")
    write_text(out_dir / "agreement.md", table(data) + "\n")
    from crane_gym.plotting import plot_agreement_bucking, plot_agreement_overlays

    plot_agreement_overlays(series, dt, out_dir / "overlays.png", command)
    plot_agreement_bucking(results, out_dir / "bucking.png", command)
    return [out_dir / "agreement.json", out_dir / "agreement.md", out_dir / "overlays.png", out_dir / "bucking.png"]


def table(data: dict[str, Any]) -> str:
    """The agreement table (markdown)."""
    rows = [
        f"Generated by `{data['command']}` at commit {data['commit']}.",
        "",
        "| pendulum | policy | payload [kg] | wheel loads | episodes | payload position RMS [m] | swing RMS [rad] "
        "| reserve RMS [N] | reserve at rest, max error [N] | bucked PyBullet / fast | bucking agreement "
        "| disagreements: other model's least reserve, median / max [N] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in data["cells"]:
        mass = (
            "default (0.5-2.5)" if c["payload_mass"] is None else f"{c['payload_mass'][0]:g}-{c['payload_mass'][1]:g}"
        )
        rows.append(
            f"| {c['pendulum']} | {c['policy']} | {mass} | {'springs' if c['tyre_springs'] else 'quasi-static'} "
            f"| {c['episodes']} | {c['payload_position_rmse_m']:.4f} | {c['swing_rmse_rad']:.4f} "
            f"| {c['reserve_rmse_n']:.2f} | {c['reserve_at_rest_max_abs_error_n']:.2f} "
            f"| {c['bucked_pybullet']} / {c['bucked_fast']} | {c['bucking_agreement']:.3f} | {_near(c)} |"
        )
    return "\n".join(rows)


def _near(cell: dict[str, Any]) -> str:
    if cell["near_miss_reserve_n_max"] is None:
        return "-"
    return f"{cell['near_miss_reserve_n_median']:.1f} / {cell['near_miss_reserve_n_max']:.1f}"
