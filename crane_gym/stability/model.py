"""The analytic stability model of one crane: geometry, D'Alembert wrench, margin."""

from __future__ import annotations

import math
from collections.abc import Sequence
from types import ModuleType
from typing import Any

import numpy as np

from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.stability.geometry import (
    AXIS_NAMES,
    Configuration,
    Vec3,
    body_masses,
    configuration,
    gravity_vector,
    support_polygon,
)
from crane_gym.stability.margin import MarginResult, axis_angles, axis_terms, reduce_angles, tip_over_axes
from crane_gym.stability.wrench import net_wrench

#: Largest payload [kg] the model accepts: far beyond any crane of these parameters
#: (its floats stay finite, so no silent NaN).
MAX_PAYLOAD_KG = 1e6


class StabilityModel:
    """Force-angle margin of a crane's state (model doc, sections 2-3).

    ``margin`` takes numpy inputs (any broadcastable shapes) and checks them;
    ``margin_scalar`` is the plain-float fast path for one state (a few microseconds).
    Angles in radians, masses in kg, accelerations in m/s^2 in the cart frame.

    >>> from crane_gym import CraneParams
    >>> model = StabilityModel(CraneParams())
    >>> round(math.degrees(model.margin_scalar(alpha=0.0, beta=math.pi / 2, m_p=1.0)), 2)
    7.28
    """

    axis_names: tuple[str, ...] = AXIS_NAMES

    def __init__(self, params: CraneParams, slope_pitch: float = 0.0, slope_roll: float = 0.0) -> None:
        self.params = params
        self.support = support_polygon(params)
        self.axes = tip_over_axes(self.support)
        self.gravity = gravity_vector(params, slope_pitch, slope_roll)
        # span of each axis: the distance from it to the farthest support point
        self.spans = tuple(
            max(abs(a[0] * (pt[1] - q[1]) - a[1] * (pt[0] - q[0])) for pt in self.support) for a, q in self.axes
        )

    def configuration(
        self,
        alpha: Any,
        beta: Any,
        phi: Any = 0.0,
        theta: Any = 0.0,
        phi2: Any = 0.0,
        theta2: Any = 0.0,
        xp: ModuleType = np,
    ) -> Configuration:
        return configuration(self.params, alpha, beta, phi, theta, phi2, theta2, xp)

    def evaluate(
        self, config: Configuration, m_p: Any, accelerations: Sequence[Vec3] | None = None, xp: ModuleType = np
    ) -> MarginResult:
        """Margin of a configuration carrying payload ``m_p`` with the bodies
        accelerating by ``accelerations`` (D'Alembert; ``None``: at rest)."""
        masses = body_masses(self.params, m_p)
        p_c, f_r, n_r = net_wrench(masses, config.positions, self.gravity, accelerations)
        return reduce_angles(axis_angles(self.axes, p_c, f_r, n_r, xp), xp)

    def axis_terms(
        self, config: Configuration, m_p: Any, accelerations: Sequence[Vec3] | None = None
    ) -> list[tuple[Any, Any]]:
        """Per axis, (holding moment [N m], denominator) of theta_i (``margin.axis_terms``)."""
        masses = body_masses(self.params, m_p)
        return axis_terms(self.axes, *net_wrench(masses, config.positions, self.gravity, accelerations))

    def holding_loads(self, config: Configuration, m_p: Any, accelerations: Sequence[Vec3] | None = None) -> list[Any]:
        """Per axis, the load [N] the support points away from it carry: the moment that
        holds the crane against tipping about the axis (the numerator of theta_i) over the
        axis's span (b_c for the sides, l_c for front and rear). Zero exactly when theta_i
        is: a quasi-static wheel-load reserve (on four wheels, the far pair's load)."""
        return [
            num / span for (num, _), span in zip(self.axis_terms(config, m_p, accelerations), self.spans, strict=True)
        ]

    def margin(
        self,
        alpha: Any,
        beta: Any,
        m_p: Any,
        phi: Any = 0.0,
        theta: Any = 0.0,
        phi2: Any = 0.0,
        theta2: Any = 0.0,
        accelerations: Sequence[Vec3] | None = None,
    ) -> MarginResult:
        """Vectorized margin; raises ValueError naming a non-finite or negative input."""
        named = {"alpha": alpha, "beta": beta, "phi": phi, "theta": theta, "phi2": phi2, "theta2": theta2, "m_p": m_p}
        arrays = {k: np.asarray(v, dtype=float) for k, v in named.items()}
        for k, v in arrays.items():
            if not np.all(np.isfinite(v)):
                raise UserError(f"{k}: must be finite")
        if np.any(arrays["m_p"] < 0.0):
            raise UserError("m_p: payload mass must not be negative")
        if np.any(arrays["m_p"] > MAX_PAYLOAD_KG):
            raise UserError(f"m_p: payload mass above {MAX_PAYLOAD_KG:g} kg (no crane of this model carries it)")
        a = arrays
        config = self.configuration(a["alpha"], a["beta"], a["phi"], a["theta"], a["phi2"], a["theta2"])
        return self.evaluate(config, a["m_p"], accelerations)

    def margin_scalar(
        self,
        alpha: float,
        beta: float,
        m_p: float,
        phi: float = 0.0,
        theta: float = 0.0,
        phi2: float = 0.0,
        theta2: float = 0.0,
        accelerations: Sequence[Vec3] | None = None,
    ) -> float:
        """theta* [rad] for one state in plain floats (the same formulas as ``margin``)."""
        if not (0.0 <= m_p <= MAX_PAYLOAD_KG and math.isfinite(alpha + beta + phi + theta + phi2 + theta2)):
            raise UserError(f"non-finite angle or invalid payload mass m_p = {m_p}")
        config = configuration(self.params, alpha, beta, phi, theta, phi2, theta2, math)
        masses = body_masses(self.params, m_p)
        p_c, f_r, n_r = net_wrench(masses, config.positions, self.gravity, accelerations)
        return min(axis_angles(self.axes, p_c, f_r, n_r, math))
