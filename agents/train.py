"""Train PPO on the mobile boom crane, with or without the stability shield.

    python -m agents.train --config configs/train/ppo_zv_residual.yaml [--seed N] [--timesteps T] [--out DIR]

Hyperparameters come from the YAML config (:mod:`agents.config`). The run directory
(default ``runs/<config name>/seed<N>``) gets the resolved config (``config.yaml``), the
exact command (``command.txt``), the model (``model.zip``), the observation
normalization statistics (``vecnormalize.pkl``, if used), the Monitor logs
(``monitor/``), per-episode safety statistics (``episodes.csv``), periodic evaluations
(``evaluations.npz``), checkpoints (``checkpoints/``) and TensorBoard logs (``tb/``).
Requires the ``train`` extra.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

import yaml

from agents.config import TrainConfig, load_train_config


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


def train(cfg: TrainConfig, run_dir: Path, command: str, progress: bool = True) -> dict:
    """Train one PPO agent per ``cfg`` into ``run_dir``; returns a summary."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from agents.callbacks import SafetyStats

    torch.set_num_threads(1)  # the env workers need the cores
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(yaml.safe_dump(cfg.as_dict(), sort_keys=False))
    (run_dir / "command.txt").write_text(command + "\n")
    vec_cls = SubprocVecEnv if cfg.n_envs > 1 else DummyVecEnv
    venv = make_vec_env(
        env_factory(cfg), cfg.n_envs, seed=cfg.seed, vec_env_cls=vec_cls, monitor_dir=str(run_dir / "monitor")
    )
    if cfg.normalize:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=cfg.ppo.gamma)
    ppo = cfg.ppo
    model = PPO(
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
    callbacks = [SafetyStats(run_dir / "episodes.csv")]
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
    model.learn(cfg.total_timesteps, callback=callbacks, progress_bar=progress, tb_log_name="ppo")
    seconds = time.perf_counter() - start
    model.save(run_dir / "model.zip")
    if cfg.normalize:
        venv.save(str(run_dir / "vecnormalize.pkl"))
    venv.close()
    if eval_env is not None:
        eval_env.close()
    summary = {
        "timesteps": int(model.num_timesteps),
        "seconds": round(seconds, 1),
        "steps_per_second": round(model.num_timesteps / seconds, 1),
        "run_dir": str(run_dir),
    }
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", required=True, type=Path, help="a YAML file in configs/train/")
    parser.add_argument("--seed", type=int, help="overrides the config's seed")
    parser.add_argument("--timesteps", type=int, help="overrides the config's total_timesteps")
    parser.add_argument("--n-envs", type=int, help="overrides the config's n_envs")
    parser.add_argument("--out", type=Path, help="run directory (default runs/<config name>/seed<N>)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    try:
        cfg = load_train_config(args.config)
        changes = {
            k: v
            for k, v in (("seed", args.seed), ("total_timesteps", args.timesteps), ("n_envs", args.n_envs))
            if v is not None
        }
        cfg = cfg.replace(**changes)
    except ValueError as exc:
        parser.error(str(exc))
    run_dir = args.out or Path("runs") / args.config.stem / f"seed{cfg.seed}"
    command = shlex.join(
        [Path(sys.executable).name, "-m", "agents.train", *(argv if argv is not None else sys.argv[1:])]
    )
    summary = train(cfg, run_dir, command, progress=not args.no_progress)
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
