"""``validate``, ``validate-all``: the analytic model against the simulation (thesis ch. 5)."""

from __future__ import annotations

import argparse
from pathlib import Path

from crane_gym.cli.common import add_batch_args, add_crane_args, batch_command, crane, emit, footer
from crane_gym.errors import UserError
from crane_gym.stability.pseudo_dynamic import MOTIONS
from crane_gym.stability.swing import bang_coast_bang_timed_swing


def cmd_validate(args: argparse.Namespace) -> None:
    from crane_gym.validation.cases import Case, max_swing
    from crane_gym.validation.report import case_chart, plot_validation_chart, run_cases

    params = crane(args)
    if args.motion == "swing":
        if args.accel is None or args.speed is None:
            raise UserError("swing: --accel and --speed are required")
        if args.cable is not None:
            params = params.replace(l=args.cable)
        Case("straight", 30.0, 180.0, params.pendulum, accel=args.accel, speed=args.speed)  # validates the magnitudes
        swing = max_swing(params, args.accel, args.speed)
        linear = float(bang_coast_bang_timed_swing(args.accel, args.speed / args.accel, params.l, params.g))
        data = {"max_swing_rad": swing, "linear_prediction_rad": linear, "four_m_over_g_rad": 4 * args.accel / params.g}
        emit(
            args,
            data,
            f"max swing {swing:.4f} rad (linear pendulum, in-phase braking: {linear:.4f} rad; "
            f"4M/g = {data['four_m_over_g_rad']:.4f} rad)",
        )
        return
    chart = case_chart(params, args.motion, args.alpha, args.beta, args.accel, args.speed, args.rate, args.max_kg)
    results = run_cases(params, (chart,), args.workers)
    outcomes = [results[c] for c in chart.cases()[0]]
    if args.out:
        plot_validation_chart(params, chart, results, Path(args.out), footer(args))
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
        f"alpha {o.alpha_deg:5.1f} deg  beta {o.beta_deg:6.1f} deg  predicted {o.predicted_kg:7.3f} kg  "
        f"simulated {o.simulated_kg:7.3f} kg"
        for o in outcomes
    )
    emit(args, data, text)


def cmd_validate_all(args: argparse.Namespace) -> None:
    from crane_gym.validation.report import load_validation_specs, write_validation

    charts = load_validation_specs(args.config)
    command = batch_command(args)
    for path in write_validation(crane(args), charts, Path(args.out_dir), command, args.workers):
        print(f"wrote {path}")


def register(sub: argparse._SubParsersAction) -> None:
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
    add_crane_args(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("validate-all", help="every validation chart of a config (regenerates results/validation)")
    add_batch_args(p, "configs/validation/thesis.yaml", "results/validation")
    add_crane_args(p)
    p.set_defaults(func=cmd_validate_all)
