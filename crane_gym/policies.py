"""Scripted policies that act on MobileBoomCrane observations (for shield evaluation)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from crane_gym.envs.common import TARGET_SCALE

Policy = Callable[[np.ndarray], np.ndarray]


class AggressivePolicy:
    """Drive and slew at full acceleration toward the target, braking only in time to
    stop there: steer at the full rate toward the target's bearing, slew the boom toward
    it, base acceleration bang-bang on the stopping distance v^2 / (2 a_max). The luff
    is left alone. It ignores the swing and the margin on purpose: a stress test.
    """

    def __init__(
        self,
        observation_names: tuple[str, ...],
        accel_max: float,
        speed_max: float,
        slew_accel: float,
        slew_rate_max: float,
        steer_max: float,
    ) -> None:
        self.i = {name: k for k, name in enumerate(observation_names)}
        self.accel_max, self.speed_max = accel_max, speed_max
        self.slew_accel, self.slew_rate_max, self.steer_max = slew_accel, slew_rate_max, steer_max

    @classmethod
    def for_env(cls, env) -> AggressivePolicy:
        base = env.unwrapped
        lim = base.limits
        return cls(base.observation_names, lim.accel, lim.speed_max, lim.slew_accel, lim.slew_rate_max, lim.steer_max)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        o = {name: float(obs[k]) for name, k in self.i.items()}
        tx, ty = TARGET_SCALE * o["target_x"], TARGET_SCALE * o["target_y"]
        distance, bearing = math.hypot(tx, ty), math.atan2(ty, tx)
        v = o["speed"] * self.speed_max
        if abs(bearing) < math.pi / 2:  # target ahead: go, brake in time
            accel = 1.0 if distance > v * v / (2.0 * self.accel_max) + 0.1 else -1.0
        else:  # behind: stop and turn
            accel = -1.0 if v > 0.05 else 0.0
        gamma = o["steering"] * self.steer_max
        steer = float(np.clip((max(-self.steer_max, min(self.steer_max, bearing)) - gamma) * 10.0, -1.0, 1.0))
        error = math.atan2(
            math.sin(bearing - math.atan2(o["sin_slew"], o["cos_slew"])),
            math.cos(bearing - math.atan2(o["sin_slew"], o["cos_slew"])),
        )
        rate = o["slew_rate"] * self.slew_rate_max
        lead = error - rate * abs(rate) / (2.0 * self.slew_accel)  # where the slew would stop if braked now
        slew = 1.0 if lead > 0.02 else -1.0 if lead < -0.02 else 0.0
        return np.array([accel, steer, slew, 0.0], dtype=np.float32)
