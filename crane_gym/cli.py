"""``crane-gym`` command line: parse, call the library, print.

Degrees at the command line, radians inside (except ``--steer`` [rad] and ``--rate``
[rad/s], as named). Bad arguments exit with code 2 and a one-line message.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from crane_gym.params import PENDULUMS, CraneParams
from crane_gym.stability import StabilityModel, make_motion, max_payload, worst_beta_max_payload
from crane_gym.stability.geometry import AXIS_NAMES
from crane_gym.stability.load_chart import KINDS, ChartSpec, CurveSpec, load_chart_specs
from crane_gym.stability.pseudo_dynamic import MOTIONS
from crane_gym.stability.swing import bang_coast_bang_timed_swing

DEFAULT_CHART_CONFIG = Path("configs/charts/thesis.yaml")


class CliError(Exception):
    """A bad argument: reported in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line instead of usage + message
        self.exit(2, f"{self.prog}: error: {message}\n")


def _crane(args: argparse.Namespace) -> CraneParams:
    params = CraneParams.from_yaml(args.crane) if args.crane else CraneParams()
    return params.replace(pendulum=args.pendulum) if args.pendulum else params


def _angle(value: float, name: str, lo: float = -math.inf, hi: float = math.inf) -> float:
    if not (math.isfinite(value) and lo <= value <= hi):
        raise CliError(f"{name}: must be finite and within [{lo:g}, {hi:g}] deg, got {value}")
    return math.radians(value)


def _print(args: argparse.Namespace, data: dict[str, Any], text: str) -> None:
    print(json.dumps(data) if args.json else text)


