"""Starting states of the delivery task: payload mass and crane pose, drawn from an
episode's generator (one logic for the PyBullet env and the fast vector env)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from crane_gym.errors import UserError
from crane_gym.stability import StabilityModel

#: Reset options a caller may set (the rest is drawn from the episode's generator).
RESET_OPTIONS = ("payload_mass", "alpha", "beta", "heading", "target")
#: Draws of a start pose before giving up on the conditions.
MAX_DRAWS = 1000


@dataclass(frozen=True)
class StartDistribution:
    """Payload mass uniform in ``payload_mass_range``; luff uniform in ``luff_range``,
    slew uniform in [-pi, pi), both redrawn until the static margin is at least
    ``margin`` [rad] and every support edge's static holding-load reserve at least
    ``reserve_n``; heading uniform in [-pi, pi)."""

    payload_mass_range: tuple[float, float]
    luff_range: tuple[float, float]
    margin: float
    reserve_n: float

    def sample(
        self, rng: np.random.Generator, model: StabilityModel, options: dict[str, Any]
    ) -> tuple[float, float, float, float]:
        """(payload mass [kg], alpha, beta, heading [rad]); ``options`` (keys of
        ``RESET_OPTIONS``) fix any of them, and given poses are used as they are."""
        mass = (
            float(options["payload_mass"])
            if "payload_mass" in options
            else float(rng.uniform(*self.payload_mass_range))
        )
        alpha, beta = self._pose(rng, model, mass, options)
        heading = float(options["heading"]) if "heading" in options else float(rng.uniform(-math.pi, math.pi))
        return mass, alpha, beta, heading

    def _pose(
        self, rng: np.random.Generator, model: StabilityModel, mass: float, options: dict[str, Any]
    ) -> tuple[float, float]:
        if "alpha" in options or "beta" in options:
            return float(options.get("alpha", self.luff_range[0])), float(options.get("beta", 0.0))
        for _ in range(MAX_DRAWS):
            alpha, beta = float(rng.uniform(*self.luff_range)), float(rng.uniform(-math.pi, math.pi))
            if model.margin_scalar(alpha, beta, mass) >= self.margin and (
                self.reserve_n == 0.0 or static_reserve(model, alpha, beta, mass) >= self.reserve_n
            ):
                return alpha, beta
        raise UserError(
            f"payload_mass_range: no start pose for {mass:.2f} kg meets start_margin_deg and start_reserve_n"
        )


def static_reserve(model: StabilityModel, alpha: float, beta: float, mass: float) -> float:
    """Least holding-load reserve [N] over the support edges, crane at rest."""
    return float(min(model.holding_loads(model.configuration(alpha, beta, xp=math), mass)))


def check_options(options: dict[str, Any] | None, scalar: bool = False) -> dict[str, Any]:
    """A copy of ``options``; a UserError naming an unknown key. With ``scalar`` (one
    env), each value must also be one finite number (``target``: two), converted to
    floats."""
    if options is not None and not isinstance(options, dict):
        raise UserError(f"options: expected a mapping, got {type(options).__name__}")
    options = dict(options or {})
    unknown = set(options) - set(RESET_OPTIONS)
    if unknown:
        raise UserError(f"options: unknown key {sorted(unknown)[0]!r} (allowed: {', '.join(RESET_OPTIONS)})")
    if scalar:
        for key, value in options.items():
            size = 2 if key == "target" else 1
            try:
                values = np.asarray(value, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                values = np.array([])
            if isinstance(value, (bool, str)) or values.size != size or not np.all(np.isfinite(values)):
                what = "two finite numbers (x, y) [m]" if key == "target" else "one finite number"
                raise UserError(f"options[{key!r}]: expected {what}, got {value!r}")
            options[key] = (float(values[0]), float(values[1])) if key == "target" else float(values[0])
    return options
