"""Train PPO on the mobile boom crane, with or without the stability shield.

    python -m agents.train --config configs/train/ppo_residual.yaml [--seed N] [--timesteps T] [--out DIR]
    python -m agents.train --resume RUN_DIR [--timesteps T]


Hyperparameters come from the YAML config (:mod:`agents.config`). The run directory
(default ``runs/<config name>/seed<N>``) gets the resolved config (``config.yaml``), the
exact command (``command.txt``), the model (``model.zip``), the observation
normalization statistics (``vecnormalize.pkl``, if used), the Monitor logs
(``monitor/``), per-episode safety statistics (``episodes.csv``), periodic evaluations
(``evaluations.npz``), checkpoints (``checkpoints/``) and TensorBoard logs (``tb/``).
Ctrl-C or SIGTERM stops it cleanly: the model so far is saved in the run directory
(loadable as any, ``interrupted.json`` says where it stopped; exit code 130) and
``--resume RUN_DIR`` continues it to the config's ``total_timesteps`` (or ``--timesteps``),
appending to ``episodes.csv``. Requires the ``train`` extra.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import shlex
import signal
import sys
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
        )

    return make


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
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from agents.callbacks import SafetyStats

    torch.set_num_threads(1)  # the env workers need the cores
    run_dir.mkdir(parents=True, exist_ok=True)
    if resume:
        with (run_dir / "command.txt").open("a") as f:
            f.write(command + "\n")
    else:
        write_text(run_dir / "config.yaml", yaml.safe_dump(cfg.as_dict(), sort_keys=False))
        write_text(run_dir / "command.txt", command + "\n")
    vec_cls = SubprocVecEnv if cfg.n_envs > 1 else DummyVecEnv
    venv = make_vec_env(
        env_factory(cfg), cfg.n_envs, seed=cfg.seed, vec_env_cls=vec_cls, monitor_dir=str(run_dir / "monitor")
    )
    if resume and cfg.normalize:
        venv = VecNormalize.load(str(run_dir / "vecnormalize.pkl"), venv)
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
    callbacks = [SafetyStats(run_dir / "episodes.csv", append=resume)]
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
        eval_env = make_vec_env(env_factory(cfg), 1, seed=cfg.seed + 10_000)
        if cfg.normalize:  # EvalCallback copies the training statistics into it
            eval_env = VecNormalize(eval_env, training=False, norm_reward=False)
        callbacks.append(
            EvalCallback(
                eval_env,
                n_eval_episodes=cfg.eval_episodes,
                eval_freq=max(cfg.eval_freq // cfg.n_envs, 1),
                log_path=str(run_dir),
                best_model_save_path=None,
                deterministic=True,
                verbose=0,
            )
        )
    start = time.perf_counter()
    previous = {sig: signal.signal(sig, _raise_interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    interrupted = None
    try:
        left = cfg.total_timesteps - (model.num_timesteps if resume else 0)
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
    summary = {
        "timesteps": int(model.num_timesteps),
        "seconds": round(seconds, 1),
        "steps_per_second": round(model.num_timesteps / seconds, 1),
        "run_dir": str(run_dir),
    }
    write_text(run_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def _save(model: Any, venv: Any, run_dir: Path) -> None:
    """``model.zip`` and ``vecnormalize.pkl`` (if normalized), each written atomically."""
    with atomic(run_dir / "model.zip") as tmp:
        model.save(tmp)
    if venv is not None:
        with atomic(run_dir / "vecnormalize.pkl") as tmp:
            venv.save(str(tmp))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n\n")[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--config", type=Path, help="a YAML file in configs/train/")
    what.add_argument("--resume", type=Path, metavar="RUN_DIR", help="continue an interrupted run (its config.yaml)")
    parser.add_argument("--seed", type=int, help="overrides the config's seed")
    parser.add_argument("--timesteps", type=int, help="overrides the config's total_timesteps")
    parser.add_argument("--n-envs", type=int, help="overrides the config's n_envs")
    parser.add_argument("--out", type=Path, help="run directory (default runs/<config name>/seed<N>)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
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
