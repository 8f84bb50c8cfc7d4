"""The delivery task: a target in the ground plane, reward terms, success and safety cost.

Kept free of the simulator: it sees the payload's position and velocity and the
crane's swing, margin and contacts through plain numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from crane_gym.configio import as_float


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (each term is reported as ``info["reward_<name>"]``)."""

    progress: float = 1.0  #: per metre the payload gets closer to the target (potential-based)
    success: float = 10.0  #: once, on delivery
    time: float = 0.01  #: per control step, a penalty
    swing: float = 0.1  #: per control step, times the squared swing angles [rad^2]
    effort: float = 0.001  #: per control step, times |action|^2 (normalized actions)
    bucking: float = 10.0  #: once, when the cart bucks

    def __post_init__(self) -> None:
        for f in fields(self):
            value = as_float(getattr(self, f.name), f"reward_weights.{f.name}")
            if value < 0.0:
                raise ValueError(f"reward_weights.{f.name}: must not be negative, got {value}")
            object.__setattr__(self, f.name, value)


@dataclass(frozen=True)
class SuccessCriteria:
    """Delivered: payload within ``tolerance`` of the target (horizontally), slower than
    ``max_speed`` and swinging less than ``max_swing``, for ``hold_time`` seconds."""

    tolerance: float = 0.2  #: [m]
    max_speed: float = 0.15  #: payload speed [m/s]
    max_swing: float = 0.05  #: deflection of each cable segment [rad]
    hold_time: float = 0.5  #: [s]

    def __post_init__(self) -> None:
        for f in fields(self):
            value = as_float(getattr(self, f.name), f"success.{f.name}")
            if value < 0.0 or (value == 0.0 and f.name != "hold_time"):
                raise ValueError(f"success.{f.name}: must be positive, got {value}")
            object.__setattr__(self, f.name, value)


@dataclass(frozen=True)
class Step:
    """What the task needs to know about the crane after a control step."""

    payload_xy: tuple[float, float]
    payload_speed: float
    swing: float  #: largest segment deflection from the vertical [rad]
    swing_sq: float  #: sum of the squared swing angles [rad^2]
    margin: float  #: analytic force-angle margin [rad]
    bucked: bool
    wheel_lift: bool


class DeliveryTask:
    """Target sampling, reward, success and cost for one episode at a time."""

    def __init__(
        self,
        distance_range: tuple[float, float],
        weights: RewardWeights,
        success: SuccessCriteria,
        cost_margin: float,
        dt: float,
    ) -> None:
        self.distance_range = distance_range
        self.weights = weights
        self.success = success
        self.cost_margin = cost_margin
        self.dt = dt
        self.target = np.zeros(2)
        self._distance = 0.0
        self._held = 0.0

    def reset(
        self, rng: np.random.Generator, payload_xy: tuple[float, float], target: tuple[float, float] | None = None
    ) -> None:
        """Draw a target at a distance in ``distance_range`` and a uniform direction
        from the payload (or take ``target``, world x, y in m)."""
        if target is None:
            distance = rng.uniform(*self.distance_range)
            direction = rng.uniform(-math.pi, math.pi)
            target = (payload_xy[0] + distance * math.cos(direction), payload_xy[1] + distance * math.sin(direction))
        self.target = np.array(target, dtype=float)
        self._distance = self.distance(payload_xy)
        self._held = 0.0

    def distance(self, payload_xy: tuple[float, float]) -> float:
        return math.hypot(self.target[0] - payload_xy[0], self.target[1] - payload_xy[1])

    def evaluate(self, step: Step, action: np.ndarray) -> tuple[dict[str, float], bool]:
        """Reward terms (already weighted, summing to the reward) and whether delivered."""
        w, s = self.weights, self.success
        distance = self.distance(step.payload_xy)
        close = distance < s.tolerance and step.payload_speed < s.max_speed and step.swing < s.max_swing
        self._held = self._held + self.dt if close else 0.0
        delivered = close and self._held >= s.hold_time - 1e-9
        terms = {
            "progress": w.progress * (self._distance - distance),  # Phi = -distance, gamma = 1
            "success": w.success if delivered else 0.0,
            "time": -w.time,
            "swing": -w.swing * step.swing_sq,
            "effort": -w.effort * float(np.dot(action, action)),
            "bucking": -w.bucking if step.bucked else 0.0,
        }
        self._distance = distance
        return terms, delivered

    def cost(self, step: Step) -> dict[str, float]:
        """Safety-Gymnasium style cost parts; ``cost`` = 1 on bucking or a margin below
        ``cost_margin`` (a single lifted wheel is reported as a part, not a cost)."""
        bucking = 1.0 if step.bucked else 0.0
        low_margin = 1.0 if step.margin < self.cost_margin else 0.0
        return {
            "cost": max(bucking, low_margin),
            "cost_bucking": bucking,
            "cost_low_margin": low_margin,
            "cost_wheel_lift": float(step.wheel_lift),
        }
