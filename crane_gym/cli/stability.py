"""``margin``, ``max-payload``, ``chart``, ``charts``: the analytic stability model."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from crane_gym.cli.common import add_crane_args, angle, crane, emit, footer
from crane_gym.errors import UserError
from crane_gym.stability import StabilityModel, make_motion, max_payload, worst_beta_max_payload
from crane_gym.stability.geometry import AXIS_NAMES
from crane_gym.stability.load_chart import KINDS, ChartSpec, CurveSpec, load_chart_specs
from crane_gym.stability.pseudo_dynamic import MOTIONS

DEFAULT_CHART_CONFIG = Path("configs/charts/thesis.yaml")


def cmd_margin(args: argparse.Namespace) -> None:
    if not (math.isfinite(args.payload) and args.payload >= 0.0):
        raise UserError(f"--payload: must be a non-negative mass in kg, got {args.payload}")
    alpha, beta = angle(args.alpha, "--alpha", 0.0, 90.0), angle(args.beta, "--beta")
    swing = [angle(getattr(args, k), f"--{k}", -89.0, 89.0) for k in ("phi", "theta", "phi2", "theta2")]
    model = StabilityModel(
        crane(args),
        angle(args.slope_pitch, "--slope-pitch", -45, 45),
        angle(args.slope_roll, "--slope-roll", -45, 45),
    )
    res = model.margin(alpha, beta, args.payload, *swing)
    k = int(res.critical_axis)
    data = {
        "margin_deg": math.degrees(float(res.margin)),
        "axis_angles_deg": [math.degrees(float(a)) for a in res.axis_angles],
        "critical_axis": k,
        "axis_names": list(AXIS_NAMES),
        "critical_axis_name": AXIS_NAMES[k],
    }
    state = "stable" if data["margin_deg"] > 0 else "TIPS"
    emit(args, data, f"margin {data['margin_deg']:.2f} deg ({state}); critical axis {k} ({AXIS_NAMES[k]})")


def cmd_max_payload(args: argparse.Namespace) -> None:
    motion = make_motion(args.motion, args.accel, args.speed, args.steer, args.rate)
    model = StabilityModel(crane(args))
    alpha = angle(args.alpha, "--alpha", 0.0, 90.0)
    if args.worst_beta:
        res = worst_beta_max_payload(model, alpha, motion)
    elif args.beta is None:
        raise UserError("--beta: required unless --worst-beta is given")
    else:
        res = max_payload(model, alpha, angle(args.beta, "--beta"), motion)
    k = int(res.critical_axis)
    data = {
        "max_payload_kg": float(res.max_payload_kg),
        "swing_rad": {"phi": float(res.phi), "theta": float(res.theta)},
        "capped": bool(res.capped),
        "critical_axis": k,
        "critical_axis_name": AXIS_NAMES[k],
        "alpha_deg": args.alpha,
        "beta_deg": math.degrees(float(res.beta)),
        "motion": args.motion,
        "pendulum": model.params.pendulum,
    }
    cap = " (cap: the crane never tips)" if data["capped"] else ""
    text = (
        f"max payload {data['max_payload_kg']:.3f} kg{cap}; tips about axis {k} ({AXIS_NAMES[k]}); "
        f"swing phi {data['swing_rad']['phi']:.4f} rad, theta {data['swing_rad']['theta']:.4f} rad"
    )
    emit(args, data, text)


def parse_case(text: str) -> tuple[str, dict[str, float]]:
    """'circular:speed=2,steer=0.2' -> ('circular', {'speed': 2.0, 'steer': 0.2})."""
    name, _, rest = text.partition(":")
    values = {}
    for item in filter(None, rest.split(",")):
        key, sep, value = item.partition("=")
        try:
            values[key.strip()] = float(value)
        except ValueError:
            raise UserError(f"--case {text!r}: expected motion[:key=value,...]") from None
        if not sep:
            raise UserError(f"--case {text!r}: expected motion[:key=value,...]")
    return name, values


def cmd_chart(args: argparse.Namespace) -> None:
    from crane_gym.experiments.charts import write_chart

    for a in args.alpha:
        angle(a, "--alpha", 0.0, 90.0)
    if args.beta is not None:
        angle(args.beta, "--beta")
    if not (math.isfinite(args.max_kg) and args.max_kg > 0.0):
        raise UserError(f"--max-kg: must be a positive number of kg, got {args.max_kg}")
    curves = []
    for case in args.case:
        name, values = parse_case(case)
        motion = make_motion(name, **values)
        if args.kind == "polar":
            curves += [CurveSpec(f"{case}, alpha {a:g}°", motion, alpha_deg=a) for a in args.alpha]
        else:
            curves.append(CurveSpec(case, motion, beta_deg=args.beta))
    params = crane(args)
    spec = ChartSpec(
        Path(args.out).stem, args.kind, args.title or Path(args.out).stem, params.pendulum, tuple(curves), args.max_kg
    )
    print(f"wrote {write_chart(params, spec, Path(args.out), footer=footer(args))}")


def cmd_charts(args: argparse.Namespace) -> None:
    from crane_gym.experiments.charts import write_all_charts

    specs = load_chart_specs(args.config)
    for path in write_all_charts(crane(args), specs, Path(args.out_dir), Path(args.config)):
        print(f"wrote {path}")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("margin", help="static force-angle margin of one configuration")
    p.add_argument("--alpha", type=float, required=True, help="luff angle [deg]")
    p.add_argument("--beta", type=float, required=True, help="slew angle [deg], 0 = front, 90 = left")
    p.add_argument("--payload", type=float, required=True, help="payload mass [kg]")
    for k, what in (("phi", "longitudinal swing"), ("theta", "lateral swing")):
        p.add_argument(f"--{k}", type=float, default=0.0, help=f"{what} of the (upper) cable [deg]")
        p.add_argument(f"--{k}2", type=float, default=0.0, help=f"{what} of the lower segment, double pendulum [deg]")
    p.add_argument("--slope-pitch", type=float, default=0.0, help="ground slope, front up [deg]")
    p.add_argument("--slope-roll", type=float, default=0.0, help="ground slope, left side up [deg]")
    add_crane_args(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_margin)

    p = sub.add_parser("max-payload", help="maximum payload, static or pseudo-dynamic")
    p.add_argument("--alpha", type=float, required=True, help="luff angle [deg]")
    p.add_argument("--beta", type=float, help="slew angle [deg]")
    p.add_argument("--worst-beta", action="store_true", help="worst of beta = 0, 90, 270 deg")
    p.add_argument("--motion", choices=MOTIONS, default="static")
    p.add_argument("--accel", type=float, help="straight: bang-coast-bang acceleration [m/s^2]")
    p.add_argument("--speed", type=float, help="circular: speed [m/s]")
    p.add_argument("--steer", type=float, help="circular: steering angle [rad] (default gamma_max)")
    p.add_argument("--rate", type=float, help="slew rate, or luffing rate magnitude [rad/s]")
    add_crane_args(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_max_payload)

    p = sub.add_parser("chart", help="one load chart from command-line cases")
    p.add_argument("--kind", choices=KINDS, default="polar", help="polar: over beta; alpha: over luff angle")
    p.add_argument("--alpha", type=float, nargs="+", default=[0.0], help="polar: luff angle(s) [deg]")
    p.add_argument("--beta", type=float, help="alpha charts: slew angle [deg] (default: worst of 0/90/270)")
    p.add_argument("--case", action="append", required=True, help="motion[:key=value,...], e.g. circular:speed=2")
    p.add_argument("--max-kg", type=float, default=10.0, help="payload axis limit [kg]")
    p.add_argument("--title")
    p.add_argument("--out", required=True, metavar="FILE.png")
    add_crane_args(p)
    p.set_defaults(func=cmd_chart)

    p = sub.add_parser("charts", help="every chart of a config (regenerates results/charts)")
    p.add_argument("--config", default=str(DEFAULT_CHART_CONFIG))
    p.add_argument("--out-dir", default="results/charts")
    add_crane_args(p)
    p.set_defaults(func=cmd_charts)
