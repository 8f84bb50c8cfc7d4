"""Safety-Gymnasium's step API: ``(obs, reward, cost, terminated, truncated, info)``."""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym


class SafetyGymnasiumStepAPI(gym.Wrapper):
    """Return ``info["cost"]`` as the third element of ``step``, as Safety-Gymnasium
    (and OmniSafe) expect. The wrapped env must put a ``cost`` in its step info.

    >>> import gymnasium, crane_gym
    >>> env = SafetyGymnasiumStepAPI(gymnasium.make("MobileBoomCrane-v0"))
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, cost, terminated, truncated, info = env.step(env.action_space.sample())
    >>> cost in (0.0, 1.0)
    True
    >>> env.close()
    """

    def step(self, action: Any) -> tuple[Any, SupportsFloat, float, bool, bool, dict[str, Any]]:  # type: ignore[override]
        obs, reward, terminated, truncated, info = self.env.step(action)
        if "cost" not in info:
            raise KeyError("SafetyGymnasiumStepAPI: the wrapped env's step info has no 'cost'")
        return obs, reward, float(info["cost"]), terminated, truncated, info
