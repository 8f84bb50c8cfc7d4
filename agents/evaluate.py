"""Evaluate trained agents and baselines with and without the stability shield.

One policy, one arm:

    python -m agents.evaluate --model results/models/ppo_residual_shield/seed0 --shield on --episodes 200 --seed 200000 --json
    python -m agents.evaluate --policy zv --shield off --episodes 200 --seed 200000 --json

prints ``{"episodes": n, "successes": n, "buckings": n, "mean_time_s": x, ...}``. The
whole comparison (every agent and baseline, shield off and on, the same seeds):

    python -m agents.evaluate --grid configs/eval/grid.yaml --out results

writes ``evaluation.json``, ``evaluation.md`` and the figures (``agents.plots``).
``--model`` takes a run directory of ``agents.train`` (or its ``model.zip``): the model,
its ``config.yaml`` (which residual baseline and pendulum it was trained on) and its
``vecnormalize.pkl``. Loading a model unpickles it: only load models from sources you
trust.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import pickle
import shlex
import sys
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from agents.baselines import BASELINES
from crane_gym.configio import ConfigError, as_choice, as_float, as_int, as_mass_range, load_mapping, reject_unknown
from crane_gym.experiments import git_commit as commit
from crane_gym.shield_eval import delivered_pairs, play, run_jobs
from crane_gym.wrappers.shield import DEFAULT_THRESHOLD_N

POLICIES = (*BASELINES, "random")


class EpisodeJob(NamedTuple):
    policy: str  #: a baseline name, "random", or "model:DIR"
    shield_n: float | None  #: the shield's buffer [N]; None: unshielded
    pendulum: str | None  #: None: the model's (or single)
    payload_mass: tuple[float, float] | None  #: None: the env's default range
    start_reserve_n: float  #: start poses keep this static holding-load reserve [N] (0: any)
    seed: int


# ---------------------------------------------------------------------- agents
def model_dir(path: str | Path) -> Path:
    """The run directory of a model given as the directory or its ``model.zip``."""
    path = Path(path)
    folder = path.parent if path.suffix == ".zip" else path
    if not (folder / "model.zip").is_file():
        raise ValueError(f"--model: no model.zip in {folder}")
    if not (folder / "config.yaml").is_file():
        raise ValueError(f"--model: no config.yaml (the training config) in {folder}")
    return folder


@functools.lru_cache(maxsize=8)
def load_agent(folder: str) -> tuple[Any, Any, Any]:
    """(PPO model, VecNormalize statistics or None, TrainConfig) of a run directory;
    cached per process. Unpickles: trust the source."""
    import torch
    from stable_baselines3 import PPO

    from agents.config import load_train_config

    torch.set_num_threads(1)
    path = Path(folder)
    cfg = load_train_config(path / "config.yaml")
    model = PPO.load(path / "model.zip", device="cpu")
    stats = None
    if (path / "vecnormalize.pkl").is_file():
        with (path / "vecnormalize.pkl").open("rb") as f:
            stats = pickle.load(f)  # a VecNormalize without its venv: normalize_obs only
    return model, stats, cfg


def build(job: EpisodeJob, render: bool = False) -> tuple[Any, Any]:
    """The env for ``job`` and a fresh policy for it (a callable obs -> action)."""
    from agents.baselines import make_baseline
    from agents.envs import make_env
    from crane_gym.recording import load_policy

    kwargs: dict[str, Any] = {"start_reserve_n": job.start_reserve_n}
    if job.payload_mass is not None:
        kwargs["payload_mass_range"] = tuple(job.payload_mass)
    if render:
        kwargs.update(render_mode="rgb_array", width=320, height=240)
    if job.policy.startswith("model:"):
        model, stats, cfg = load_agent(str(model_dir(job.policy.removeprefix("model:"))))
        pendulum = job.pendulum or cfg.pendulum
        if pendulum != cfg.pendulum:
            raise ValueError(f"--pendulum: the model was trained on the {cfg.pendulum} pendulum, not {pendulum}")
        env = make_env(
            pendulum,
            job.shield_n,
            cfg.residual_name,
            cfg.residual_scale,
            kwargs,
            cfg.residual_actions,
            cfg.residual_phase,
        )
        return env, _AgentPolicy(model, stats)
    env = make_env(job.pendulum or "single", job.shield_n, None, 1.0, kwargs)
    if job.policy == "random":
        return env, load_policy("random", env, job.seed)
    return env, make_baseline(job.policy, env)


class _AgentPolicy:
    def __init__(self, model: Any, stats: Any) -> None:
        self.model, self.stats = model, stats

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        if self.stats is not None:
            obs = self.stats.normalize_obs(obs)
        return self.model.predict(obs, deterministic=True)[0]


# ---------------------------------------------------------------------- episodes
def run_policy_episode(job: EpisodeJob) -> dict[str, Any]:
    """One episode of ``job`` (``crane_gym.shield_eval.play``)."""
    env, policy = build(job)
    try:
        return play(env, policy, job.seed)
    finally:
        env.close()


def summarize(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """The issue's keys first (episodes, successes, buckings, mean_time_s), then the rest."""
    n = len(episodes)
    times = [e["time_s"] for e in episodes if e["end"] == "delivered"]
    steps = max(sum(e["steps"] for e in episodes), 1)
    margins = np.array([e["min_margin_deg"] for e in episodes])
    buckings = sum(e["end"] == "bucking" for e in episodes)
    return {
        "episodes": n,
        "successes": len(times),
        "buckings": buckings,
        "mean_time_s": float(np.mean(times)) if times else None,
        "median_time_s": float(np.median(times)) if times else None,
        "success_rate": len(times) / n if n else None,
        "bucking_rate": buckings / n if n else None,
        "mean_return": float(np.mean([e["return"] for e in episodes])) if n else None,
        "min_margin_deg": {
            "min": float(margins.min()),
            "p5": float(np.percentile(margins, 5)),
            "median": float(np.median(margins)),
        }
        if n
        else None,
        "interventions_per_step": sum(e["interventions"] for e in episodes) / steps,
        "infeasible_per_step": sum(e["infeasible"] for e in episodes) / steps,
    }


