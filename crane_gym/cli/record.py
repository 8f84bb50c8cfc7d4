"""``record``: one episode of a policy as a GIF or MP4."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from crane_gym.errors import UserError


def cmd_record(args: argparse.Namespace) -> None:
    import crane_gym
    from crane_gym.experiments.record import record

    if args.steps < 1 or args.width < 16 or args.height < 16:
        raise UserError("--steps must be >= 1 and --width, --height >= 16")
    pendulum = crane_gym.pendulum_of(args.env) if args.env else None
    result = record(args.policy, Path(args.out), args.seed, args.steps, args.width, args.height, pendulum, args.shield)
    print(
        json.dumps(result)
        if args.json
        else f"wrote {result['out']}: {result['steps']} steps, return {result['return']:.2f}, "
        f"outcome: {result['outcome']}"
    )


def register(sub: argparse._SubParsersAction) -> None:
    import crane_gym

    p = sub.add_parser("record", help="record an episode as a GIF or MP4")
    p.add_argument("--out", required=True, metavar="FILE.gif|FILE.mp4")
    p.add_argument(
        "--policy",
        default="random",
        help="random, aggressive, bang-coast-bang, zv, zv-half, zvd, or model:RUN_DIR|ZIP (a run directory of "
        "agents.train or a saved PPO; loading unpickles it: trusted files only)",
    )
    p.add_argument(
        "--env", choices=tuple(crane_gym.ENV_IDS), help="default: the model's pendulum, else MobileBoomCrane-v0"
    )
    p.add_argument("--shield", type=float, metavar="N", help="through the stability shield with this buffer [N]")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=720, help="at most this many control steps")
    p.add_argument("--width", type=int, default=480)
    p.add_argument("--height", type=int, default=360)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_record)
