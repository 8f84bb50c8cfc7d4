"""The delivery task: a target in the ground plane, reward terms, success and safety cost.

Kept free of the simulator: it sees the payload's position and velocity and the
crane's swing, margin and contacts through plain numbers, or numpy arrays of a batch
of episodes (the fast vector env): one logic for both, ``batch_shape`` () or (N,).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from crane_gym.configio import ConfigError, as_float
from crane_gym.stability.swing import cable_deflection


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (each term is reported as ``info["reward_<name>"]``)."""

    progress: float = 1.0  #: per metre the payload gets closer to the target (potential-based)
    success: float = 10.0  #: once, on delivery
    time: float = 0.01  #: per control step, a penalty
    swing: float = 0.1  #: per control step, times the squared swing angles [rad^2]
    effort: float = 0.001  #: per control step, times |action|^2 (normalized actions)
    bucking: float = 10.0  #: once, when the cart bucks
    #: per control step, times the payload's horizontal distance to the target [m], a
    #: penalty (0: off). Not potential-based: it makes waiting far from the target cost
    #: more than waiting near it, where ``progress`` pays for the approach whenever it comes.
    distance: float = 0.0
    #: per control step, times how far the least holding-load reserve (the load of the
    #: wheels off a support edge, the model doc's section 3) is below ``reserve_level_n``
    #: [per N], a penalty (0: off): it charges the agent for passing where a shield with
    #: that buffer would step in, so that it may learn to keep clear of it.
    reserve: float = 0.0
    #: the level ``reserve`` charges below [N] (not a weight); the shield's default buffer,
    #: ``DEFAULT_THRESHOLD_N``, written again (tasks may not import the wrappers; a test checks)
    reserve_level_n: float = 20.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = as_float(getattr(self, f.name), f"reward_weights.{f.name}")
            if value < 0.0:
                raise ConfigError(f"reward_weights.{f.name}", f"must not be negative, got {value}")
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
                raise ConfigError(f"success.{f.name}", f"must be positive, got {value}")
            object.__setattr__(self, f.name, value)


@dataclass(frozen=True)
class Step:
    """What the task needs to know about the crane after a control step (floats, or
    arrays of the task's ``batch_shape``; ``payload_xy`` has a last axis of 2)."""

    payload_xy: Any
    payload_speed: Any
    swing: Any  #: largest segment deflection from the vertical [rad]
    swing_sq: Any  #: sum of the squared swing angles [rad^2]
    margin: Any  #: analytic force-angle margin [rad]
    bucked: Any
    wheel_lift: Any
    #: least holding-load reserve over the support edges [N] (inf: not known, no charge)
    reserve: Any = math.inf


def swing_measures(angles: tuple[Any, ...], xp: Any = math) -> tuple[Any, Any]:
    """Largest segment deflection from the vertical and the sum of squared swing angles,
    from (phi, theta[, phi2, theta2]) (each segment's deflection: ``cable_deflection``)."""
    deflections = [cable_deflection(angles[k], angles[k + 1], xp) for k in range(0, len(angles), 2)]
    swing = deflections[0] if len(deflections) == 1 else (max if xp is math else np.maximum)(*deflections)
    return swing, sum(a * a for a in angles)


class DeliveryTask:
    """Target sampling, reward, success and cost, for one episode (``batch_shape=()``)
    or a batch of N (``(N,)``: each entry is its own episode)."""

    def __init__(
        self,
        distance_range: tuple[float, float],
        weights: RewardWeights,
        success: SuccessCriteria,
        cost_margin: float,
        dt: float,
        batch_shape: tuple[int, ...] = (),
    ) -> None:
        self.distance_range = distance_range
        self.weights = weights
        self.success = success
        self.cost_margin = cost_margin
        self.dt = dt
        self.target = np.zeros((*batch_shape, 2))
        # one episode: plain floats (the PyBullet env's hot path); a batch: arrays
        self._distance: Any = np.zeros(batch_shape) if batch_shape else 0.0
        self._held: Any = np.zeros(batch_shape) if batch_shape else 0.0

    def reset(
        self,
        rng: np.random.Generator,
        payload_xy: Any,
        target: tuple[float, float] | None = None,
        index: int | tuple[()] = (),
    ) -> None:
        """Draw a target at a distance in ``distance_range`` and a uniform direction
        from the payload (or take ``target``, world x, y in m), for episode ``index``
        of the batch (``()``: the only one)."""
        if target is None:
            distance = rng.uniform(*self.distance_range)
            direction = rng.uniform(-math.pi, math.pi)
            target = (payload_xy[0] + distance * math.cos(direction), payload_xy[1] + distance * math.sin(direction))
        self.target[index] = np.asarray(target, dtype=float)
        if isinstance(index, tuple):  # the only episode
            self._distance, self._held = self.distance(payload_xy), 0.0
        else:
            self._distance[index], self._held[index] = self.distance(payload_xy, index), 0.0

    def distance(self, payload_xy: Any, index: Any = ...) -> Any:
        """Horizontal payload-to-target distance [m] (of the episodes ``index``)."""
        target = self.target[index]
        if target.ndim == 1:  # one episode
            return math.hypot(target[0] - payload_xy[0], target[1] - payload_xy[1])
        xy = np.asarray(payload_xy)
        return np.hypot(target[:, 0] - xy[..., 0], target[:, 1] - xy[..., 1])

    def evaluate(self, step: Step, action: np.ndarray, active: Any = True) -> tuple[dict[str, Any], Any]:
        """Reward terms (already weighted, summing to the reward) and whether delivered;
        episodes where ``active`` is False (a batch's just-reset ones) keep their state."""
        w, s = self.weights, self.success
        distance = self.distance(step.payload_xy)
        close = (distance < s.tolerance) & (step.payload_speed < s.max_speed) & (step.swing < s.max_swing)
        self._held = _where(active, _where(close, self._held + self.dt, 0.0), self._held)
        delivered = close & (self._held >= s.hold_time - 1e-9)
        effort = sum(action[..., k] * action[..., k] for k in range(action.shape[-1]))  # same order in a batch
        terms = {
            "progress": w.progress * (self._distance - distance),  # Phi = -distance, gamma = 1
            "success": _where(delivered, w.success, 0.0),
            "time": _where(True, -w.time, distance),  # the shape of distance
            "swing": -w.swing * step.swing_sq,
            "effort": -w.effort * effort,
            "bucking": _where(step.bucked, -w.bucking, 0.0),
            "distance": -w.distance * distance,
            "reserve": _where(True, -w.reserve * np.maximum(w.reserve_level_n - step.reserve, 0.0), distance),
        }
        self._distance = _where(active, distance, self._distance)
        return terms, delivered

    def cost(self, step: Step) -> dict[str, Any]:
        """Safety-Gymnasium style cost parts; ``cost`` = 1 on bucking or a margin below
        ``cost_margin`` (a single lifted wheel is reported as a part, not a cost)."""
        bucking = _where(step.bucked, 1.0, 0.0)
        low_margin = _where(step.margin < self.cost_margin, 1.0, 0.0)
        return {
            "cost": _where(step.bucked | (step.margin < self.cost_margin), 1.0, 0.0),
            "cost_bucking": bucking,
            "cost_low_margin": low_margin,
            "cost_wheel_lift": _where(step.wheel_lift, 1.0, 0.0),
        }


def _where(condition: Any, a: Any, b: Any) -> Any:
    """``a if condition else b`` for one episode's plain values, ``np.where`` for a batch
    (any of the three an array)."""
    if isinstance(condition, np.ndarray) or isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.where(condition, a, b)
    return a if condition else b
