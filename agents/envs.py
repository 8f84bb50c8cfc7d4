"""Building the environments the agents train and are evaluated on: the crane env, the
stability shield (optional) and the residual wrapper around a classical baseline."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from agents.baselines import BASELINES, PointAndDrive, make_baseline
from crane_gym import env_id  # importing crane_gym registers the env ids
from crane_gym.errors import UserError
from crane_gym.wrappers.shield import DEFAULT_BACKUPS, DEFAULT_PUSHES, DEFAULT_RECOVER, JERK_N_PER_KG

#: The env's action entries, in order (``MobileBoomCraneEnv``'s action table).
ACTIONS = ("accel", "steer_rate", "slew_accel", "luff_accel")
#: When the agent's correction applies: at every step, or only in the baseline's settle phase.
PHASES = ("all", "settle")


class ResidualOnBaseline(gym.Wrapper):
    """Residual policy learning (Silver et al. 2018; Johannink et al. 2019): the executed
    action is clip(b + scale * a, -1, 1), where b is the baseline controller's action
    for the current observation and a the agent's. The observation gets b appended, and
    a flag that is 1 while the baseline settles, so the agent sees what it corrects.
    With a = 0 the baseline runs unchanged. The agent corrects only the entries named in
    ``actions`` (its action space has one per name), and with ``phase="settle"`` only in
    the settle phase: the baseline's plan is open loop, so a correction during it
    integrates into a position (or, steering, heading) error that the settle phase must
    then take out (what PPO runs that corrected the plan learned: ``results/models/README.md``)."""

    def __init__(
        self, env: gym.Env, baseline: str, scale: float, actions: tuple[str, ...] = ACTIONS, phase: str = "all"
    ) -> None:
        super().__init__(env)
        if not 0.0 < scale <= 2.0:
            raise UserError(f"residual_scale: expected 0 < scale <= 2, got {scale}")
        unknown = [a for a in actions if a not in ACTIONS]
        if unknown or not actions or len(set(actions)) != len(actions):
            raise UserError(f"residual_actions: expected distinct names of {', '.join(ACTIONS)}, got {list(actions)}")
        self.baseline: PointAndDrive = make_baseline(baseline, env, replan=False)  # as trained: open loop
        self.scale = float(scale)
        if phase not in PHASES:
            raise UserError(f"residual_phase: expected one of {', '.join(PHASES)}, got {phase!r}")
        self.index = np.array([ACTIONS.index(a) for a in actions])
        self.phase = phase
        self.action_space = spaces.Box(-1.0, 1.0, (len(actions),), np.float32)
        inner = env.observation_space
        self.observation_space = spaces.Box(
            np.concatenate([inner.low, -np.ones(4, np.float32), [0.0]]).astype(np.float32),
            np.concatenate([inner.high, np.ones(4, np.float32), [1.0]]).astype(np.float32),
            dtype=np.float32,
        )
        self._b = np.zeros(4, np.float32)

    def _extend(self, obs: np.ndarray) -> np.ndarray:
        self._b = self.baseline(obs)
        return np.concatenate([obs, self._b, [float(self.baseline.settling)]]).astype(np.float32)

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.baseline.reset()
        return self._extend(obs), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape or not np.all(np.isfinite(a)):
            raise UserError(f"action: expected {len(self.index)} finite values, got {a.tolist()}")
        combined = self._b.astype(np.float64)
        if self.phase == "all" or self.baseline.settling:
            combined[self.index] += self.scale * np.clip(a, -1.0, 1.0)
        combined = np.clip(combined, -1.0, 1.0).astype(np.float32)
        obs, reward, terminated, truncated, info = self.env.step(combined)
        return self._extend(obs), reward, terminated, truncated, info


def make_env(
    pendulum: str,
    shield_n: float | None,
    residual: str | None,
    residual_scale: float,
    env_kwargs: dict[str, Any] | None = None,
    residual_actions: tuple[str, ...] = ACTIONS,
    residual_phase: str = "all",
    recover: bool = DEFAULT_RECOVER,
    pushes: bool = DEFAULT_PUSHES,
    backups: tuple[str, ...] = DEFAULT_BACKUPS,
    jerk_n_per_kg: float = JERK_N_PER_KG,
) -> gym.Env:
    """The crane env for ``pendulum`` (``env_kwargs`` passed to it), shielded at
    ``shield_n`` newtons (None: not; ``recover``, ``pushes``, ``backups``, ``jerk_n_per_kg``: the
    shield's recovery, its held pushes, its backups, its step limit's constant), with the
    residual wrapper on ``residual`` (a baseline name, or None for plain PPO, correcting
    ``residual_actions`` in ``residual_phase``)."""
    from crane_gym.wrappers import StabilityShield

    env = gym.make(env_id(pendulum), **(env_kwargs or {}))
    if shield_n is not None:
        env = StabilityShield(
            env, shield_n, recover=recover, pushes=pushes, backups=backups, jerk_n_per_kg=jerk_n_per_kg
        )
    if residual is not None:
        if residual not in BASELINES:
            raise UserError(f"residual: expected one of {', '.join(BASELINES)} or none, got {residual!r}")
        env = ResidualOnBaseline(env, residual, residual_scale, residual_actions, residual_phase)
    return env
