"""``agree``, ``agree-all``: the fast env against PyBullet on the same actions."""

from __future__ import annotations

import argparse
from pathlib import Path

from crane_gym.cli.common import add_batch_args, batch_command, emit
from crane_gym.params import PENDULUMS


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
    emit(args, result, text)


def cmd_agree_all(args: argparse.Namespace) -> None:
    from crane_gym import configio
    from crane_gym.experiments.agree import AgreeConfig, agree_all

    cfg = configio.load(AgreeConfig, args.config)
    command = batch_command(args)
    for path in agree_all(cfg, Path(args.out_dir), command, args.workers):
        print(f"wrote {path}")


def register(sub: argparse._SubParsersAction) -> None:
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
    add_batch_args(p, "configs/fast/agree.yaml", "results/fast")
    p.set_defaults(func=cmd_agree_all)
