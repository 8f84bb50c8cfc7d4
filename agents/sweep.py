"""Training sweeps on Ray Tune: seeds x config variants, one ``agents.train`` run each.

    python -m agents.sweep --config configs/sweep/NAME.yaml [--address ADDR] [--out DIR]

The sweep config (:class:`SweepConfig`) names a training config (``base``), the seeds,
changes made in every trial (``set``) and a grid of changes (dotted keys of the training
config, e.g. ``ppo.learning_rate: [3e-4, 1e-4]``); every combination of a variant and a seed is one
trial. Each trial runs :func:`agents.train.train` into its own run directory,
``OUT/<variant>/seed<N>`` (the same files as ``python -m agents.train``, playable as
``--policy model:DIR``), and reports its last training window's delivery and bucking
rates to Tune. ``sweep.json`` in ``OUT`` lists every trial: its changes, run directory,
timesteps, wall time and rates. Ray runs locally by default (``num_cpus`` of the
config); ``--address`` joins a running cluster (``ray start --head`` on one machine,
``ray start --address HEAD:6379`` on the others; every node needs the project installed
as here, and the run directories must lie on storage every node sees). Requires the ``sweep`` extra (``pip install -e ".[sweep]"``).
"""

from __future__ import annotations

import argparse
import copy
import itertools
import json
import shlex
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.config import TrainConfig, load_train_config
from crane_gym import configio
from crane_gym.configio import ConfigError, as_int
from crane_gym.errors import UserError
from crane_gym.experiments import git_commit
from crane_gym.fileio import write_text

#: Training episodes (the last ones of a run) over which a trial's rates are reported.
REPORT_WINDOW = 200


@dataclass(frozen=True)
class SweepConfig:
    """``configs/sweep/*.yaml``: a training config, seeds, and a grid of changes."""

    base: str  #: the training config (``configs/train/*.yaml``), relative to the working directory
    seeds: tuple[int, ...] = (0,)
    grid: dict[str, tuple[Any, ...]] = field(default_factory=dict)  #: dotted training-config key -> values
    set: dict[str, Any] = field(default_factory=dict)  #: dotted key -> value, changed in every trial
    timesteps: int | None = None  #: overrides the base config's total_timesteps (None: keep)
    cpus_per_trial: float = 1.0  #: Ray resources of one trial
    num_cpus: int | None = None  #: local Ray's CPUs (None: the machine's); ignored with --address
    out: str = ""  #: run directories under here ("": runs/sweep/<config name>)

    def __post_init__(self) -> None:
        if not isinstance(self.base, str) or not self.base:
            raise ConfigError("base", f"expected the path of a training config, got {self.base!r}")
        seeds = self.seeds
        if isinstance(seeds, (str, bytes)) or not isinstance(seeds, (list, tuple)) or not seeds:
            raise ConfigError("seeds", f"expected a non-empty list of seeds, got {seeds!r}")
        object.__setattr__(self, "seeds", tuple(as_int(s, f"seeds[{k}]", 0) for k, s in enumerate(seeds)))
        if len(set(self.seeds)) != len(self.seeds):
            raise ConfigError("seeds", f"expected distinct seeds, got {list(self.seeds)}")
        if not isinstance(self.grid, dict):
            raise ConfigError("grid", f"expected a mapping of config key to a list of values, got {self.grid!r}")
        grid = {}
        for key, values in self.grid.items():
            if not isinstance(values, (list, tuple)) or not values:
                raise ConfigError(f"grid.{key}", f"expected a non-empty list of values, got {values!r}")
            grid[str(key)] = tuple(values)
        object.__setattr__(self, "grid", grid)
        if not isinstance(self.set, dict):
            raise ConfigError("set", f"expected a mapping of config key to value, got {self.set!r}")
        if self.timesteps is not None:
            as_int(self.timesteps, "timesteps")
        cpus = configio.as_float(self.cpus_per_trial, "cpus_per_trial")
        if cpus <= 0.0:
            raise ConfigError("cpus_per_trial", f"must be positive, got {cpus}")
        object.__setattr__(self, "cpus_per_trial", cpus)
        if self.num_cpus is not None:
            as_int(self.num_cpus, "num_cpus")
        if not isinstance(self.out, str):
            raise ConfigError("out", f"expected a directory path, got {self.out!r}")

    def variants(self) -> list[dict[str, Any]]:
        """Every combination of the grid's values (one empty variant for an empty grid)."""
        keys = list(self.grid)
        return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*self.grid.values())]


def variant_name(changes: dict[str, Any]) -> str:
    """A directory name for a variant: ``key=value`` pairs joined by commas ("base": none)."""
    if not changes:
        return "base"
    return ",".join(f"{k.split('.')[-1]}={v}" for k, v in changes.items()).replace("/", "_").replace(" ", "")


