"""The policy registry: every command (``shield-eval``, ``record``, ``agree``,
``agents.evaluate``) names a policy the same way and builds it here.

| spec | policy |
|---|---|
| ``random`` | uniform random actions, seeded with the episode's seed |
| ``aggressive`` | :class:`crane_gym.policies.AggressivePolicy`: full acceleration, a stress test |
| ``bang-coast-bang``, ``zv``, ``zv-half``, ``zvd`` | the planners of :mod:`agents.baselines` |
| ``model:PATH`` | a PPO model: a run directory of ``agents.train`` (or its ``model.zip``), played on the env it was trained on (pendulum, residual wrapper, ``VecNormalize`` statistics, from its ``config.yaml``); or a bare stable-baselines3 zip without a ``config.yaml`` beside it, played on the plain env |

Loading a model unpickles it (the zip and ``vecnormalize.pkl``): load models only from
sources you trust.
"""

from __future__ import annotations

import functools
import pickle
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.baselines import BASELINES
from crane_gym.errors import UserError
from crane_gym.wrappers.shield import DEFAULT_BACKUPS, DEFAULT_PUSHES, DEFAULT_RECOVER, JERK_N_PER_KG

SCRIPTED = ("random", "aggressive")
#: Every named policy (a model is ``model:PATH``).
NAMES = (*SCRIPTED, *BASELINES)
MODEL = "model:"


def check_policy(spec: Any, field: str = "--policy") -> str:
    """``spec`` if it names a policy (a model's path must hold one), else a UserError."""
    if isinstance(spec, str) and spec.startswith(MODEL):
        model_path(spec.removeprefix(MODEL), field)
        return spec
    if spec not in NAMES:
        raise UserError(f"{field}: expected one of {', '.join(NAMES)} or model:PATH, got {spec!r}")
    return spec


def model_path(path: str | Path, field: str = "--policy") -> Path:
    """The run directory of a model given as the directory or its ``model.zip``; a zip
    without a ``config.yaml`` beside it is returned as the file (a bare model)."""
    path = Path(path)
    if path.is_dir():
        if not (path / "model.zip").is_file():
            raise UserError(f"{field}: no model.zip in {path}")
        if not (path / "config.yaml").is_file():
            raise UserError(f"{field}: no config.yaml (the training config) in {path}")
        return path
    if path.suffix != ".zip" or not path.is_file():
        raise UserError(f"{field}: expected a run directory or a model .zip file, got {path}")
    return path.parent if (path.parent / "config.yaml").is_file() and path.name == "model.zip" else path


@dataclass(frozen=True)
class Agent:
    """A loaded PPO model and what it was trained with."""

    model: Any  #: stable_baselines3.PPO
    stats: Any  #: VecNormalize (observation statistics) or None
    config: Any  #: agents.config.TrainConfig, or None for a bare zip


@functools.lru_cache(maxsize=8)
def load_agent(path: str) -> Agent:
    """The model at ``path`` (:func:`model_path`), cached per process. Unpickles: trust
    the source."""
    import torch

    from agents.config import load_train_config

    torch.set_num_threads(1)
    where = model_path(path)
    if where.suffix == ".zip":
        return Agent(_load_zip(where), None, None)
    stats = None
    if (where / "vecnormalize.pkl").is_file():
        try:
            with (where / "vecnormalize.pkl").open("rb") as f:
                stats = pickle.load(f)  # a VecNormalize without its venv: normalize_obs only
        except Exception as exc:  # a truncated or foreign pickle: name the file
            raise UserError(f"--policy: {where / 'vecnormalize.pkl'} is not readable ({type(exc).__name__})") from exc
        if not hasattr(stats, "normalize_obs"):
            raise UserError(f"--policy: {where / 'vecnormalize.pkl'} holds no VecNormalize statistics")
    return Agent(_load_zip(where / "model.zip"), stats, load_train_config(where / "config.yaml"))


def _load_zip(path: Path) -> Any:
    from stable_baselines3 import PPO

    try:
        return PPO.load(path, device="cpu")
    except Exception as exc:  # a zip that is not an SB3 model: name the file, not the unpickler's internals
        raise UserError(f"--policy: {path} is not a stable-baselines3 PPO model ({type(exc).__name__})") from exc


class AgentPolicy:
    """A model's action, the observation normalized as in training: its deterministic
    action, or with ``deterministic`` False one sampled from its action distribution (as
    in training; torch's global generator draws it)."""

    def __init__(self, agent: Agent, deterministic: bool = True) -> None:
        self.agent, self.deterministic = agent, deterministic

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        if self.agent.stats is not None:
            obs = self.agent.stats.normalize_obs(obs)
        return self.agent.model.predict(obs, deterministic=self.deterministic)[0]


def scripted(name: str, env: Any, seed: int, plan_crane: Any = None) -> Any:
    """A named policy (not a model) for ``env``; ``random`` draws from the action space
    seeded with ``seed``; the planners plan for ``plan_crane`` (a ``CraneParams``; None:
    the env's crane)."""
    if name == "random":
        env.action_space.seed(seed)
        return lambda obs: env.action_space.sample()
    if name == "aggressive":
        from crane_gym.policies import AggressivePolicy

        return AggressivePolicy.for_env(env)
    if name in BASELINES:
        from agents.baselines import make_baseline

        return make_baseline(name, env, plan_crane=plan_crane)
    raise UserError(f"--policy: expected one of {', '.join(NAMES)}, got {name!r}")


