"""Crane parameters: the lab apparatus of the model doc (its Table 1), SI units.

Symbols follow ``shared/docs/crane-model.md``, section 1. The set is frozen and
validated on construction; every error names the field.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from crane_gym.configio import ConfigError, as_choice, as_float, load, reject_unknown

Pendulum = Literal["single", "double"]
PENDULUMS: tuple[str, ...] = ("single", "double")

#: Lightest payload accepted [kg] (a milligram: far below any real one).
MIN_PAYLOAD_KG = 1e-6
#: Shortest cable accepted [m]. Below it the pendulum period (0.45 s) nears the
#: control period and the swing model stops meaning anything.
MIN_CABLE_LENGTH = 0.05


@dataclass(frozen=True)
class CraneParams:
    """Geometry, masses and contact constants of a mobile boom crane.

    Cart frame: x forward, y left, z up, origin on the ground under the cart's
    geometric centre (model doc, section 2).
    """

    m_c: float = 24.9  #: cart mass [kg]
    m_b: float = 8.0  #: boom mass [kg]
    l_c: float = 1.10  #: wheel base, longitudinal wheel separation [m]
    b_c: float = 0.70  #: track, lateral wheel separation [m]
    l_a: float = 0.30  #: slew axis ahead of the cart's geometric centre [m]
    l_a2: float = 0.28  #: boom foot (luff pivot) from the slew axis, radially [m]
    h: float = 0.14  #: boom foot above the cart centre [m]
    l_b: float = 1.70  #: boom length [m]
    l_bcom: float = 0.80  #: boom centre of mass from the boom foot [m]
    l_com: float = 0.12  #: cart centre of mass ahead of the cart centre [m]
    b_com: float = 0.0  #: cart centre of mass left of the cart centre [m]
    r: float = 0.14  #: wheel radius; the cart centre is 2 r above ground [m]
    l: float = 1.0  #: cable length, boom tip to payload (double: l1 + l2) [m]
    pendulum: Pendulum = "single"  #: "single" (point payload) or "double" (hook + payload)
    m1: float = 1.0  #: hook mass, double pendulum only [kg]
    l1: float = 0.5  #: upper segment, boom tip to hook, double pendulum only [m]
    stiff: float = 250_000.0  #: tyre spring per wheel [N/m]
    damp: float = 1_000.0  #: tyre damper per wheel [N s/m]
    gamma_max: float = 0.35  #: maximum steering angle [rad]
    g: float = 9.81  #: gravitational acceleration [m/s^2]

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name != "pendulum":
                object.__setattr__(self, f.name, as_float(getattr(self, f.name), f.name))
        as_choice(self.pendulum, "pendulum", PENDULUMS)
        self._check_ranges()

    def _check_ranges(self) -> None:
        positive = ("m_c", "m_b", "l_c", "b_c", "l_b", "l_bcom", "r", "m1", "stiff", "g")
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ConfigError(name, f"must be positive, got {getattr(self, name)}")
        for name in ("l_a2", "damp"):
            if getattr(self, name) < 0.0:
                raise ConfigError(name, f"must not be negative, got {getattr(self, name)}")
        if self.l_bcom > self.l_b:
            raise ConfigError(
                "l_bcom", f"boom centre of mass {self.l_bcom} m lies beyond the boom tip (l_b = {self.l_b} m)"
            )
        if abs(self.l_com) >= self.l_c / 2:
            raise ConfigError(
                "l_com",
                f"cart centre of mass {self.l_com} m lies outside the wheel base (|l_com| < l_c/2 = {self.l_c / 2} m)",
            )
        if abs(self.b_com) >= self.b_c / 2:
            raise ConfigError(
                "b_com",
                f"cart centre of mass {self.b_com} m lies outside the track (|b_com| < b_c/2 = {self.b_c / 2} m)",
            )
        if abs(self.l_a) >= self.l_c / 2:
            raise ConfigError("l_a", f"slew axis {self.l_a} m lies outside the cart (|l_a| < l_c/2 = {self.l_c / 2} m)")
        if self.l_a2 > min(self.l_c, self.b_c) / 2:
            raise ConfigError(
                "l_a2",
                f"boom foot radius {self.l_a2} m reaches outside the cart (l_a2 <= min(l_c, b_c)/2 = {min(self.l_c, self.b_c) / 2} m)",
            )
        if 2 * self.r + self.h <= 0.0:
            raise ConfigError("h", f"boom foot below the ground (2 r + h = {2 * self.r + self.h} m)")
        if self.l < MIN_CABLE_LENGTH:
            raise ConfigError("l", f"cable too short: {self.l} m < {MIN_CABLE_LENGTH} m")
        if self.pendulum == "double" and not 0.0 < self.l1 < self.l:
            raise ConfigError("l1", f"hook segment must satisfy 0 < l1 < l = {self.l} m, got {self.l1} m")
        if not 0.0 < self.gamma_max < math.pi / 2:
            raise ConfigError("gamma_max", f"must lie in (0, pi/2) rad, got {self.gamma_max}")
        sag = self.tyre_sag(0.0)
        if sag >= self.r:
            raise ConfigError(
                "stiff",
                f"the crane's weight would press the tyre springs {sag:.3g} m, more than the wheel radius r = {self.r} m "
                "(masses too large or springs too soft for this crane)",
            )

    def tyre_sag(self, m_p: float) -> float:
        """How far the crane with payload ``m_p`` [kg] presses its four tyre springs at
        rest [m]: (m_c + m_b [+ m1] + m_p) g / (4 stiff)."""
        return (self.m_c + self.m_b + (self.m1 if self.is_double else 0.0) + m_p) * self.g / (4.0 * self.stiff)

    def check_payload_mass(self, mass: Any, field: str = "payload_mass") -> None:
        """A ConfigError naming ``field`` unless every ``mass`` [kg] is finite, at least
        ``MIN_PAYLOAD_KG`` (far lighter ones turn the simulation's state to NaN) and
        light enough that the crane with it does not press its tyre springs by the wheel
        radius r or more (``tyre_sag`` < r)."""
        m = np.asarray(mass, dtype=float)
        if not (np.all(np.isfinite(m)) and np.all(m >= MIN_PAYLOAD_KG)):
            raise ConfigError(field, f"must be a number of kg of at least {MIN_PAYLOAD_KG:g}, got {mass!r}")
        heaviest = float(m.max())
        sag = self.tyre_sag(heaviest)
        if sag >= self.r:
            raise ConfigError(
                field, f"{heaviest:g} kg would press the tyre springs {sag:.3g} m, beyond the wheel radius {self.r} m"
            )

    @property
    def l2(self) -> float:
        """Lower segment, hook to payload [m] (double pendulum)."""
        return self.l - self.l1

    @property
    def is_double(self) -> bool:
        return self.pendulum == "double"

    def replace(self, **changes: Any) -> CraneParams:
        """A copy with some fields changed (validated again)."""
        reject_unknown(changes, self.field_names(), "CraneParams")
        return dataclasses.replace(self, **changes)

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "crane") -> CraneParams:
        """Build from a mapping; unknown keys are rejected, missing ones take the defaults."""
        reject_unknown(data, cls.field_names(), where)
        return cls(**data)

    @classmethod
    def from_yaml(cls, path: str | Path) -> CraneParams:
        """Load ``configs/crane/*.yaml`` (``yaml.safe_load``; unknown keys rejected)."""
        return load(cls, path)