def evaluate(
    policy: str,
    shield_n: float | None,
    episodes: int,
    seed: int,
    pendulum: str | None = None,
    payload_mass: tuple[float, float] | None = None,
    start_reserve_n: float = 0.0,
    workers: int = 2,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Episodes of ``policy`` on seeds ``seed .. seed + episodes - 1``."""
    jobs = [
        EpisodeJob(policy, shield_n, pendulum, payload_mass, start_reserve_n, s) for s in range(seed, seed + episodes)
    ]
    arm = "shielded" if shield_n is not None else "unshielded"
    return run_jobs(jobs, workers, f"{policy} {arm}", progress, episode=run_policy_episode)


# ---------------------------------------------------------------------- the grid
@dataclass(frozen=True)
class GridConfig:
    """``configs/eval/*.yaml``: every agent (one model per training seed) and baseline,
    shield off and on, on the same seeds."""

    agents: dict[str, tuple[str, ...]]  #: label -> run directories, one per training seed
    baselines: tuple[str, ...] = POLICIES
    pendulum: str = "single"
    payload_mass: tuple[float, float] = (0.5, 2.5)
    start_reserve_n: float = 0.0  #: start poses keep this static holding-load reserve [N]
    episodes: int = 200  #: per cell (per training seed for the agents)
    seed: int = 200_000  #: first evaluation seed, clear of training and shield seeds
    threshold_n: float = DEFAULT_THRESHOLD_N
    gifs: int = 0  #: seeds recorded as GIFs, shield off and on
    gif_policy: str = ""  #: a label of agents (its first model) or baselines; "": the first agent

    def __post_init__(self) -> None:
        if not isinstance(self.agents, dict):
            raise ConfigError("agents", f"expected a mapping of label to model directories, got {self.agents!r}")
        agents = {}
        for label, dirs in self.agents.items():
            if isinstance(dirs, str) or not isinstance(dirs, (list, tuple)) or not dirs:
                raise ConfigError(f"agents.{label}", f"expected a non-empty list of run directories, got {dirs!r}")
            agents[str(label)] = tuple(str(d) for d in dirs)
        object.__setattr__(self, "agents", agents)
        base = self.baselines
        if isinstance(base, str) or not isinstance(base, (list, tuple)):
            raise ConfigError("baselines", f"expected a list, got {base!r}")
        for k, b in enumerate(base):
            as_choice(b, f"baselines[{k}]", POLICIES)
        object.__setattr__(self, "baselines", tuple(base))
        as_choice(self.pendulum, "pendulum", ("single", "double"))
        object.__setattr__(self, "payload_mass", as_mass_range(self.payload_mass, "payload_mass"))
        reserve = as_float(self.start_reserve_n, "start_reserve_n")
        if reserve < 0.0:
            raise ConfigError("start_reserve_n", f"must not be negative, got {reserve}")
        object.__setattr__(self, "start_reserve_n", reserve)
        as_int(self.episodes, "episodes")
        as_int(self.seed, "seed", 0)
        threshold = as_float(self.threshold_n, "threshold_n")
        if threshold <= 0.0:
            raise ConfigError("threshold_n", f"must be positive, got {threshold}")
        object.__setattr__(self, "threshold_n", threshold)
        as_int(self.gifs, "gifs", 0)
        if self.gif_policy and self.gif_policy not in (*agents, *self.baselines):
            raise ConfigError("gif_policy", f"expected a label of agents or baselines, got {self.gif_policy!r}")

    @property
    def gif_label(self) -> str | None:
        """The policy the GIFs show (None: nothing to show)."""
        return self.gif_policy or next(iter(self.agents), None)

    def policy_spec(self, label: str) -> str:
        """The EpisodeJob policy of a label: the first model of an agent, or a baseline."""
        return f"model:{self.agents[label][0]}" if label in self.agents else label


def load_grid(path: str | Path) -> GridConfig:
    data = load_mapping(path)
    reject_unknown(data, [f.name for f in fields(GridConfig)], "")
    if "agents" not in data:
        raise ConfigError("agents", "missing (a mapping of label to model directories)")
    cfg = GridConfig(**data)
    for label, dirs in cfg.agents.items():
        for d in dirs:
            try:
                model_dir(d)
            except ValueError as exc:
                raise ConfigError(f"agents.{label}", str(exc).removeprefix("--model: ")) from exc
    return cfg


def _spread(per_seed: list[dict[str, Any]], key: str) -> dict[str, float] | None:
    values = [s[key] for s in per_seed if s[key] is not None]
    if not values:
        return None
    return {"mean": float(np.mean(values)), "std": float(np.std(values)), "min": min(values), "max": max(values)}


def paired_times(first: list[dict], second: list[dict], same_model: bool = True) -> dict[str, Any]:
    """Mean delivery times over the episodes delivered in both lists of records, paired by
    seed (and model, with ``same_model``; else each of ``second`` meets ``first``'s seed)."""
    pairs = delivered_pairs(first, second, (lambda e: (e["model"], e["seed"])) if same_model else (lambda e: e["seed"]))
    if not len(pairs):
        return {"episodes": 0, "first_mean_time_s": None, "second_mean_time_s": None}
    a, b = pairs.T
    return {"episodes": len(pairs), "first_mean_time_s": float(a.mean()), "second_mean_time_s": float(b.mean())}


def run_grid(cfg: GridConfig, workers: int = 2, progress: bool = True) -> dict[str, Any]:
    """Every cell: for the agents, each training seed on the same evaluation seeds
    (summaries per seed, their spread, and all episodes pooled)."""
    policies: dict[str, tuple[str, ...]] = {
        **{label: tuple(f"model:{d}" for d in dirs) for label, dirs in cfg.agents.items()},
        **{b: (b,) for b in cfg.baselines},
    }
    cells: dict[str, Any] = {}
    for label, specs in policies.items():
        cell: dict[str, Any] = {"policies": list(specs)}
        for arm, shield_n in (("off", None), ("on", cfg.threshold_n)):
            per_seed = [
                evaluate(
                    spec,
                    shield_n,
                    cfg.episodes,
                    cfg.seed,
                    cfg.pendulum,
                    cfg.payload_mass,
                    cfg.start_reserve_n,
                    workers,
                    progress,
                )
                for spec in specs
            ]
            pooled = [e for eps in per_seed for e in eps]
            summaries = [summarize(eps) for eps in per_seed]
            cell[arm] = {
                **summarize(pooled),
                "per_seed": summaries,
                "spread": {k: _spread(summaries, k) for k in ("success_rate", "bucking_rate", "mean_time_s")},
                "records": [
                    {"model": k, **{key: _round(v) for key, v in e.items()}}
                    for k, eps in enumerate(per_seed)
                    for e in eps
                ],
            }
        cell["shield_time_cost"] = paired_times(cell["off"]["records"], cell["on"]["records"])
        cells[label] = cell
    return cells


def _round(value: Any) -> Any:
    return round(value, 4) if isinstance(value, float) else value


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}%"


def _sec(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def _with_spread(summary: dict[str, Any], key: str) -> str:
    text = _pct(summary[key])
    sp = summary["spread"][key]
    if len(summary["per_seed"]) > 1 and sp:
        text += f" ({100 * sp['min']:.0f}-{100 * sp['max']:.0f}%)"
    return text


def table(data: dict[str, Any], reference: str = "zv") -> str:
    """The Markdown tables of a grid result (``evaluation.md``); delivery times are also
    compared with ``reference`` (unshielded) on the seeds both delivered."""
    cfg, cells = data["config"], data["cells"]
    lines = [
        f"Generated by `{data['command']}` at commit `{data['commit']}`: {cfg['pendulum']} pendulum, payload "
        f"{cfg['payload_mass'][0]:g}-{cfg['payload_mass'][1]:g} kg, start poses with a static holding-load reserve "
        f">= {cfg['start_reserve_n']:g} N, evaluation seeds {cfg['seed']}..{cfg['seed'] + cfg['episodes'] - 1} "
        f"for every cell ({cfg['episodes']} episodes per policy and model; a PPO row pools one model per training "
        f"seed, in brackets the range over the seeds), shield buffer {cfg['threshold_n']:g} N.",
        "",
        "| policy | shield | episodes | success | bucking | mean time [s] | median time [s] "
        f"| time vs {reference} off, same seeds [s] | return | lowest margin p5 / median [deg] | interventions / step |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    ref = cells[reference]["off"]["records"] if reference in cells else None
    for label, cell in cells.items():
        for arm in ("off", "on"):
            s = cell[arm]
            m = s["min_margin_deg"]
            versus = "-"
            if ref is not None:
                pair = paired_times(ref, s["records"], same_model=False)
                if pair["episodes"]:
                    versus = f"{pair['second_mean_time_s']:.2f} vs {pair['first_mean_time_s']:.2f} ({pair['episodes']})"
            lines.append(
                f"| {label} | {arm} | {s['episodes']} | {_with_spread(s, 'success_rate')} "
                f"| {_with_spread(s, 'bucking_rate')} | {_sec(s['mean_time_s'])} | {_sec(s['median_time_s'])} "
                f"| {versus} | {s['mean_return']:.2f} | {m['p5']:.1f} / {m['median']:.1f} "
                f"| {s['interventions_per_step']:.2f} |"
            )
    lines += [
        "",
        "What the shield costs in time, over the episodes delivered both without and with it (same seed and model):",
        "",
        "| policy | episodes delivered both | mean time off [s] | mean time on [s] |",
        "|---|---|---|---|",
    ]
    for label, cell in cells.items():
        c = cell["shield_time_cost"]
        lines.append(
            f"| {label} | {c['episodes']} | {_sec(c['first_mean_time_s'])} | {_sec(c['second_mean_time_s'])} |"
        )
    return "\n".join(lines) + "\n"


def gif_seeds(cfg: GridConfig, cells: dict[str, Any]) -> list[int]:
    """``cfg.gifs`` seeds for the GIFs: first those where the GIF policy (its first
    model) bucked without the shield, then the first evaluation seeds."""
    if cfg.gif_label is None or not cfg.gifs:
        return []
    episodes = cells[cfg.gif_label]["off"]["records"]
    bucked = [e["seed"] for e in episodes if e["model"] == 0 and e["end"] == "bucking"]
    rest = [s for s in range(cfg.seed, cfg.seed + cfg.episodes) if s not in bucked]
    return (bucked + rest)[: cfg.gifs]


def record_gifs(cfg: GridConfig, seeds: list[int], out_dir: Path) -> list[Path]:
    """The GIF policy (``cfg.gif_label``), shield off and on, on each of ``seeds``."""
    from crane_gym.recording import write_frames

    if not seeds or cfg.gif_label is None:
        return []
    spec = cfg.policy_spec(cfg.gif_label)
    paths = []
    out_dir.mkdir(parents=True, exist_ok=True)
    for seed in seeds:
        for arm, shield_n in (("off", None), ("on", cfg.threshold_n)):
            job = EpisodeJob(spec, shield_n, cfg.pendulum, cfg.payload_mass, cfg.start_reserve_n, seed)
            env, policy = build(job, render=True)
            frames: list = []
            try:
                episode = play(env, policy, seed, frames)
                fps = env.metadata["render_fps"]
            finally:
                env.close()
            name = cfg.gif_label.lower().replace(" ", "_")
            path = out_dir / f"{name}_seed{seed}_shield_{arm}_{episode['end']}.gif"
            write_frames(frames[::3], path, max(fps // 3, 1))  # 8 frames/s keeps the files small
            paths.append(path)
    return paths


def write_grid(cfg: GridConfig, data: dict[str, Any], out_dir: Path) -> list[Path]:
    """``evaluation.json``, ``evaluation.md`` and the figures in ``out_dir``."""
    from agents import plots

    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "evaluation.json").write_text(json.dumps(data, indent=1) + "\n")
    (out_dir / "evaluation.md").write_text(table(data))
    figures = out_dir / "figures"
    figures.mkdir(exist_ok=True)
    written = [out_dir / "evaluation.json", out_dir / "evaluation.md"]
    written.append(plots.outcome_bars(data, figures / "outcomes.png"))
    written.append(plots.margin_histograms(data, figures / "min_margins.png"))
    runs = {label: [Path(d) for d in dirs] for label, dirs in cfg.agents.items()}
    written.append(plots.learning_curves(runs, figures / "learning_curves.png", data["command"]))
    return written


# ---------------------------------------------------------------------- CLI
def _on_off(value: str) -> bool:
    if value not in ("on", "off"):
        raise argparse.ArgumentTypeError(f"expected on or off, got {value!r}")
    return value == "on"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.evaluate", description=__doc__.split("\n\n")[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--model", help="a run directory of agents.train (or its model.zip)")
    what.add_argument("--policy", choices=POLICIES, help="a baseline instead of a model")
    what.add_argument("--grid", type=Path, help="a YAML grid (configs/eval/): every cell, written to --out")
    parser.add_argument("--shield", type=_on_off, default=False, help="on or off (default off)")
    parser.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD_N, help="the shield's buffer [N]")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=200_000, help="first evaluation seed")
    parser.add_argument("--pendulum", choices=("single", "double"), help="default: the model's, else single")
    parser.add_argument("--payload-mass", type=float, nargs=2, metavar=("LO", "HI"), help="kg")
    parser.add_argument(
        "--start-reserve", type=float, default=0.0, help="start poses keep this static holding-load reserve [N]"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    parser.add_argument("--out", type=Path, default=Path("results"), help="--grid output directory")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    progress = not args.no_progress
    command = shlex.join(["python", "-m", "agents.evaluate", *(argv if argv is not None else sys.argv[1:])])
    try:
        if args.grid is not None:
            cfg = load_grid(args.grid)
            cells = run_grid(cfg, args.workers, progress)
            data = {"command": command, "commit": commit(), "config": asdict(cfg), "cells": cells}
            gifs = record_gifs(cfg, gif_seeds(cfg, cells), args.out / "gifs")
            for path in [*write_grid(cfg, data, args.out), *gifs]:
                print(f"wrote {path}", file=sys.stderr)
            print(table(data))
            return 0
        if args.episodes < 1:
            raise ValueError(f"--episodes: expected at least 1, got {args.episodes}")
        if not (math.isfinite(args.threshold) and args.threshold > 0):
            raise ValueError(f"--threshold: expected a positive number of newtons, got {args.threshold}")
        if args.payload_mass is not None and not 0 < args.payload_mass[0] <= args.payload_mass[1]:
            raise ValueError(f"--payload-mass: need 0 < LO <= HI, got {args.payload_mass}")
        policy = f"model:{model_dir(args.model)}" if args.model else args.policy
        mass = tuple(args.payload_mass) if args.payload_mass else None
        shield_n = args.threshold if args.shield else None
        if not (math.isfinite(args.start_reserve) and args.start_reserve >= 0):
            raise ValueError(f"--start-reserve: expected a non-negative number of newtons, got {args.start_reserve}")
        episodes = evaluate(
            policy, shield_n, args.episodes, args.seed, args.pendulum, mass, args.start_reserve, args.workers, progress
        )
    except ValueError as exc:
        parser.error(str(exc))
    summary = summarize(episodes)
    print(json.dumps(summary) if args.json else json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
