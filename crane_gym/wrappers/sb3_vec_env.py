"""A stable-baselines3 ``VecEnv`` over a Gymnasium vector env (the fast env, natively
batched): ``PPO("MlpPolicy", SB3VecEnvAdapter(envs))``, with ``VecNormalize`` and
``VecMonitor`` on top. Requires the ``train`` extra (stable-baselines3)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvObs, VecEnvStepReturn

from crane_gym.errors import UserError

#: Per-step info entries copied into each env's info dict by default (what
#: ``agents.callbacks.SafetyStats`` reads); the whole vector info is ``last_info``.
DEFAULT_INFO_KEYS = ("cost", "margin_deg")


class SB3VecEnvAdapter(VecEnv):
    """SB3's reset-in-the-same-step semantics over a vector env whose ``reset`` takes
    ``options={"reset_mask": ...}`` (Gymnasium 1.x; the env's own autoreset is not used:
    build it with ``autoreset=False``). An env whose episode ends at a step returns its
    first new observation, with the last one in ``infos[i]["terminal_observation"]``,
    ``infos[i]["TimeLimit.truncated"]`` (truncated and not terminated) as SB3 expects, and
    ``is_success`` and ``termination_reason``. Each info also carries the entries
    ``info_keys`` of the vector info as Python scalars, and behind
    :class:`~crane_gym.wrappers.VectorStabilityShield` its env's ``shield`` report.

    >>> import gymnasium, crane_gym
    >>> envs = gymnasium.make_vec("MobileBoomCraneFast-v0", num_envs=4, vectorization_mode="vector_entry_point", autoreset=False)
    >>> venv = SB3VecEnvAdapter(envs)
    >>> venv.reset().shape
    (4, 18)
    >>> obs, rewards, dones, infos = venv.step(np.zeros((4, 4), dtype=np.float32))
    >>> sorted(infos[0])
    ['cost', 'margin_deg']
    """

    def __init__(self, venv: gymnasium.vector.VectorEnv, info_keys: Sequence[str] = DEFAULT_INFO_KEYS) -> None:
        if not isinstance(venv.unwrapped, gymnasium.vector.VectorEnv):
            raise TypeError(f"SB3VecEnvAdapter: expected a gymnasium VectorEnv, got {type(venv).__name__}")
        mode = venv.metadata.get("autoreset_mode")
        if mode is not None and mode != gymnasium.vector.AutoresetMode.DISABLED:
            raise UserError(f"SB3VecEnvAdapter: build the vector env with autoreset=False (its mode is {mode})")
        self.venv = venv
        self.info_keys = tuple(info_keys)
        self.render_mode = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self.last_info: dict[str, Any] = {}
        self._actions: np.ndarray | None = None
        self._first = True

    def reset(self) -> VecEnvObs:
        seeds = self._seeds if any(s is not None for s in self._seeds) or self._first else None
        keys = {k for o in self._options for k in o}
        if any(set(o) != keys for o in self._options):
            raise UserError(f"set_options: every env needs the same keys, got {[sorted(o) for o in self._options]}")
        options = {k: [o[k] for o in self._options] for k in keys} or None  # one value per env
        obs, self.last_info = self.venv.reset(seed=seeds, options=options)
        self._reset_seeds()
        self._reset_options()
        self._first = False
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("SB3VecEnvAdapter: step_wait() without step_async()")
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        self._actions = None
        self.last_info = info
        dones = terminated | truncated
        columns = [np.asarray(info[k]).tolist() for k in self.info_keys]
        infos: list[dict[str, Any]] = [
            dict(zip(self.info_keys, row, strict=True)) for row in zip(*columns, strict=True)
        ]
        if not columns:
            infos = [{} for _ in range(self.num_envs)]
        if "shield" in info:  # VectorStabilityShield's report, one dict per env as StabilityShield's
            report = info["shield"]
            for i, row in enumerate(infos):
                row["shield"] = {k: (v[i] if np.ndim(v) > 1 else np.asarray(v)[i].item()) for k, v in report.items()}
        if dones.any():
            done = np.flatnonzero(dones)
            for i in done:
                infos[i].update(
                    terminal_observation=obs[i].copy(),
                    is_success=bool(info["is_success"][i]),
                    termination_reason=info["termination_reason"][i] or "time_limit",
                )
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            reset_obs, _ = self.venv.reset(options={"reset_mask": dones})
            obs = np.where(dones[:, None], reset_obs, obs)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv.unwrapped, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"SB3VecEnvAdapter: the envs share one object; cannot set {attr_name!r} per env")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        raise AttributeError(f"SB3VecEnvAdapter: no per-env method {method_name!r} on a batched env")

    def env_is_wrapped(self, wrapper_class: type[gymnasium.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
