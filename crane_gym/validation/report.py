"""The committed validation results: charts of predicted lines and simulated points.

Config (``configs/validation/*.yaml``): ``charts:`` a list of mappings with ``name``,
``kind`` (polar: over beta; alpha: over luff angle), ``title``, ``pendulum``,
``max_kg``, ``sweep_deg`` (the simulated betas or alphas) and ``curves``, each with
``label``, ``motion``, the manoeuvre magnitudes (``accel``, ``speed``, ``rate``) and
``alpha_deg`` (polar) or ``beta_deg`` (alpha charts: the slew start for ``slew``,
whose prediction is the worst of beta 0/90/270).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from crane_gym.configio import ConfigError, as_choice, as_float, load_mapping, reject_unknown
from crane_gym.fileio import write_text
from crane_gym.params import PENDULUMS, CraneParams
from crane_gym.plotting import plot_load_chart
from crane_gym.stability.load_chart import KINDS, ChartSpec, CurveSpec, compute_curve
from crane_gym.validation.cases import Case, Outcome, as_json, evaluate_all, sweep

_CURVE_KEYS = ("label", "motion", "accel", "speed", "rate")


@dataclass(frozen=True)
class ValidationChart:
    name: str
    kind: str
    title: str
    pendulum: str
    max_kg: float
    sweep_deg: tuple[float, ...]
    curves: tuple[tuple[str, Case], ...]  #: (label, case at the first sweep value)

    def cases(self) -> list[list[Case]]:
        return [sweep(case, self.sweep_deg) for _, case in self.curves]

    def chart_spec(self) -> ChartSpec:
        """The analytic lines: the same motions, as load-chart curves."""
        curves = []
        for label, case in self.curves:
            if self.kind == "polar":
                curves.append(CurveSpec(label, case.analytic_motion(), alpha_deg=case.alpha_deg))
            else:
                beta = None if case.motion == "slew" else case.beta_deg
                curves.append(CurveSpec(label, case.analytic_motion(), beta_deg=beta))
        return ChartSpec(self.name, self.kind, self.title, self.pendulum, tuple(curves), self.max_kg)


def _parse_curve(data: Any, kind: str, pendulum: str, first: float, where: str) -> tuple[str, Case]:
    if not isinstance(data, dict):
        raise ConfigError(where, "each curve must be a mapping")
    angle_key = "alpha_deg" if kind == "polar" else "beta_deg"
    reject_unknown(data, (*_CURVE_KEYS, angle_key), where)
    for key in ("motion", angle_key):
        if key not in data:
            raise ConfigError(f"{where}.{key}", "required")
    values = {k: as_float(data[k], f"{where}.{k}") for k in ("accel", "speed", "rate") if k in data}
    angle = as_float(data[angle_key], f"{where}.{angle_key}")
    alpha, beta = (angle, first) if kind == "polar" else (first, angle)
    try:
        case = Case(str(data["motion"]), alpha, beta, pendulum, **values)
    except ValueError as exc:
        raise ConfigError(where, str(exc)) from exc
    return str(data.get("label", data["motion"])), case


def load_validation_specs(path: str | Path) -> tuple[ValidationChart, ...]:
    data = load_mapping(path)
    reject_unknown(data, ("charts",), str(path))
    charts = data.get("charts")
    if not isinstance(charts, list) or not charts:
        raise ConfigError(f"{path}.charts", "must be a non-empty list")
    out = []
    for i, c in enumerate(charts):
        where = f"charts[{i}]"
        if not isinstance(c, dict):
            raise ConfigError(where, "each chart must be a mapping")
        reject_unknown(c, ("name", "kind", "title", "pendulum", "max_kg", "sweep_deg", "curves"), where)
        for key in ("name", "kind", "max_kg", "sweep_deg", "curves"):
            if key not in c:
                raise ConfigError(f"{where}.{key}", "required")
        kind = as_choice(c["kind"], f"{where}.kind", KINDS)
        pendulum = as_choice(c.get("pendulum", "single"), f"{where}.pendulum", PENDULUMS)
        if not isinstance(c["sweep_deg"], list) or not c["sweep_deg"]:
            raise ConfigError(f"{where}.sweep_deg", "must be a non-empty list of angles")
        values = tuple(as_float(v, f"{where}.sweep_deg") for v in c["sweep_deg"])
        curves = tuple(
            _parse_curve(cu, kind, pendulum, values[0], f"{where}.curves[{k}]") for k, cu in enumerate(c["curves"])
        )
        title = str(c.get("title", c["name"]))
        out.append(
            ValidationChart(
                str(c["name"]), kind, title, pendulum, as_float(c["max_kg"], f"{where}.max_kg"), values, curves
            )
        )
    return tuple(out)


def run_cases(params: CraneParams, charts: tuple[ValidationChart, ...], workers: int = 2) -> dict[Case, Outcome]:
    """Evaluate every distinct case of the charts once."""
    unique = list(dict.fromkeys(case for chart in charts for curve in chart.cases() for case in curve))
    return dict(zip(unique, evaluate_all(unique, params, workers), strict=True))


def plot_validation_chart(
    params: CraneParams, chart: ValidationChart, results: dict[Case, Outcome], out: Path, command: str
) -> Path:
    spec = chart.chart_spec()
    lines = [compute_curve(params, spec, c) for c in spec.curves]
    points = []
    for cases in chart.cases():
        outs = [results[c] for c in cases]
        points.append(np.column_stack([[_angle(chart, o) for o in outs], [o.simulated_kg for o in outs]]))
    titled = replace(spec, title=f"{spec.title}\nlines: analytic prediction, dots: PyBullet simulation")
    return plot_load_chart(titled, lines, out, footer=command, points=points)


def _angle(chart: ValidationChart, o: Outcome) -> float:
    return o.beta_deg if chart.kind == "polar" else o.alpha_deg


def write_validation(
    params: CraneParams, charts: tuple[ValidationChart, ...], out_dir: Path, command: str, workers: int = 2
) -> list[Path]:
    """Run every distinct case once, then write the charts, ``validation.json`` and ``summary.md``."""
    results = run_cases(params, charts, workers)
    out_dir.mkdir(parents=True, exist_ok=True)
    written, rows, everything = [], [], []
    for chart in charts:
        written.append(plot_validation_chart(params, chart, results, out_dir / f"{chart.name}.png", command))
        for (label, _), cases in zip(chart.curves, chart.cases(), strict=True):
            for o in (results[c] for c in cases):
                ratio = o.simulated_kg / o.predicted_kg if o.predicted_kg > 0 else float("nan")
                rows.append(
                    f"| {chart.name} | {label} | {_angle(chart, o):g} | {o.predicted_kg:.2f} | {o.simulated_kg:.2f} | {ratio:.2f} |"
                )
                everything.append({"chart": chart.name, "curve": label, **as_json([o])["cases"][0]})
    write_text(out_dir / "validation.json", json.dumps({"command": command, "cases": everything}, indent=1) + "\n")
    header = [
        "# Validation summary",
        "",
        f"Generated by `{command}`. Max payload in kg; ratio = simulated / predicted",
        "(above 1: the analytic prediction is conservative; below 1: it over-estimates stability).",
        "",
        "| chart | curve | angle [deg] | predicted | simulated | ratio |",
        "|---|---|---|---|---|---|",
    ]
    write_text(out_dir / "summary.md", "\n".join(header + rows) + "\n")
    return [*written, out_dir / "validation.json", out_dir / "summary.md"]


#: Simulated sweep [deg] where a single validation case leaves the swept angle out.
POLAR_SWEEP = tuple(range(0, 360, 30))
ALPHA_SWEEP = tuple(range(0, 81, 10))


def case_chart(
    params: CraneParams,
    motion: str,
    alpha: float | None = None,
    beta: float | None = None,
    accel: float | None = None,
    speed: float | None = None,
    rate: float | None = None,
    max_kg: float = 10.0,
) -> ValidationChart:
    """The chart of one motion (``crane-gym validate``): static, straight and circular
    over beta (``POLAR_SWEEP``, at luff ``alpha``, default 0) unless ``beta`` is given;
    slew and luff over alpha (``ALPHA_SWEEP``, from slew 0 / luff start 90 deg) unless
    ``alpha`` is given. Angles in degrees."""
    polar = motion in ("static", "straight", "circular")
    if alpha is None and polar:
        alpha = 0.0
    if beta is None and not polar:
        beta = {"slew": 0.0, "luff": 90.0}[motion]
    swept = POLAR_SWEEP if polar and beta is None else ALPHA_SWEEP if alpha is None else None
    template = Case(
        motion,
        alpha if alpha is not None else 0.0,
        beta if beta is not None else 0.0,
        params.pendulum,
        accel,
        speed,
        rate,
    )
    values = swept or ((template.beta_deg,) if polar else (template.alpha_deg,))
    label = f"{motion} " + ", ".join(
        f"{k} {getattr(template, k)}" for k in ("accel", "speed", "rate") if getattr(template, k) is not None
    )
    first = template if polar else replace(template, alpha_deg=float(values[0]))
    return ValidationChart(
        motion,
        "polar" if polar else "alpha",
        label,
        params.pendulum,
        max_kg,
        tuple(float(v) for v in values),
        ((label, first),),
    )