def cmd_margin(args: argparse.Namespace) -> None:
    if not (math.isfinite(args.payload) and args.payload >= 0.0):
        raise CliError(f"--payload: must be a non-negative mass in kg, got {args.payload}")
    alpha, beta = _angle(args.alpha, "--alpha", 0.0, 90.0), _angle(args.beta, "--beta")
    swing = [_angle(getattr(args, k), f"--{k}", -89.0, 89.0) for k in ("phi", "theta", "phi2", "theta2")]
    model = StabilityModel(
        _crane(args),
        _angle(args.slope_pitch, "--slope-pitch", -45, 45),
        _angle(args.slope_roll, "--slope-roll", -45, 45),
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
    _print(args, data, f"margin {data['margin_deg']:.2f} deg ({state}); critical axis {k} ({AXIS_NAMES[k]})")


def cmd_max_payload(args: argparse.Namespace) -> None:
    motion = make_motion(args.motion, args.accel, args.speed, args.steer, args.rate)
    model = StabilityModel(_crane(args))
    alpha = _angle(args.alpha, "--alpha", 0.0, 90.0)
    if args.worst_beta:
        res = worst_beta_max_payload(model, alpha, motion)
    elif args.beta is None:
        raise CliError("--beta: required unless --worst-beta is given")
    else:
        res = max_payload(model, alpha, _angle(args.beta, "--beta"), motion)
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
    text = f"max payload {data['max_payload_kg']:.3f} kg{cap}; tips about axis {k} ({AXIS_NAMES[k]}); swing phi {data['swing_rad']['phi']:.4f} rad, theta {data['swing_rad']['theta']:.4f} rad"
    _print(args, data, text)


def _parse_case(text: str) -> tuple[str, dict[str, float]]:
    """'circular:speed=2,steer=0.2' -> ('circular', {'speed': 2.0, 'steer': 0.2})."""
    name, _, rest = text.partition(":")
    values = {}
    for item in filter(None, rest.split(",")):
        key, sep, value = item.partition("=")
        try:
            values[key.strip()] = float(value)
        except ValueError:
            raise CliError(f"--case {text!r}: expected motion[:key=value,...]") from None
        if not sep:
            raise CliError(f"--case {text!r}: expected motion[:key=value,...]")
    return name, values


def cmd_chart(args: argparse.Namespace) -> None:
    from crane_gym.reports import write_chart

    curves = []
    for case in args.case:
        name, values = _parse_case(case)
        motion = make_motion(name, **values)
        if args.kind == "polar":
            curves += [CurveSpec(f"{case}, alpha {a:g}°", motion, alpha_deg=a) for a in args.alpha]
        else:
            curves.append(CurveSpec(case, motion, beta_deg=args.beta))
    pendulum = _crane(args).pendulum
    spec = ChartSpec(
        Path(args.out).stem, args.kind, args.title or Path(args.out).stem, pendulum, tuple(curves), args.max_kg
    )
    out = write_chart(_crane(args), spec, Path(args.out), footer="crane-gym chart " + " ".join(sys.argv[2:]))
    print(f"wrote {out}")


def cmd_charts(args: argparse.Namespace) -> None:
    from crane_gym.reports import write_all_charts

    specs = load_chart_specs(args.config)
    for path in write_all_charts(_crane(args), specs, Path(args.out_dir), Path(args.config)):
        print(f"wrote {path}")


#: Simulated sweep when the CLI leaves the swept angle out [deg].
POLAR_SWEEP = tuple(range(0, 360, 30))
ALPHA_SWEEP = tuple(range(0, 81, 10))


def cmd_validate(args: argparse.Namespace) -> None:
    from crane_gym.validation.cases import Case, max_swing
    from crane_gym.validation.report import ValidationChart, plot_validation_chart, run_cases

    params = _crane(args)
    if args.motion == "swing":
        if args.accel is None or args.speed is None:
            raise CliError("swing: --accel and --speed are required")
        if args.cable is not None:
            params = params.replace(l=args.cable)
        Case("straight", 30.0, 180.0, params.pendulum, accel=args.accel, speed=args.speed)  # validates the magnitudes
        swing = max_swing(params, args.accel, args.speed)
        linear = float(bang_coast_bang_timed_swing(args.accel, args.speed / args.accel, params.l, params.g))
        data = {"max_swing_rad": swing, "linear_prediction_rad": linear, "four_m_over_g_rad": 4 * args.accel / params.g}
        _print(
            args,
            data,
            f"max swing {swing:.4f} rad (linear pendulum, in-phase braking: {linear:.4f} rad; 4M/g = {data['four_m_over_g_rad']:.4f} rad)",
        )
        return
    polar = args.motion in ("static", "straight", "circular")
    alpha = args.alpha if args.alpha is not None else (0.0 if polar else None)
    beta = args.beta if args.beta is not None else (None if polar else {"slew": 0.0, "luff": 90.0}[args.motion])
    swept = POLAR_SWEEP if polar and beta is None else ALPHA_SWEEP if alpha is None else None
    template = Case(
        args.motion,
        alpha if alpha is not None else 0.0,
        beta if beta is not None else 0.0,
        params.pendulum,
        args.accel,
        args.speed,
        args.rate,
    )
    values = swept or ((template.beta_deg,) if polar else (template.alpha_deg,))
    label = f"{args.motion} " + ", ".join(
        f"{k} {getattr(template, k)}" for k in ("accel", "speed", "rate") if getattr(template, k) is not None
    )
    first = (
        template
        if polar
        else Case(args.motion, values[0], template.beta_deg, params.pendulum, args.accel, args.speed, args.rate)
    )
    chart = ValidationChart(
        args.motion,
        "polar" if polar else "alpha",
        label,
        params.pendulum,
        args.max_kg,
        tuple(float(v) for v in values),
        ((label, first),),
    )
    results = run_cases(params, (chart,), args.workers)
    outcomes = [results[c] for c in chart.cases()[0]]
    if args.out:
        plot_validation_chart(params, chart, results, Path(args.out), "crane-gym validate " + " ".join(sys.argv[2:]))
    data = {
        "cases": [
            {
                "alpha_deg": o.alpha_deg,
                "beta_deg": o.beta_deg,
                "predicted_kg": o.predicted_kg,
                "simulated_kg": o.simulated_kg,
            }
            for o in outcomes
        ]
    }
    text = "\n".join(
        f"alpha {o.alpha_deg:5.1f} deg  beta {o.beta_deg:6.1f} deg  predicted {o.predicted_kg:7.3f} kg  simulated {o.simulated_kg:7.3f} kg"
        for o in outcomes
    )
    _print(args, data, text)


def cmd_validate_all(args: argparse.Namespace) -> None:
    from crane_gym.validation.report import load_validation_specs, write_validation

    charts = load_validation_specs(args.config)
    command = (
        f"crane-gym validate-all --config {Path(args.config).as_posix()} --out-dir {Path(args.out_dir).as_posix()}"
    )
    for path in write_validation(_crane(args), charts, Path(args.out_dir), command, args.workers):
        print(f"wrote {path}")


def cmd_shield_eval(args: argparse.Namespace) -> None:
    from crane_gym.shield_eval import shield_eval
    from crane_gym.wrappers.shield import DEFAULT_THRESHOLD_N

    if args.episodes < 1 or args.workers < 1:
        raise CliError(f"--episodes and --workers: must be at least 1, got {args.episodes}, {args.workers}")
    mass = tuple(args.payload_mass) if args.payload_mass else None
    threshold = DEFAULT_THRESHOLD_N if args.threshold is None else args.threshold
    result = shield_eval(args.pendulum, args.policy, args.episodes, mass, threshold, args.seed, args.workers)
    text = "\n".join(f"{arm:14s} " + ", ".join(f"{k} {v}" for k, v in r.items()) for arm, r in result.items())
    _print(args, result, text)


def cmd_shield_eval_all(args: argparse.Namespace) -> None:
    from crane_gym.shield_eval import EvalConfig, evaluate_all, load_config

    cfg = load_config(EvalConfig, args.config)
    command = (
        f"crane-gym shield-eval-all --config {Path(args.config).as_posix()} --out-dir {Path(args.out_dir).as_posix()}"
    )
    for path in evaluate_all(cfg, Path(args.out_dir), command, args.workers):
        print(f"wrote {path}")


def cmd_shield_calibrate(args: argparse.Namespace) -> None:
    from crane_gym.shield_eval import CalibrationConfig, calibrate, load_config

    cfg = load_config(CalibrationConfig, args.config)
    result = calibrate(cfg, args.workers)
    result["command"] = f"crane-gym shield-calibrate --config {Path(args.config).as_posix()}" + (
        f" --out {Path(args.out).as_posix()}" if args.out else ""
    )
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    lines = [
        f"{t['threshold_n']:g} N: first bucking in episode {t['episodes']} of {t['of']}"
        if t["bucked"]
        else f"{t['threshold_n']:g} N: no bucking in {t['of']} episodes"
        for t in result["tried"]
    ]
    lines.append(f"chosen: {result['chosen_threshold_n']} N")
    lines += [f"held-out {cell}: {r}" for cell, r in result.get("held_out", {}).items()]
    _print(args, result, "\n".join(lines))


def cmd_record(args: argparse.Namespace) -> None:
    from crane_gym.recording import record

    if args.steps < 1 or args.width < 16 or args.height < 16:
        raise CliError("--steps must be >= 1 and --width, --height >= 16")
    result = record(args.env, args.policy, Path(args.out), args.seed, args.steps, args.width, args.height)
    print(
        json.dumps(result)
        if args.json
        else f"wrote {result['out']}: {result['steps']} steps, return {result['return']:.2f}, end: {result['end']}"
    )


def cmd_bench(args: argparse.Namespace) -> None:
    from crane_gym import bench

    states = args.states or {"stability": 10_000, "sim": 2_400, "env": 2_400, "fast": 48}[args.target]
    if args.shield and args.target != "env":
        raise CliError("--shield: only with 'bench env'")
    if args.target != "fast" and (args.num_envs is not None or args.ppo_steps):
        raise CliError("--num-envs, --ppo-steps: only with 'bench fast'")
    results = bench.run(
        args.target,
        states=states,
        repeat=args.repeat,
        shield=args.shield,
        num_envs=1024 if args.num_envs is None else args.num_envs,
        ppo_steps=args.ppo_steps,
    )
    print(json.dumps(results) if args.json else bench.format_results(results))


def cmd_agree(args: argparse.Namespace) -> None:
    from crane_gym.experiments.agree import agree

    mass = tuple(args.payload_mass) if args.payload_mass else None
    result = agree(
        args.policy,
        args.episodes,
        args.seed,
        args.pendulum,
        mass,
        args.workers,
        tyre_springs=not args.quasi_static,
        progress=not args.json,
    )
    if not args.records:
        result.pop("records")
    keys = ("payload_position_rmse_m", "swing_rmse_rad", "reserve_rmse_n", "bucking_agreement")
    text = f"{result['episodes']} episodes: " + ", ".join(f"{k} {result[k]:.4g}" for k in keys)
    text += f", bucked PyBullet {result['bucked_pybullet']}, fast {result['bucked_fast']}"
    _print(args, result, text)


def cmd_agree_all(args: argparse.Namespace) -> None:
    from crane_gym.experiments.agree import AgreeConfig, agree_all

    cfg = AgreeConfig.load(args.config)
    command = f"crane-gym agree-all --config {Path(args.config).as_posix()} --out-dir {Path(args.out_dir).as_posix()}"
    for path in agree_all(cfg, Path(args.out_dir), command, args.workers):
        print(f"wrote {path}")


def _add_crane_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--crane", metavar="FILE.yaml", help="crane parameters (default: the lab apparatus)")
    p.add_argument("--pendulum", choices=PENDULUMS, help="override the crane file's pendulum")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="crane-gym", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("margin", help="static force-angle margin of one configuration")
    p.add_argument("--alpha", type=float, required=True, help="luff angle [deg]")
    p.add_argument("--beta", type=float, required=True, help="slew angle [deg], 0 = front, 90 = left")
    p.add_argument("--payload", type=float, required=True, help="payload mass [kg]")
    for k, what in (("phi", "longitudinal swing"), ("theta", "lateral swing")):
        p.add_argument(f"--{k}", type=float, default=0.0, help=f"{what} of the (upper) cable [deg]")
        p.add_argument(f"--{k}2", type=float, default=0.0, help=f"{what} of the lower segment, double pendulum [deg]")
    p.add_argument("--slope-pitch", type=float, default=0.0, help="ground slope, front up [deg]")
    p.add_argument("--slope-roll", type=float, default=0.0, help="ground slope, left side up [deg]")
    _add_crane_args(p)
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
    _add_crane_args(p)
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
    _add_crane_args(p)
    p.set_defaults(func=cmd_chart)

    p = sub.add_parser("charts", help="every chart of a config (regenerates results/charts)")
    p.add_argument("--config", default=str(DEFAULT_CHART_CONFIG))
    p.add_argument("--out-dir", default="results/charts")
    _add_crane_args(p)
    p.set_defaults(func=cmd_charts)

    p = sub.add_parser("validate", help="simulated against predicted max payload (thesis ch. 5)")
    p.add_argument("motion", choices=(*MOTIONS, "swing"))
    p.add_argument("--alpha", type=float, help="luff angle [deg] (slew, luff: swept 0..80 if left out; else 0)")
    p.add_argument("--beta", type=float, help="slew angle [deg] (static, straight, circular: swept 0..330 if left out)")
    p.add_argument("--accel", type=float, help="straight [m/s^2], slew and luff [rad/s^2] acceleration")
    p.add_argument("--speed", type=float, help="straight, circular: speed [m/s]")
    p.add_argument("--rate", type=float, help="slew or luff rate [rad/s]")
    p.add_argument("--cable", type=float, help="swing: cable length [m]")
    p.add_argument("--workers", type=int, default=2, help="processes")
    p.add_argument("--max-kg", type=float, default=10.0, help="payload axis limit of --out [kg]")
    p.add_argument("--out", metavar="FILE.png")
    _add_crane_args(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("validate-all", help="every validation chart of a config (regenerates results/validation)")
    p.add_argument("--config", default="configs/validation/thesis.yaml")
    p.add_argument("--out-dir", default="results/validation")
    p.add_argument("--workers", type=int, default=2, help="processes")
    _add_crane_args(p)
    p.set_defaults(func=cmd_validate_all)

    p = sub.add_parser("shield-eval", help="the same policy and seeds with and without the stability shield")
    p.add_argument("--policy", default="aggressive", help="random, aggressive, or model:PATH (trusted files only)")
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--payload-mass", type=float, nargs=2, metavar=("LO", "HI"), help="payload mass range [kg]")
    p.add_argument("--pendulum", choices=PENDULUMS, default="single")
    p.add_argument("--threshold", type=float, help="shield buffer [N] (default: the calibrated one)")
    p.add_argument("--seed", type=int, default=0, help="first episode seed")
    p.add_argument("--workers", type=int, default=1, help="processes")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_shield_eval)

    p = sub.add_parser("shield-eval-all", help="every cell of a config with and without the shield (results/shield)")
    p.add_argument("--config", default="configs/shield/eval.yaml")
    p.add_argument("--out-dir", default="results/shield")
    p.add_argument("--workers", type=int, default=2, help="processes")
    p.set_defaults(func=cmd_shield_eval_all)

    p = sub.add_parser("shield-calibrate", help="choose the shield's buffer: the smallest with no bucking")
    p.add_argument("--config", default="configs/shield/calibrate.yaml")
    p.add_argument("--out", metavar="FILE.json", help="also write the result here")
    p.add_argument("--workers", type=int, default=2, help="processes")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_shield_calibrate)

    p = sub.add_parser("record", help="record an episode as a GIF or MP4")
    p.add_argument("--out", required=True, metavar="FILE.gif|FILE.mp4")
    p.add_argument(
        "--policy",
        default="random",
        help="random, or model:PATH (a saved PPO; loading unpickles it: trusted files only)",
    )
    p.add_argument(
        "--env", default="MobileBoomCrane-v0", choices=("MobileBoomCrane-v0", "MobileBoomCraneDoublePendulum-v0")
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=720, help="at most this many control steps")
    p.add_argument("--width", type=int, default=480)
    p.add_argument("--height", type=int, default=360)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_record)

    p = sub.add_parser("agree", help="the fast env against PyBullet on the same actions")
    p.add_argument("--policy", default="random", help="random, aggressive, bang-coast-bang, zv or zv-half")
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=0, help="first episode seed")
    p.add_argument("--pendulum", choices=PENDULUMS, default="single")
    p.add_argument("--payload-mass", type=float, nargs=2, metavar=("LO", "HI"), help="payload mass range [kg]")
    p.add_argument("--workers", type=int, default=1, help="processes for the PyBullet episodes")
    p.add_argument("--quasi-static", action="store_true", help="fast model without the tyre springs' dynamics")
    p.add_argument("--records", action="store_true", help="include the per-episode records")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_agree)

    p = sub.add_parser("agree-all", help="every cell of a config (regenerates results/fast)")
    p.add_argument("--config", default="configs/fast/agree.yaml")
    p.add_argument("--out-dir", default="results/fast")
    p.add_argument("--workers", type=int, default=2, help="processes")
    p.set_defaults(func=cmd_agree_all)

    p = sub.add_parser("bench", help="speed figures")
    p.add_argument("target", choices=("stability", "sim", "env", "fast"))
    p.add_argument(
        "--states",
        type=int,
        default=None,
        help="stability: batch size (10000); sim, env: steps per timing (2400); fast: vector steps per timing (48)",
    )
    p.add_argument("--num-envs", type=int, default=None, help="fast: envs in the vector env (1024)")
    p.add_argument("--ppo-steps", type=int, default=0, help="fast: also time this many PPO training steps (2 threads)")
    p.add_argument("--repeat", type=int, default=5, help="timing repeats (the best is reported)")
    p.add_argument("--shield", action="store_true", help="env: also time the env through the stability shield")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except (CliError, ValueError) as exc:
        print(f"crane-gym {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