#: What ``vector`` plays: the policies that need no per-env planner.
VECTOR = ("random", "aggressive")


class _VectorRandom:
    """Uniform random (N, 4) actions, each env's drawn from a generator seeded with its
    episode's seed at each reset (so an episode's actions depend on its seed alone)."""

    def __init__(self, n: int) -> None:
        self.rngs = [np.random.default_rng(0) for _ in range(n)]

    def reset(self, mask: np.ndarray, seeds: list[int | None]) -> None:
        for i in np.flatnonzero(mask):
            self.rngs[i] = np.random.default_rng(seeds[i])

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.stack([rng.uniform(-1.0, 1.0, 4) for rng in self.rngs])


def vector(spec: str, envs: Any, stochastic_seed: int | None = None) -> Any:
    """A policy for the vector env ``envs`` (the fast env): (N, obs) -> (N, 4). ``random``,
    ``aggressive`` (row by row) or ``model:PATH`` of a full-action model trained on the
    env's pendulum (a residual agent needs its planner per env: not here). With
    ``stochastic_seed`` a model's actions are sampled as in training, torch's generator
    seeded with it (so the samples depend on the whole batch, in order); None: its
    deterministic action."""
    check_policy(spec)
    if stochastic_seed is not None and not spec.startswith(MODEL):
        raise UserError(f"--stochastic: only a model's actions are sampled, not those of {spec}")
    if spec == "random":
        return _VectorRandom(envs.num_envs)
    if spec == "aggressive":
        from crane_gym.policies import AggressivePolicy

        one = AggressivePolicy.for_env(envs)
        return lambda obs: np.stack([one(row) for row in obs])
    if not spec.startswith(MODEL):
        raise UserError(f"--policy: the vector env plays {', '.join(VECTOR)} or model:PATH, not {spec!r}")
    agent = load_agent(spec.removeprefix(MODEL))
    cfg = agent.config
    if cfg is not None and cfg.residual_name is not None:
        raise UserError(
            f"--policy: {spec} is a residual agent on {cfg.residual_name}; the vector env plays full-action models"
        )
    pendulum = envs.unwrapped.params.pendulum
    if cfg is not None and cfg.pendulum != pendulum:
        raise UserError(f"pendulum: the model was trained on the {cfg.pendulum} pendulum, not {pendulum}")
    if agent.model.observation_space.shape != envs.single_observation_space.shape:
        raise UserError(
            f"--policy: the model takes observations of shape {agent.model.observation_space.shape}, "
            f"the env gives {envs.single_observation_space.shape}"
        )
    if stochastic_seed is None:
        return AgentPolicy(agent)
    import torch

    torch.manual_seed(stochastic_seed)
    return AgentPolicy(agent, deterministic=False)


def make(
    spec: str,
    pendulum: str | None = None,
    shield_n: float | None = None,
    env_kwargs: dict[str, Any] | None = None,
    seed: int = 0,
    plan_crane: Any = None,
    recover: bool = DEFAULT_RECOVER,
    pushes: bool = DEFAULT_PUSHES,
    backups: tuple[str, ...] = DEFAULT_BACKUPS,
    jerk_n_per_kg: float = JERK_N_PER_KG,
) -> tuple[Any, Any]:
    """The env for ``spec`` and a fresh policy for it (obs -> action): the PyBullet env of
    ``pendulum`` (None: the model's, else single) made with ``env_kwargs``, shielded at
    ``shield_n`` newtons (None: not; ``recover``, ``pushes``, ``backups``, ``jerk_n_per_kg``: with
    the shield's recovery, its held pushes, those backups, that step limit's constant), and
    for a run directory the residual wrapper it was trained with. The planners plan for
    ``plan_crane`` (None: the env's crane, ``env_kwargs["crane"]``)."""
    from agents.envs import make_env

    check_policy(spec)
    kwargs = dict(env_kwargs or {})
    shield = {"recover": recover, "pushes": pushes, "backups": backups, "jerk_n_per_kg": jerk_n_per_kg}
    if not spec.startswith(MODEL):
        env = make_env(pendulum or "single", shield_n, None, 1.0, kwargs, **shield)
        return env, scripted(spec, env, seed, plan_crane)
    agent = load_agent(spec.removeprefix(MODEL))
    cfg = agent.config
    if cfg is None:
        env = make_env(pendulum or "single", shield_n, None, 1.0, kwargs, **shield)
    else:
        if pendulum is not None and pendulum != cfg.pendulum:
            raise UserError(f"pendulum: the model was trained on the {cfg.pendulum} pendulum, not {pendulum}")
        env = make_env(
            cfg.pendulum,
            shield_n,
            cfg.residual_name,
            cfg.residual_scale,
            kwargs,
            cfg.residual_actions,
            cfg.residual_phase,
            **shield,
        )
    if agent.model.observation_space.shape != env.observation_space.shape:
        env.close()
        raise UserError(
            f"--policy: the model takes observations of shape {agent.model.observation_space.shape}, "
            f"the env gives {env.observation_space.shape}"
        )
    return env, AgentPolicy(agent)
