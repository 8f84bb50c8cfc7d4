"""Train PPO on the mobile boom crane, with or without the stability shield.

    python -m agents.train --config configs/train/ppo_residual.yaml [--seed N] [--timesteps T] [--out DIR]
    python -m agents.train --resume RUN_DIR [--timesteps T]
    python -m agents.train --report RUN_DIR [RUN_DIR ...] [--plot PNG]


Hyperparameters come from the YAML config (:mod:`agents.config`); with ``fast: true``
the agent trains on ``n_envs`` fast envs batched in one process
(``MobileBoomCraneFast-v0`` through :class:`~crane_gym.wrappers.sb3_vec_env.SB3VecEnvAdapter`),
else on PyBullet envs in ``n_envs`` worker processes. The run directory
(default ``runs/<config name>/seed<N>``) gets the resolved config (``config.yaml``), the
exact command (``command.txt``), the model (``model.zip``), the observation
normalization statistics (``vecnormalize.pkl``, if used), the Monitor logs
(``monitor/``), per-episode safety statistics (``episodes.csv``), periodic evaluations
(``evaluations.npz``), checkpoints (``checkpoints/``) and TensorBoard logs (``tb/``).
Ctrl-C or SIGTERM stops it cleanly: the model so far is saved in the run directory
(loadable as any, ``interrupted.json`` says where it stopped; exit code 130) and
``--resume RUN_DIR`` continues it to the config's ``total_timesteps`` (or ``--timesteps``),
appending to ``episodes.csv``, ``evaluations.npz`` and ``command.txt`` (its Monitor logs
in ``monitor/resume<k>/``; ``summary.json``'s seconds and rate are the resumed part's).
``--report`` prints a finished run's training rate and
the steps and wall time at which its delivery rate first reached 90% (several runs: a
list); ``--plot`` draws their learning curves and cumulative training buckings in one
figure (``agents.plots.learning_curves``: a run through the shield beside its control).
Requires the ``train`` extra.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import shlex
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

import yaml

from agents.config import TrainConfig, load_train_config
from crane_gym.fileio import atomic, write_text


def env_factory(cfg: TrainConfig):
    """A picklable-by-reference constructor of one training env (for SubprocVecEnv)."""
    from agents.envs import make_env

    def make():
        return make_env(
            cfg.pendulum,
            cfg.shield_n,
            cfg.residual_name,
            cfg.residual_scale,
            cfg.env_kwargs,
            cfg.residual_actions,
            cfg.residual_phase,
            cfg.shield_recover,
            cfg.shield_pushes,
            cfg.shield_backups,
            cfg.shield_jerk_n_per_kg,
        )

    return make


def fast_vec_env(cfg: TrainConfig, num_envs: int, seed: int, monitor: Path | None = None) -> Any:
    """``num_envs`` fast envs of ``cfg`` in one batch (``MobileBoomCraneFastVecEnv``, through
    :class:`~crane_gym.wrappers.VectorStabilityShield` with ``cfg.shield``) as an SB3 VecEnv (:class:`~crane_gym.wrappers.sb3_vec_env.SB3VecEnvAdapter`, with
    ``VecMonitor``), env i seeded ``seed + i``."""
    import gymnasium
    from stable_baselines3.common.vec_env import VecMonitor

    from crane_gym import env_id
    from crane_gym.wrappers.sb3_vec_env import SB3VecEnvAdapter

    envs = gymnasium.make_vec(
        env_id(cfg.pendulum, fast=True),
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset=False,
        **cfg.env_kwargs,
    )
    if cfg.shield:  # every env's action through the batched shield (issue 13)
        from crane_gym.wrappers import VectorStabilityShield

        envs = VectorStabilityShield(
            envs,
            cfg.shield_threshold_n,
            recover=cfg.shield_recover,
            pushes=cfg.shield_pushes,
            backups=cfg.shield_backups,
            jerk_n_per_kg=cfg.shield_jerk_n_per_kg,
        )
    venv = SB3VecEnvAdapter(envs)
    venv.seed(seed)
    if monitor is not None:
        monitor.mkdir(parents=True, exist_ok=True)
    return VecMonitor(venv, filename=None if monitor is None else str(monitor / "monitor.csv"))


def make_venv(cfg: TrainConfig, num_envs: int, seed: int, monitor: Path | None = None) -> Any:
    """The training (or evaluation) VecEnv of ``cfg``: the fast env batched, or PyBullet
    envs in subprocess workers (one in-process env for ``num_envs`` 1)."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if cfg.fast:
        return fast_vec_env(cfg, num_envs, seed, monitor)
    vec_cls = SubprocVecEnv if num_envs > 1 else DummyVecEnv
    return make_vec_env(
        env_factory(cfg),
        num_envs,
        seed=seed,
        vec_env_cls=vec_cls,
        monitor_dir=None if monitor is None else str(monitor),
    )