def apply_changes(cfg: TrainConfig, changes: dict[str, Any], where: str = "grid") -> TrainConfig:
    """``cfg`` with the dotted-key ``changes`` (``ppo.learning_rate``, ``reward_weights.swing``,
    ``seed``...) applied and validated; an unknown key fails naming it."""
    data = cfg.as_dict()
    for key, value in changes.items():
        parts = key.split(".")
        node = data
        for k, part in enumerate(parts):
            last = k == len(parts) - 1
            if not isinstance(node, dict) or (part not in node and not (last and parts[0] == "reward_weights")):
                raise ConfigError(f"{where}.{key}", "not a key of the training config (agents.config.TrainConfig)")
            if last:
                node[part] = copy.deepcopy(value)
            else:
                node = node[part]
    try:
        return TrainConfig(**data)
    except ConfigError as exc:
        raise ConfigError(f"{where}.{exc.field}", str(exc).split(": ", 1)[1]) from exc


def load_sweep(path: str | Path) -> tuple[SweepConfig, list[tuple[str, int, TrainConfig, dict[str, Any]]]]:
    """The sweep config and its trials (variant name, seed, training config, changes),
    every variant validated against the base training config before anything runs."""
    cfg = configio.load(SweepConfig, path)
    base = apply_changes(load_train_config(cfg.base), cfg.set, "set")
    if cfg.timesteps is not None:
        base = base.replace(total_timesteps=cfg.timesteps)
    trials = []
    for changes in cfg.variants():
        variant = apply_changes(base, changes)
        for seed in cfg.seeds:
            trials.append((variant_name(changes), seed, variant.replace(seed=seed), changes))
    return cfg, trials


def window_rates(run_dir: Path, window: int = REPORT_WINDOW) -> dict[str, float | int | None]:
    """Delivery and bucking rate over the last ``window`` training episodes of a run."""
    from agents.plots import read_episodes

    ep = read_episodes(run_dir)
    n = min(window, len(ep["success"]))
    if n == 0:
        return {"episodes": 0, "success_rate": None, "bucking_rate": None}
    return {
        "episodes": n,
        "success_rate": float(np.mean(ep["success"][-n:])),
        "bucking_rate": float(np.mean(ep["bucking"][-n:])),
        "training_buckings": int(ep["bucking"].sum()),
    }


def _trial(params: dict[str, Any]) -> None:
    """One Tune trial: train into its run directory and report its rates."""
    from ray import tune

    from agents.train import train

    trial = params["trial"]
    cfg = TrainConfig(**trial["config"])
    run_dir = Path(trial["run_dir"])
    summary = train(cfg, run_dir, trial["command"], progress=False)
    tune.report({**summary, **window_rates(run_dir)})


def run_sweep(
    cfg: SweepConfig,
    trials: list[tuple[str, int, TrainConfig, dict[str, Any]]],
    out: Path,
    command: str,
    address: str | None = None,
) -> dict[str, Any]:
    """Run ``trials`` on Ray Tune (local, or the cluster at ``address``); returns the
    ``sweep.json`` data."""
    import ray
    from ray import tune

    out = out.resolve()
    if address is not None:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=cfg.num_cpus, include_dashboard=False, log_to_driver=False)
    try:
        space = [
            {
                "config": t.as_dict(),
                "run_dir": str(out / name / f"seed{seed}"),
                "command": f"{command}  # trial {name} seed {seed}",
                "name": name,
                "seed": seed,
                "changes": changes,
            }
            for name, seed, t, changes in trials
        ]
        tuner = tune.Tuner(
            tune.with_resources(_trial, {"cpu": cfg.cpus_per_trial}),
            param_space={"trial": tune.grid_search(space)},
            run_config=tune.RunConfig(name="tune", storage_path=str(out), verbose=0),
        )
        results = tuner.fit()
    finally:
        ray.shutdown()
    rows = []
    for result in results:
        trial = result.config["trial"]
        row = {k: trial[k] for k in ("name", "seed", "changes", "run_dir")}
        if result.error is not None:
            lines = [line for line in str(result.error).splitlines() if line.strip()]
            row["error"] = lines[-1][:300] if lines else type(result.error).__name__
        else:
            m = result.metrics
            row.update(
                {
                    k: m.get(k)
                    for k in (
                        "timesteps",
                        "seconds",
                        "steps_per_second",
                        "success_rate",
                        "bucking_rate",
                        "training_buckings",
                    )
                }
            )
        rows.append(row)
    rows.sort(key=lambda r: (r["name"], r["seed"]))
    return {"command": command, "commit": git_commit(), "base": cfg.base, "trials": rows}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.sweep", description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", type=Path, required=True, help="a YAML file in configs/sweep/")
    parser.add_argument("--address", help="a running Ray cluster (default: start local Ray)")
    parser.add_argument("--out", type=Path, help="run directories under here (default: the config's out)")
    args = parser.parse_args(argv)
    try:
        cfg, trials = load_sweep(args.config)
    except UserError as exc:
        parser.error(str(exc))
    try:
        import ray  # noqa: F401
    except ImportError:
        parser.error('Ray Tune is not installed: pip install -e ".[sweep]"')
    out = args.out or Path(cfg.out or Path("runs") / "sweep" / args.config.stem)
    command = shlex.join(["python", "-m", "agents.sweep", *(argv if argv is not None else sys.argv[1:])])
    data = run_sweep(cfg, trials, out, command, args.address)
    write_text(out / "sweep.json", json.dumps(data, indent=1) + "\n")
    print(json.dumps(data, indent=1))
    failed = [t for t in data["trials"] if "error" in t]
    if failed:
        print(f"python -m agents.sweep: {len(failed)} of {len(data['trials'])} trials failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
