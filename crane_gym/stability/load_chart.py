"""Load charts: maximum payload over slew angle (polar) or over luff angle.

A chart is described by a :class:`ChartSpec` (from YAML, ``configs/charts/*.yaml``,
or built by the CLI) holding curves, each a motion at a fixed luff angle (polar
charts) or at a fixed or worst-case slew angle (``kind: alpha`` charts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from crane_gym.configio import ConfigError, as_choice, as_float, load_mapping, reject_unknown
from crane_gym.params import PENDULUMS, CraneParams
from crane_gym.stability.max_payload import MaxPayload, max_payload, worst_beta_max_payload
from crane_gym.stability.model import StabilityModel
from crane_gym.stability.pseudo_dynamic import Motion, make_motion

KINDS = ("polar", "alpha")
_MOTION_KEYS = ("accel", "speed", "steer", "rate")


@dataclass(frozen=True)
class CurveSpec:
    """One curve: ``motion`` at ``alpha_deg`` (polar) or ``beta_deg`` (alpha charts;
    ``None`` means the worst of 0/90/270 deg)."""

    label: str
    motion: Motion
    alpha_deg: float | None = None
    beta_deg: float | None = None


@dataclass(frozen=True)
class ChartSpec:
    name: str
    kind: str
    title: str
    pendulum: str
    curves: tuple[CurveSpec, ...]
    max_kg: float  #: upper limit of the payload axis
    step_deg: float = 1.0  #: resolution of the swept angle


@dataclass(frozen=True)
class Curve:
    spec: CurveSpec
    angle_deg: np.ndarray  #: beta (polar) or alpha (alpha charts)
    result: MaxPayload


def parse_curve(data: Any, kind: str, where: str) -> CurveSpec:
    """A curve from a YAML mapping (keys: label, motion, accel, speed, steer, rate,
    alpha_deg for polar charts, beta_deg for alpha charts: a number or "worst")."""
    if not isinstance(data, dict):
        raise ConfigError(where, "each curve must be a mapping")
    angle_key = "alpha_deg" if kind == "polar" else "beta_deg"
    reject_unknown(data, ("label", "motion", angle_key, *_MOTION_KEYS), where)
    if "motion" not in data:
        raise ConfigError(f"{where}.motion", "required")
    if angle_key not in data:
        raise ConfigError(f"{where}.{angle_key}", "required")
    motion = make_motion(str(data["motion"]), **{k: data[k] for k in _MOTION_KEYS if k in data})
    label = str(data.get("label", data["motion"]))
    if kind == "polar":
        return CurveSpec(label, motion, alpha_deg=as_float(data[angle_key], f"{where}.alpha_deg"))
    beta = data[angle_key]
    return CurveSpec(label, motion, beta_deg=None if beta == "worst" else as_float(beta, f"{where}.beta_deg"))


def parse_chart(data: Any, where: str) -> ChartSpec:
    if not isinstance(data, dict):
        raise ConfigError(where, "each chart must be a mapping")
    reject_unknown(data, ("name", "kind", "title", "pendulum", "curves", "max_kg", "step_deg"), where)
    for key in ("name", "kind", "curves", "max_kg"):
        if key not in data:
            raise ConfigError(f"{where}.{key}", "required")
    kind = as_choice(data["kind"], f"{where}.kind", KINDS)
    curves = data["curves"]
    if not isinstance(curves, list) or not curves:
        raise ConfigError(f"{where}.curves", "must be a non-empty list")
    step = as_float(data.get("step_deg", 1.0), f"{where}.step_deg")
    max_kg = as_float(data["max_kg"], f"{where}.max_kg")
    if not 0.0 < step <= 10.0 or max_kg <= 0.0:
        raise ConfigError(where, "step_deg must lie in (0, 10] and max_kg be positive")
    return ChartSpec(
        name=str(data["name"]),
        kind=kind,
        title=str(data.get("title", data["name"])),
        pendulum=as_choice(data.get("pendulum", "single"), f"{where}.pendulum", PENDULUMS),
        curves=tuple(parse_curve(c, kind, f"{where}.curves[{i}]") for i, c in enumerate(curves)),
        max_kg=max_kg,
        step_deg=step,
    )


def load_chart_specs(path: str | Path) -> tuple[ChartSpec, ...]:
    """Read a chart config: ``charts:`` a list of chart mappings."""
    data = load_mapping(path)
    reject_unknown(data, ("charts",), str(path))
    charts = data.get("charts")
    if not isinstance(charts, list) or not charts:
        raise ConfigError(f"{path}.charts", "must be a non-empty list")
    specs = tuple(parse_chart(c, f"charts[{i}]") for i, c in enumerate(charts))
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ConfigError(f"{path}.charts", "chart names must be unique")
    return specs


def compute_curve(params: CraneParams, chart: ChartSpec, curve: CurveSpec) -> Curve:
    """Sweep beta over 0..360 deg (polar) or alpha over 0..80 deg (alpha charts)."""
    model = StabilityModel(params.replace(pendulum=chart.pendulum))
    if chart.kind == "polar":
        betas = np.arange(0.0, 360.0 + chart.step_deg / 2, chart.step_deg)
        result = max_payload(model, math.radians(curve.alpha_deg), np.radians(betas), curve.motion)
        return Curve(curve, betas, result)
    alphas = np.arange(0.0, 80.0 + chart.step_deg / 2, chart.step_deg)
    if curve.beta_deg is None:
        result = worst_beta_max_payload(model, np.radians(alphas), curve.motion)
    else:
        result = max_payload(model, np.radians(alphas), math.radians(curve.beta_deg), curve.motion)
    return Curve(curve, alphas, result)
