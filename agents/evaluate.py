"""Evaluate trained agents and baselines with and without the stability shield.

One policy, one arm:

    python -m agents.evaluate --model results/models/ppo/seed0 --shield on --episodes 200 --seed 200000 --json
    python -m agents.evaluate --policy zvd --shield off --episodes 200 --seed 200000 --json

prints the summary of :func:`crane_gym.experiments.rollout.summarize` (``{"episodes": n,
"successes": n, "buckings": n, "mean_time_s": x, ...}``) with the per-episode ``records``. The
whole comparison (every agent and baseline, shield off and on, the same seeds, for each
pendulum and regime of the grid: payload masses, the simulated crane, start filter):

    python -m agents.evaluate --grid configs/eval/grid.yaml --out results [--only-pendulum single]
    python -m agents.evaluate --render results/evaluation.json --out results

writes ``evaluation.json``, ``evaluation.md`` and the figures (``agents.plots``;
``--render`` rewrites the tables and figures of a result without running it); each
finished block (pendulum and regime) is also saved in ``runs/eval_cache/<grid name>/``
and reused by the next call of the same grid (its config; ``block_commits`` in the JSON
says which commit ran each block), so an interrupted grid resumes and blocks run by
separate processes (``--only-pendulum``, ``--only-regime``) come together. A grid given
more ``episodes`` extends the blocks it finds with fewer (in the cache, or in an earlier
result: ``--extend results/evaluation.json``), playing only the seeds they lack. A grid
whose shield differs (its buffer or backups) from such a block's, all else the same,
plays only the shielded arm and takes the unshielded arm's episodes from that block: the
shield does not act on them.
``--model`` takes a run directory of ``agents.train`` (or its ``model.zip``), loaded as
``--policy model:DIR`` is everywhere (:mod:`crane_gym.experiments.policies`). Loading a
model unpickles it: only load models from sources you trust.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from agents.baselines import BASELINES
from crane_gym import configio
from crane_gym.configio import ConfigError, as_choice, as_float, as_int, as_mass_range, reject_unknown
from crane_gym.errors import UserError
from crane_gym.experiments import git_commit as commit
from crane_gym.experiments.policies import NAMES, model_path
from crane_gym.experiments.rollout import (
    Episode,
    by_model_and_seed,
    by_seed,
    paired_times,
    play,
    run_parallel,
    summarize,
)
from crane_gym.experiments.shield import jerk_text, kept_deliveries, time_cost, unnamed_backups, unnamed_jerk
from crane_gym.fileio import write_text
from crane_gym.params import PENDULUMS
from crane_gym.wrappers.shield import DEFAULT_BACKUPS, DEFAULT_THRESHOLD_N, JERK_N_PER_KG, backup_names, check_jerk

#: The named policies a grid's ``baselines`` or ``--policy`` may give.
POLICIES = NAMES
#: A grid's ``baselines`` when it names none.
DEFAULT_BASELINES = (*BASELINES, "random")


class EpisodeJob(NamedTuple):
    policy: str  #: a spec of ``crane_gym.experiments.policies`` ("model:DIR" for an agent)
    shield_n: float | None  #: the shield's buffer [N]; None: unshielded
    pendulum: str | None  #: None: the model's (or single)
    payload_mass: tuple[float, float] | None  #: None: the env's default range
    start_reserve_n: float  #: start poses keep this static holding-load reserve [N] (0: any)
    seed: int
    model: int = 0  #: which of the policy's models (the record's ``model``)
    crane: str | None = None  #: the simulated crane's YAML (None: the lab crane); planners plan for the lab crane
    backups: tuple[str, ...] = DEFAULT_BACKUPS  #: the shield's backups (``SafetyFilter``)
    jerk_n_per_kg: float = JERK_N_PER_KG  #: the shield's step limit's constant (``SafetyFilter``)


def build(job: EpisodeJob, render: bool = False) -> tuple[Any, Any]:
    """The env for ``job`` and a fresh policy for it (``crane_gym.experiments.policies.make``).
    With ``job.crane`` the env simulates that crane while the planners plan for the lab
    crane they were designed for (and the agents were trained on); the shield models
    the simulated crane."""
    from crane_gym.experiments.policies import make
    from crane_gym.params import CraneParams

    kwargs: dict[str, Any] = {"start_reserve_n": job.start_reserve_n}
    if job.payload_mass is not None:
        kwargs["payload_mass_range"] = tuple(job.payload_mass)
    if job.crane is not None:
        kwargs["crane"] = job.crane
    if render:
        kwargs.update(render_mode="rgb_array", width=320, height=240)
    plan = CraneParams() if job.crane is not None else None
    return make(
        job.policy,
        job.pendulum,
        job.shield_n,
        kwargs,
        job.seed,
        plan,
        backups=job.backups,
        jerk_n_per_kg=job.jerk_n_per_kg,
    )


def run_episode(job: EpisodeJob) -> Episode:
    """One episode of ``job`` (``crane_gym.experiments.rollout.play``)."""
    env, policy = build(job)
    try:
        return play(env, policy, job.seed, model=job.model)
    finally:
        env.close()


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
    model: int = 0,
    crane: str | None = None,
    backups: tuple[str, ...] = DEFAULT_BACKUPS,
    jerk_n_per_kg: float = JERK_N_PER_KG,
) -> list[Episode]:
    """Episodes of ``policy`` on seeds ``seed .. seed + episodes - 1`` (``crane``: the
    simulated crane's YAML; ``backups``, ``jerk_n_per_kg``: the shield's; see :class:`EpisodeJob`)."""
    jobs = [
        EpisodeJob(policy, shield_n, pendulum, payload_mass, start_reserve_n, s, model, crane, backups, jerk_n_per_kg)
        for s in range(seed, seed + episodes)
    ]
    arm = "shielded" if shield_n is not None else "unshielded"
    return run_parallel(run_episode, jobs, workers, f"{policy} {arm}", progress)


# ---------------------------------------------------------------------- the grid
@dataclass(frozen=True)
class Regime:
    """The conditions of a block of the grid: payload masses, the simulated crane, starts."""

    payload_mass: tuple[float, float] = (0.5, 2.5)  #: [kg]
    crane: str | None = None  #: the simulated crane's YAML (None: the lab crane, as trained and planned)
    start_reserve_n: float = 0.0  #: start poses keep this static holding-load reserve [N] (0: the env's default)

    def __post_init__(self) -> None:
        object.__setattr__(self, "payload_mass", as_mass_range(self.payload_mass, "payload_mass"))
        if self.crane is not None and (not isinstance(self.crane, str) or not Path(self.crane).is_file()):
            raise ConfigError("crane", f"expected the path of a crane YAML file, got {self.crane!r}")
        reserve = as_float(self.start_reserve_n, "start_reserve_n")
        if reserve < 0.0:
            raise ConfigError("start_reserve_n", f"must not be negative, got {reserve}")
        object.__setattr__(self, "start_reserve_n", reserve)


def describe_regime(regime: dict[str, Any]) -> str:
    """A regime of a grid result's config (``asdict(Regime)``) in words; no file is read,
    so a result renders where its crane YAML is absent."""
    lo, hi = regime["payload_mass"]
    text = f"payload {lo:g}-{hi:g} kg"
    text += f", crane `{regime['crane']}`" if regime.get("crane") else ", the lab crane"
    reserve = regime.get("start_reserve_n", 0.0)
    return text + (
        f", start poses with a static holding-load reserve >= {reserve:g} N"
        if reserve
        else ", the env's default starts"
    )


@dataclass(frozen=True)
class GridConfig:
    """``configs/eval/*.yaml``: every agent (one model per training seed) and baseline,
    shield off and on, on the same seeds, for each pendulum and regime. An agent's
    models are grouped by the pendulum each was trained on (its ``config.yaml``) and
    evaluated on that pendulum only."""

    agents: dict[str, tuple[str, ...]]  #: label -> run directories (training seeds; single and double)
    baselines: tuple[str, ...] = DEFAULT_BASELINES
    pendulums: tuple[str, ...] = ("single",)
    regimes: dict[str, Regime] = field(default_factory=lambda: {"nominal": Regime()})
    episodes: int = 200  #: per cell (per training seed for the agents)
    seed: int = 200_000  #: first evaluation seed, clear of training and shield seeds
    threshold_n: float = DEFAULT_THRESHOLD_N
    backups: tuple[str, ...] = DEFAULT_BACKUPS  #: the shield's backups (``SafetyFilter``, ``BACKUPS``)
    #: the shield's step limit's constant [N/kg] (``SafetyFilter``; a block's key and the
    #: tables leave it out where it is ``UNNAMED_JERK_N_PER_KG``, ``experiments.shield``)
    jerk_n_per_kg: float = JERK_N_PER_KG
    gifs: int = 0  #: seeds recorded as GIFs, shield off and on (first pendulum and regime)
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
        pends = self.pendulums
        if isinstance(pends, str) or not isinstance(pends, (list, tuple)) or not pends:
            raise ConfigError("pendulums", f"expected a non-empty list of {', '.join(PENDULUMS)}, got {pends!r}")
        for k, p in enumerate(pends):
            as_choice(p, f"pendulums[{k}]", PENDULUMS)
        object.__setattr__(self, "pendulums", tuple(dict.fromkeys(pends)))
        if not isinstance(self.regimes, dict) or not self.regimes:
            raise ConfigError("regimes", f"expected a mapping of name to regime, got {self.regimes!r}")
        regimes = {}
        for name, regime in self.regimes.items():
            if isinstance(regime, Regime):
                regimes[str(name)] = regime
                continue
            if not isinstance(regime, dict):
                raise ConfigError(f"regimes.{name}", f"expected a mapping, got {regime!r}")
            reject_unknown(regime, [f.name for f in fields(Regime)], f"regimes.{name}")
            try:
                regimes[str(name)] = Regime(**regime)
            except ConfigError as exc:
                raise ConfigError(f"regimes.{name}.{exc.field}", str(exc).split(": ", 1)[1]) from exc
        object.__setattr__(self, "regimes", regimes)
        as_int(self.episodes, "episodes")
        as_int(self.seed, "seed", 0)
        threshold = as_float(self.threshold_n, "threshold_n")
        if threshold <= 0.0:
            raise ConfigError("threshold_n", f"must be positive, got {threshold}")
        object.__setattr__(self, "threshold_n", threshold)
        object.__setattr__(self, "backups", backup_names(self.backups))
        object.__setattr__(self, "jerk_n_per_kg", check_jerk(self.jerk_n_per_kg))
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

    def blocks(self) -> list[tuple[str, str, str]]:
        """(key, pendulum, regime name) of every block of cells, pendulum-major."""
        return [(f"{p} / {r}", p, r) for p in self.pendulums for r in self.regimes]


def model_pendulum(run_dir: str) -> str:
    """The pendulum a model was trained on (its ``config.yaml``; a bare zip: single)."""
    from agents.config import load_train_config

    where = model_path(run_dir)
    return load_train_config(where / "config.yaml").pendulum if where.is_dir() else "single"


def load_grid(path: str | Path) -> GridConfig:
    """``configs/eval/*.yaml`` (:func:`crane_gym.configio.load`), every model directory checked."""
    cfg = configio.load(GridConfig, path)
    for label, dirs in cfg.agents.items():
        for d in dirs:
            try:
                model_path(d)
            except UserError as exc:
                raise ConfigError(f"agents.{label}", str(exc).split(": ", 1)[1]) from exc
    return cfg


def _spread(per_seed: list[dict[str, Any]], key: str) -> dict[str, float] | None:
    values = [s[key] for s in per_seed if s[key] is not None]
    if not values:
        return None
    return {"mean": float(np.mean(values)), "std": float(np.std(values)), "min": min(values), "max": max(values)}


def _block_key(config: Any, pendulum: str, regime: str, episodes: bool = True, shield: bool = True) -> Any:
    """What a block's cells depend on: the policies, the seeds, the shield's buffer,
    backups (left out where they are ``UNNAMED_BACKUPS``, as in a result saved before
    there was a choice) and step limit's constant (left out where it is ``UNNAMED_JERK_N_PER_KG``), its pendulum and its regime (not the other blocks, nor the GIFs); without
    ``episodes``, all but the number of seeds (a block that a longer grid extends); without
    ``shield``, all but the shield's settings (what its unshielded arms depend on)."""
    if not isinstance(config, dict) or regime not in config.get("regimes", {}):
        return None
    keep = ("agents", "baselines", "seed") + (("threshold_n",) if shield else ()) + (("episodes",) if episodes else ())
    key = {**{k: config.get(k) for k in keep}, "pendulum": pendulum, "regime": config["regimes"][regime]}
    if shield and not unnamed_backups(config):
        key["backups"] = list(config["backups"])
    if shield and not unnamed_jerk(config):
        key["jerk_n_per_kg"] = config["jerk_n_per_kg"]
    return key


class _Saved(NamedTuple):
    """A block run before: its cells, the grid config and the commit it ran at."""

    cells: dict[str, Any]
    config: dict[str, Any]
    commit: str


def _arm(per_model: list[list[Episode]], fresh: bool = True) -> dict[str, Any]:
    """One arm of a cell: the summary of all its episodes pooled, the summary of each
    model's (``per_seed``), their spread and the records. ``fresh=False``: some records
    came from before the shield reported its refusals, so ``refusals_per_step`` is None
    rather than a count of only the newer episodes."""
    pooled = [e for eps in per_model for e in eps]
    summaries = [summarize(eps) for eps in per_model]
    arm = {
        **summarize(pooled),
        "per_seed": summaries,
        "spread": {k: _spread(summaries, k) for k in ("success_rate", "bucking_rate", "mean_time_s")},
        "records": [e.as_dict(4) for e in pooled],
    }
    if not fresh:
        for summary in (arm, *summaries):
            summary["refusals_per_step"] = None
    return arm


def _seeds(first: int, n: int) -> str:
    return f"seeds {first}-{first + n - 1}"


def run_grid(
    cfg: GridConfig,
    workers: int = 2,
    progress: bool = True,
    cache: Path | None = None,
    pendulums: tuple[str, ...] | None = None,
    regimes: tuple[str, ...] | None = None,
    commits: dict[str, str] | None = None,
    extend: Sequence[dict[str, Any]] = (),
) -> dict[str, Any]:
    """Every block (pendulum and regime) and cell: for the agents, each training seed on
    the same evaluation seeds (summaries per seed, their spread, and all episodes
    pooled). Returns ``{block key: {label: cell}}``. With ``cache``, each finished block
    is saved there (``<pendulum>_<regime>.json``, with the grid config and the commit)
    and reused by a later call whose grid has the same policies, seeds, buffer and that
    block's regime (other blocks may differ): an interrupted grid resumes,
    and blocks run in separate processes come together; ``commits`` (if given) gets
    the commit each block was run at. ``pendulums`` and ``regimes`` run only those
    blocks (the others: from the cache, or left out).

    A saved block with fewer episodes (the same first seed), from the cache or from
    ``extend`` (earlier ``evaluation.json`` results), is extended: only the seeds it lacks
    are played, appended to its records, and ``commits`` names both commits with their
    seeds; where ``pendulums`` or ``regimes`` leave such a block out, it is returned as it
    is, with its fewer episodes (``commits``: "... only"). A saved block that differs only
    in the shield (buffer, backups, step limit) gives its unshielded arms: only the shielded arms are
    played (``commits``: "HERE (shield on; shield off: THEIRS)")."""
    pendulum_of_dir = {d: model_pendulum(d) for dirs in cfg.agents.values() for d in dirs}
    config = json.loads(json.dumps(asdict(cfg)))  # as it reads back from JSON
    here = commit()
    blocks: dict[str, Any] = {}
    for key, pendulum, name in cfg.blocks():
        saved_path = None if cache is None else cache / f"{pendulum}_{name}.json"
        candidates = []
        if saved_path is not None and saved_path.is_file():
            data = json.loads(saved_path.read_text())
            candidates.append(_Saved(data["cells"], data.get("config"), data.get("commit", "unknown")))
        for earlier in extend:
            if key in earlier.get("cells", {}):
                ran_at = earlier.get("block_commits", {}).get(key, earlier.get("commit", "unknown"))
                candidates.append(_Saved(earlier["cells"][key], earlier.get("config"), ran_at))
        same = [c for c in candidates if _block_key(c.config, pendulum, name) == _block_key(config, pendulum, name)]
        if same:
            blocks[key] = same[0].cells
            if commits is not None:
                commits[key] = same[0].commit
            continue
        shorter = [
            c
            for c in candidates
            if _block_key(c.config, pendulum, name, episodes=False) == _block_key(config, pendulum, name, False)
            and c.config["episodes"] < cfg.episodes
        ]
        before = max(shorter, key=lambda c: c.config["episodes"], default=None)
        done = 0 if before is None else before.config["episodes"]
        # another shield's block of the same policies and seeds: its unshielded arms
        off_key = _block_key(config, pendulum, name, shield=False)
        same_off = [c for c in candidates if _block_key(c.config, pendulum, name, shield=False) == off_key]
        unshielded = same_off[0] if same_off and before is None else None
        if (pendulums is not None and pendulum not in pendulums) or (regimes is not None and name not in regimes):
            if before is not None:  # not run here: the shorter block as it is
                blocks[key] = before.cells
                if commits is not None:
                    commits[key] = f"{before.commit} ({_seeds(cfg.seed, done)} only)"
            continue
        regime = cfg.regimes[name]
        policies: dict[str, tuple[str, ...]] = {
            **{
                label: tuple(f"model:{d}" for d in dirs if pendulum_of_dir[d] == pendulum)
                for label, dirs in cfg.agents.items()
            },
            **{b: (b,) for b in cfg.baselines},
        }
        cells: dict[str, Any] = {}
        for label, specs in policies.items():
            if not specs:  # no model of this agent for this pendulum
                continue
            cell: dict[str, Any] = {"policies": list(specs)}
            if unshielded is not None:
                cell["off"] = unshielded.cells[label]["off"]
            for arm, shield_n in (("off", None), ("on", cfg.threshold_n)):
                if arm in cell:
                    continue
                old = [] if before is None else before.cells[label][arm]["records"]
                per_model = [
                    [Episode.from_dict(r) for r in old if r.get("model", 0) == k]
                    + evaluate(
                        spec,
                        shield_n,
                        cfg.episodes - done,
                        cfg.seed + done,
                        pendulum,
                        regime.payload_mass,
                        regime.start_reserve_n,
                        workers,
                        progress,
                        model=k,
                        crane=regime.crane,
                        backups=cfg.backups,
                        jerk_n_per_kg=cfg.jerk_n_per_kg,
                    )
                    for k, spec in enumerate(specs)
                ]
                cell[arm] = _arm(per_model, fresh=all("refusals" in r for r in old))
            off, on = (records(cell[arm]) for arm in ("off", "on"))
            cell["shield_time_cost"] = paired_times(off, on, by_model_and_seed)
            cells[label] = cell
        blocks[key] = cells
        ran = (
            here
            if before is None
            else (
                f"{before.commit} ({_seeds(cfg.seed, done)}) + {here} ({_seeds(cfg.seed + done, cfg.episodes - done)})"
            )
        )
        if unshielded is not None:
            ran = f"{here} (shield on; shield off: {unshielded.commit})"
        if commits is not None:
            commits[key] = ran
        if saved_path is not None:
            saved_path.parent.mkdir(parents=True, exist_ok=True)
            write_text(saved_path, json.dumps({"config": config, "commit": ran, "cells": cells}) + "\n")
    return blocks


def records(summary: dict[str, Any]) -> list[Episode]:
    """The episodes of a cell's arm, from its JSON ``records``."""
    return [Episode.from_dict(r) for r in summary["records"]]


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


def _backups_text(cfg: dict[str, Any]) -> str:
    """A grid result's shield backups in words, where they are not ``UNNAMED_BACKUPS``."""
    return "" if unnamed_backups(cfg) else f", backups {', '.join(cfg['backups'])}"


def table(data: dict[str, Any], reference: str = "zv") -> str:
    """The Markdown tables of a grid result (``evaluation.md``), one section per block;
    delivery times are also compared with ``reference`` (unshielded) on the seeds both
    delivered."""
    cfg = data["config"]
    lines = [
        f"Generated by `{data['command']}` at commit `{data['commit']}`: evaluation seeds "
        f"{cfg['seed']}..{cfg['seed'] + cfg['episodes'] - 1} for every cell ({cfg['episodes']} episodes per policy "
        "and model; a PPO row pools one model per training seed, in brackets the range over the seeds), shield "
        f"buffer {cfg['threshold_n']:g} N{_backups_text(cfg)}{jerk_text(cfg)}.",
    ]
    others = {k: c for k, c in data.get("block_commits", {}).items() if c != data["commit"]}
    if others:
        lines[0] += (
            " Blocks run by earlier calls (the cache, or a result this one extends) ran at: "
            + ", ".join(f"{k} `{c}`" for k, c in others.items())
            + "."
        )
    for key, cells in data["cells"].items():
        pendulum, name = key.split(" / ")
        played = next(iter(cells.values()))["off"]["per_seed"][0]["episodes"]
        fewer = (
            f" (**{played} episodes per policy and model**, seeds {cfg['seed']}..{cfg['seed'] + played - 1}: "
            "a block of an earlier, shorter run, not extended)"
            if played != cfg["episodes"]
            else ""
        )
        lines += [
            "",
            f"## {pendulum} pendulum, {name}: {describe_regime(cfg['regimes'][name])}{fewer}",
            "",
            "| policy | shield | episodes | success | bucking | mean time [s] | median time [s] "
            f"| time vs {reference} off, same seeds [s] | return | lowest margin p5 / median [deg] "
            "| interventions / step |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        ref = records(cells[reference]["off"]) if reference in cells else None
        for label, cell in cells.items():
            for arm in ("off", "on"):
                s = cell[arm]
                m = s["min_margin_deg"]
                versus = "-"
                if ref is not None:
                    pair = paired_times(ref, records(s), by_seed)
                    if pair["episodes"]:
                        versus = (
                            f"{pair['second_mean_time_s']:.2f} vs {pair['first_mean_time_s']:.2f} ({pair['episodes']})"
                        )
                lines.append(
                    f"| {label} | {arm} | {s['episodes']} | {_with_spread(s, 'success_rate')} "
                    f"| {_with_spread(s, 'bucking_rate')} | {_sec(s['mean_time_s'])} | {_sec(s['median_time_s'])} "
                    f"| {versus} | {s['mean_return']:.2f} | {m['p5']:.1f} / {m['median']:.1f} "
                    f"| {s['interventions_per_step']:.2f} |"
                )
        buffer = cfg["threshold_n"]
        lines += [
            "",
            "What the shield keeps and costs (same seed and model): of the unshielded deliveries, those "
            f"delivered shielded too, also over those whose unshielded run stayed clear of the {buffer:g} N "
            "buffer (its simulated reserve never below it); the mean times over the episodes delivered both "
            "ways, and the extra time split the same way:",
            "",
            "| policy | unshielded deliveries kept | of those clear of the buffer | episodes delivered both "
            "| mean time off [s] | mean time on [s] | extra time: clear / closer [s] |",
            "|---|---|---|---|---|---|---|",
        ]
        for label, cell in cells.items():
            off, on = records(cell["off"]), records(cell["on"])
            kept = kept_deliveries(off, on, buffer, by_model_and_seed)
            c = time_cost(off, on, buffer, by_model_and_seed)
            lines.append(
                f"| {label} | {_kept(kept['kept'], kept['of'])} | {_kept(kept['clear_kept'], kept['clear_of'])} "
                f"| {c['episodes']} | {_sec(c['first_mean_time_s'])} | {_sec(c['second_mean_time_s'])} "
                f"| {_extra(c['clear'])} / {_extra(c['close'])} |"
            )
    return "\n".join(lines) + "\n"


def _kept(kept: int, of: int) -> str:
    return f"{kept} of {of} ({100 * kept / of:.0f}%)" if of else "-"


def _extra(pair: dict[str, Any]) -> str:
    """The mean extra time of :func:`paired_times`'s pairs, with their count."""
    if not pair["episodes"]:
        return "-"
    return f"{pair['second_mean_time_s'] - pair['first_mean_time_s']:+.2f} ({pair['episodes']})"


def gif_seeds(cfg: GridConfig, cells: dict[str, Any]) -> list[int]:
    """``cfg.gifs`` seeds for the GIFs: first those where the GIF policy (its first
    model) bucked without the shield, then the first evaluation seeds (``cells``: one
    block's)."""
    if cfg.gif_label is None or not cfg.gifs or cfg.gif_label not in cells:
        return []
    episodes = records(cells[cfg.gif_label]["off"])
    bucked = [e.seed for e in episodes if e.model == 0 and e.outcome == "bucking"]
    rest = [s for s in range(cfg.seed, cfg.seed + cfg.episodes) if s not in bucked]
    return (bucked + rest)[: cfg.gifs]


def record_gifs(cfg: GridConfig, seeds: list[int], out_dir: Path) -> list[Path]:
    """The GIF policy (``cfg.gif_label``), shield off and on, on each of ``seeds``, in
    the first block (pendulum and regime)."""
    from crane_gym.experiments.record import write_frames

    if not seeds or cfg.gif_label is None:
        return []
    spec = cfg.policy_spec(cfg.gif_label)
    _, pendulum, name = cfg.blocks()[0]
    regime = cfg.regimes[name]
    paths = []
    out_dir.mkdir(parents=True, exist_ok=True)
    for seed in seeds:
        for arm, shield_n in (("off", None), ("on", cfg.threshold_n)):
            job = EpisodeJob(
                spec,
                shield_n,
                pendulum,
                regime.payload_mass,
                regime.start_reserve_n,
                seed,
                crane=regime.crane,
                backups=cfg.backups,
                jerk_n_per_kg=cfg.jerk_n_per_kg,
            )
            env, policy = build(job, render=True)
            frames: list = []
            try:
                episode = play(env, policy, seed, frames)
                fps = env.metadata["render_fps"]
            finally:
                env.close()
            label = cfg.gif_label.lower().replace(" ", "_").replace("(", "").replace(")", "")
            path = out_dir / f"{label}_seed{seed}_shield_{arm}_{episode.outcome}.gif"
            write_frames(frames[::3], path, max(fps // 3, 1))  # 8 frames/s keeps the files small
            paths.append(path)
    return paths


def overview(data: dict[str, Any]) -> str:
    """One Markdown table of every block: per policy and shield arm, delivered, bucked
    and mean delivery time in each block (pendulum / regime)."""
    blocks = data["cells"]
    labels = list(dict.fromkeys(label for cells in blocks.values() for label in cells))
    lines = [
        "| policy | shield | " + " | ".join(blocks) + " |",
        "|---|---|" + "---|" * len(blocks),
    ]
    for label in labels:
        for arm in ("off", "on"):
            row = []
            for cells in blocks.values():
                s = cells.get(label, {}).get(arm)
                if s is None:
                    row.append("-")
                    continue
                time = "-" if s["mean_time_s"] is None else f"{s['mean_time_s']:.2f} s"
                row.append(f"{_pct(s['success_rate'])} / {s['buckings']} / {time}")
            lines.append(f"| {label} | {arm} | " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def write_grid(data: dict[str, Any], out_dir: Path, json_too: bool = True) -> list[Path]:
    """``evaluation.json`` (unless ``json_too`` is False: the tables and figures of an
    existing result), ``evaluation.md`` and the figures in ``out_dir``."""
    from agents import plots

    out_dir.mkdir(parents=True, exist_ok=True)
    if json_too:
        write_text(out_dir / "evaluation.json", json.dumps(data, indent=1) + "\n")
    head, rest = table(data).split("\n", 1)
    summary = "Each cell: delivered / bucked (episodes) / mean delivery time.\n\n" + overview(data)
    write_text(out_dir / "evaluation.md", f"{head}\n\n{summary}{rest}")
    figures = out_dir / "figures"
    figures.mkdir(exist_ok=True)
    written = [out_dir / "evaluation.json", out_dir / "evaluation.md"]
    written.append(plots.outcome_bars(data, figures / "outcomes.png"))
    written.append(plots.delivery_times(data, figures / "delivery_times.png"))
    written.append(plots.margin_histograms(data, figures / "min_margins.png"))
    runs = {label: [Path(d) for d in dirs] for label, dirs in data["config"]["agents"].items()}
    if runs:
        written.append(plots.learning_curves(runs, figures / "learning_curves.png", data["command"]))
    return written


# ---------------------------------------------------------------------- CLI
def read_result(path: Path, flag: str) -> dict[str, Any]:
    """An ``evaluation.json`` of ``--grid``, or a UserError naming ``flag``."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise UserError(f"{flag}: cannot read {path} as JSON ({exc})") from exc
    if not isinstance(data, dict) or not {"command", "commit", "config", "cells"} <= set(data):
        raise UserError(f"{flag}: {path} is not an evaluation.json of --grid")
    return data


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
    what.add_argument(
        "--render",
        type=Path,
        metavar="EVALUATION_JSON",
        help="rewrite the tables and figures of a grid result in --out",
    )
    parser.add_argument("--shield", type=_on_off, default=False, help="on or off (default off)")
    parser.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD_N, help="the shield's buffer [N]")
    parser.add_argument(
        "--backups",
        nargs="+",
        metavar="NAME",
        default=list(DEFAULT_BACKUPS),
        help=f"the shield's backups (default {' '.join(DEFAULT_BACKUPS)}; a --grid gives its own)",
    )
    parser.add_argument(
        "--jerk-n-per-kg",
        type=float,
        default=JERK_N_PER_KG,
        metavar="N_PER_KG",
        help=f"the shield's step limit's constant (default {JERK_N_PER_KG:g}; a --grid gives its own)",
    )
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=200_000, help="first evaluation seed")
    parser.add_argument("--pendulum", choices=PENDULUMS, help="default: the model's, else single")
    parser.add_argument("--payload-mass", type=float, nargs=2, metavar=("LO", "HI"), help="kg")
    parser.add_argument(
        "--start-reserve", type=float, default=0.0, help="start poses keep this static holding-load reserve [N]"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--json", action="store_true", help="print the summary and the per-episode records as one JSON line"
    )
    parser.add_argument("--out", type=Path, default=Path("results"), help="--grid output directory")
    parser.add_argument(
        "--cache",
        type=Path,
        help="--grid: save each finished block here and reuse saved blocks of the same grid (default: "
        "runs/eval_cache/<grid name>; 'none': no cache)",
    )
    parser.add_argument(
        "--only-pendulum",
        choices=PENDULUMS,
        action="append",
        help="--grid: run only this pendulum's blocks (repeatable); the rest come from the cache or are left out",
    )
    parser.add_argument(
        "--only-regime",
        action="append",
        metavar="NAME",
        help="--grid: run only this regime's blocks (repeatable), as --only-pendulum",
    )
    parser.add_argument(
        "--extend",
        type=Path,
        action="append",
        metavar="EVALUATION_JSON",
        help="--grid: an earlier result (repeatable): its blocks of the same grid are reused, those with fewer "
        "episodes from the same first seed extended (only the seeds they lack are played), and those of "
        "another shield give their unshielded arms",
    )
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    progress = not args.no_progress
    command = shlex.join(["python", "-m", "agents.evaluate", *(argv if argv is not None else sys.argv[1:])])
    try:
        if args.render is not None:
            data = read_result(args.render, "--render")
            for path in write_grid(data, args.out, json_too=False):
                print(f"wrote {path}", file=sys.stderr)
            print(overview(data))
            return 0
        if args.grid is not None:
            cfg = load_grid(args.grid)
            cache = args.cache or Path("runs") / "eval_cache" / args.grid.stem
            only = tuple(args.only_pendulum) if args.only_pendulum else None
            for name in args.only_regime or ():
                if name not in cfg.regimes:
                    raise UserError(f"--only-regime: expected one of {', '.join(cfg.regimes)}, got {name!r}")
            regimes = tuple(args.only_regime) if args.only_regime else None
            commits: dict[str, str] = {}
            cache_dir = None if str(cache) == "none" else cache
            extend = [read_result(path, "--extend") for path in args.extend or ()]
            cells = run_grid(cfg, args.workers, progress, cache_dir, only, regimes, commits, extend)
            missing = [key for key, _, _ in cfg.blocks() if key not in cells]
            if missing:
                print(
                    f"python -m agents.evaluate: not run (and not in the cache): {', '.join(missing)}", file=sys.stderr
                )
            if not cells:
                return 1
            data = {
                "command": command,
                "commit": commit(),
                "block_commits": commits,  # where blocks came from the cache: the commit each ran at
                "config": asdict(cfg),
                "missing": missing,
                "cells": cells,
            }
            gifs = record_gifs(cfg, gif_seeds(cfg, next(iter(cells.values()))), args.out / "gifs")
            for path in [*write_grid(data, args.out), *gifs]:
                print(f"wrote {path}", file=sys.stderr)
            print(table(data))
            return 0
        if args.episodes < 1:
            raise UserError(f"--episodes: expected at least 1, got {args.episodes}")
        if not (math.isfinite(args.threshold) and args.threshold > 0):
            raise UserError(f"--threshold: expected a positive number of newtons, got {args.threshold}")
        if args.payload_mass is not None and not 0 < args.payload_mass[0] <= args.payload_mass[1]:
            raise UserError(f"--payload-mass: need 0 < LO <= HI, got {args.payload_mass}")
        policy = f"model:{model_path(args.model, '--model')}" if args.model else args.policy
        mass = tuple(args.payload_mass) if args.payload_mass else None
        shield_n = args.threshold if args.shield else None
        backups = backup_names(args.backups, "--backups")
        jerk = check_jerk(args.jerk_n_per_kg, "--jerk-n-per-kg")
        if not (math.isfinite(args.start_reserve) and args.start_reserve >= 0):
            raise UserError(f"--start-reserve: expected a non-negative number of newtons, got {args.start_reserve}")
        episodes = evaluate(
            policy,
            shield_n,
            args.episodes,
            args.seed,
            args.pendulum,
            mass,
            args.start_reserve,
            args.workers,
            progress,
            backups=backups,
            jerk_n_per_kg=jerk,
        )
    except UserError as exc:
        parser.error(str(exc))
    summary = summarize(episodes)
    if args.json:
        print(json.dumps({**summary, "records": [e.as_dict(4) for e in episodes]}))
    else:
        print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