class Interrupted(Exception):
    """Training stopped by SIGINT or SIGTERM; the run directory holds a loadable model."""


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)


def train(cfg: TrainConfig, run_dir: Path, command: str, progress: bool = True, resume: bool = False) -> dict:
    """Train one PPO agent per ``cfg`` into ``run_dir``; returns a summary. With
    ``resume``, continue the model (and its normalization statistics) saved there up to
    ``cfg.total_timesteps``. SIGINT or SIGTERM saves the model so far (``model.zip``,
    ``vecnormalize.pkl``, ``interrupted.json``) and raises :class:`Interrupted`."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.callbacks import SafetyStats, StoreExecutedActions

    torch.set_num_threads(cfg.torch_threads)
    init = None if resume else cfg.check_init_from()
    run_dir.mkdir(parents=True, exist_ok=True)
    if resume:
        with (run_dir / "command.txt").open("a") as f:
            f.write(command + "\n")
    else:
        write_text(run_dir / "config.yaml", yaml.safe_dump(cfg.as_dict(), sort_keys=False))
        write_text(run_dir / "command.txt", command + "\n")
    venv = make_venv(cfg, cfg.n_envs, cfg.seed, _monitor_dir(run_dir, resume))
    if (resume or init is not None) and cfg.normalize:  # go on from the saved statistics, updating them
        venv = VecNormalize.load(str((init or run_dir) / "vecnormalize.pkl"), venv)
        venv.training, venv.gamma = True, cfg.ppo.gamma  # this run's discount scales its rewards
    elif cfg.normalize:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=cfg.ppo.gamma)
    ppo = cfg.ppo
    model = (
        PPO.load(run_dir / "model.zip", env=venv, device="cpu")
        if resume
        else PPO(
            "MlpPolicy",
            venv,
            learning_rate=ppo.learning_rate,
            n_steps=ppo.n_steps,
            batch_size=ppo.batch_size,
            n_epochs=ppo.n_epochs,
            gamma=ppo.gamma,
            gae_lambda=ppo.gae_lambda,
            clip_range=ppo.clip_range,
            ent_coef=ppo.ent_coef,
            vf_coef=ppo.vf_coef,
            max_grad_norm=ppo.max_grad_norm,
            target_kl=ppo.target_kl,
            policy_kwargs={"net_arch": list(ppo.net_arch), "log_std_init": ppo.log_std_init},
            tensorboard_log=str(run_dir / "tb"),
            seed=cfg.seed,
            device="cpu",
            verbose=0,
        )
    )
    if init is not None:  # fine-tuning: this config's PPO, starting from init_from's weights
        model.policy.load_state_dict(PPO.load(init / "model.zip", device="cpu").policy.state_dict())
        if cfg.init_log_std is not None:
            with torch.no_grad():
                model.policy.log_std.fill_(cfg.init_log_std)
    callbacks = [SafetyStats(run_dir / "episodes.csv", append=resume)]
    if cfg.store_executed:
        callbacks.append(StoreExecutedActions())
    if cfg.checkpoint_freq:
        callbacks.append(
            CheckpointCallback(
                max(cfg.checkpoint_freq // cfg.n_envs, 1),
                str(run_dir / "checkpoints"),
                save_vecnormalize=cfg.normalize,
            )
        )
    eval_env = None
    if cfg.eval_freq:
        eval_env = make_venv(cfg, cfg.eval_episodes if cfg.fast else 1, cfg.seed + 10_000)
        if cfg.normalize:  # EvalCallback copies the training statistics into it
            eval_env = VecNormalize(eval_env, training=False, norm_reward=False)
        evaluation = EvalCallback(
            eval_env,
            n_eval_episodes=cfg.eval_episodes,
            eval_freq=max(cfg.eval_freq // cfg.n_envs, 1),
            log_path=str(run_dir),
            best_model_save_path=None,
            deterministic=True,
            verbose=0,
        )
        if resume:  # it rewrites evaluations.npz from its lists: start them with the run's so far
            _continue_evaluations(evaluation, run_dir / "evaluations.npz")
        callbacks.append(evaluation)
    start, start_steps = time.perf_counter(), int(model.num_timesteps)  # 0 unless resumed
    # signal handlers can only be set in the main thread (a Ray Tune trial runs in another)
    main_thread = threading.current_thread() is threading.main_thread()
    signals = (signal.SIGINT, signal.SIGTERM) if main_thread else ()
    previous = {sig: signal.signal(sig, _raise_interrupt) for sig in signals}
    interrupted = None
    try:
        left = cfg.total_timesteps - start_steps
        if left > 0:
            model.learn(
                left, callback=callbacks, progress_bar=progress, tb_log_name="ppo", reset_num_timesteps=not resume
            )
    except KeyboardInterrupt as exc:
        interrupted = str(exc) or "SIGINT"
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    seconds = time.perf_counter() - start
    _save(model, venv if cfg.normalize else None, run_dir)
    with contextlib.suppress(EOFError, BrokenPipeError, ConnectionError):  # Ctrl-C reached the env workers too
        venv.close()
    if eval_env is not None:
        eval_env.close()
    if interrupted is not None:
        write_text(
            run_dir / "interrupted.json",
            json.dumps({"signal": interrupted, "timesteps": int(model.num_timesteps)}) + "\n",
        )
        raise Interrupted(f"{interrupted} at {model.num_timesteps} timesteps: resume with --resume {run_dir}")
    (run_dir / "interrupted.json").unlink(missing_ok=True)
    summary = {  # seconds and rate: of this call (a resumed run's earlier calls are not timed here)
        "timesteps": int(model.num_timesteps),
        "seconds": round(seconds, 1),
        "steps_per_second": round((model.num_timesteps - start_steps) / seconds, 1),
        "run_dir": str(run_dir),
    }
    if resume:
        summary["resumed_at_timesteps"] = start_steps
    write_text(run_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def _monitor_dir(run_dir: Path, resume: bool) -> Path:
    """``monitor/``, or for the k-th resumption of a run ``monitor/resume<k>/``: the
    monitor files are rewritten when opened, so each part of a run keeps its own."""
    monitor = run_dir / "monitor"
    if not resume:
        return monitor
    return monitor / f"resume{len(list(monitor.glob('resume*'))) + 1}"


def _continue_evaluations(callback: Any, path: Path) -> None:
    """Start an ``EvalCallback``'s evaluation lists with those saved in ``path`` (its own
    format), so that the file it rewrites at each evaluation keeps the earlier ones."""
    import numpy as np

    if not path.is_file():
        return
    with np.load(path) as data:
        callback.evaluations_timesteps = [int(t) for t in data["timesteps"]]
        callback.evaluations_results = [list(r) for r in data["results"]]
        callback.evaluations_length = [list(n) for n in data["ep_lengths"]]
        if "successes" in data:
            callback.evaluations_successes = [list(x) for x in data["successes"]]


def _save(model: Any, venv: Any, run_dir: Path) -> None:
    """``model.zip`` and ``vecnormalize.pkl`` (if normalized), each written atomically."""
    with atomic(run_dir / "model.zip") as tmp:
        model.save(tmp)
    if venv is not None:
        with atomic(run_dir / "vecnormalize.pkl") as tmp:
            venv.save(str(tmp))


def report(run_dir: Path, level: float = 0.9, window: int = 1000) -> dict[str, Any]:
    """How fast a run learned: its training rate, and the training steps and wall time
    at which the rolling delivery rate of its training episodes (``window`` episodes,
    the stochastic policy) and of its periodic deterministic evaluations first reached
    ``level`` (wall time from the Monitor log: seconds since the run started)."""
    import csv

    import numpy as np

    from agents.plots import read_episodes

    out: dict[str, Any] = {"run_dir": str(run_dir), "level": level, "window": window}
    summary = run_dir / "summary.json"
    if summary.is_file():
        out.update({k: v for k, v in json.loads(summary.read_text()).items() if k != "run_dir"})
    ep = read_episodes(run_dir)
    monitor = sorted((run_dir / "monitor").glob("*.csv"))
    wall = None
    if len(monitor) == 1:  # one VecMonitor file: one row per episode, in the order of episodes.csv
        with monitor[0].open() as f:
            next(f)
            wall = np.array([float(r["t"]) for r in csv.DictReader(f)])
    out["training_episodes"] = len(ep["success"])
    out["training_buckings"] = int(ep["bucking"].sum())
    rolling = np.convolve(ep["success"], np.ones(window) / window, mode="valid") if len(ep["success"]) >= window else []
    hit = np.flatnonzero(np.asarray(rolling) >= level)
    first = None if not len(hit) else int(hit[0]) + window - 1  # the episode completing the window
    out["training_success_reached_at_steps"] = None if first is None else int(ep["timesteps"][first])
    out["training_success_reached_at_s"] = (
        None if first is None or wall is None or len(wall) != len(ep["success"]) else round(float(wall[first]), 1)
    )
    out["final_training_success_rate"] = float(np.mean(ep["success"][-window:])) if len(ep["success"]) else None
    evaluations = run_dir / "evaluations.npz"
    if evaluations.is_file():
        data = np.load(evaluations)
        if "successes" in data and len(data["timesteps"]):
            rate = data["successes"].mean(axis=1)
            reached = np.flatnonzero(rate >= level)
            out["eval_success_reached_at_steps"] = int(data["timesteps"][reached[0]]) if len(reached) else None
            out["final_eval_success_rate"] = float(rate[-1])
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n\n")[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--config", type=Path, help="a YAML file in configs/train/")
    what.add_argument("--resume", type=Path, metavar="RUN_DIR", help="continue an interrupted run (its config.yaml)")
    what.add_argument(
        "--report",
        type=Path,
        nargs="+",
        metavar="RUN_DIR",
        help="print how fast finished runs learned (the rate, when the delivery rate first reached 90%%) as JSON",
    )
    parser.add_argument(
        "--plot",
        type=Path,
        metavar="PNG",
        help="--report: also draw the runs' learning curves and cumulative training buckings here",
    )
    parser.add_argument("--seed", type=int, help="overrides the config's seed")
    parser.add_argument("--timesteps", type=int, help="overrides the config's total_timesteps")
    parser.add_argument("--n-envs", type=int, help="overrides the config's n_envs")
    parser.add_argument("--out", type=Path, help="run directory (default runs/<config name>/seed<N>)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.plot is not None and args.report is None:
        parser.error("--plot: only with --report")
    if args.report is not None:
        for run_dir in args.report:
            if not (run_dir / "episodes.csv").is_file():
                parser.error(f"--report: {run_dir} is not a run directory (no episodes.csv)")
        reports = [report(run_dir) for run_dir in args.report]
        print(json.dumps(reports[0] if len(reports) == 1 else reports, indent=1))
        if args.plot is not None:
            from agents.plots import learning_curves

            command = shlex.join(["python", "-m", "agents.train", *(argv if argv is not None else sys.argv[1:])])
            runs = {f"{d.parent.name}/{d.name}": [d] for d in args.report}
            print(f"wrote {learning_curves(runs, args.plot, command)}", file=sys.stderr)
        return 0
    if args.resume is not None:
        if not (args.resume / "model.zip").is_file() or not (args.resume / "config.yaml").is_file():
            parser.error(f"--resume: {args.resume} is not a run directory (no model.zip and config.yaml)")
        if args.out is not None or args.seed is not None or args.n_envs is not None:
            parser.error("--resume: continues the run as configured (no --out, --seed, --n-envs)")
    try:
        cfg = load_train_config(args.resume / "config.yaml" if args.resume else args.config)
        changes = {
            k: v
            for k, v in (("seed", args.seed), ("total_timesteps", args.timesteps), ("n_envs", args.n_envs))
            if v is not None
        }
        cfg = cfg.replace(**changes)
        if args.resume is None:
            cfg.check_init_from()
    except ValueError as exc:
        parser.error(str(exc))
    run_dir = args.resume or args.out or Path("runs") / args.config.stem / f"seed{cfg.seed}"
    command = shlex.join(
        [Path(sys.executable).name, "-m", "agents.train", *(argv if argv is not None else sys.argv[1:])]
    )
    try:
        summary = train(cfg, run_dir, command, progress=not args.no_progress, resume=args.resume is not None)
    except Interrupted as exc:
        print(f"python -m agents.train: interrupted: {exc}", file=sys.stderr)
        return 130
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
