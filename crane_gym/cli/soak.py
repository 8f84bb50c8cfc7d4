"""``soak``: a long run of one env, its memory and finiteness (results/reliability)."""

from __future__ import annotations

import argparse

from crane_gym.cli.common import emit


def cmd_soak(args: argparse.Namespace) -> None:
    import crane_gym
    from crane_gym.experiments.soak import soak

    num_envs = args.num_envs if args.num_envs is not None else (1024 if args.env in crane_gym.FAST_ENV_IDS else 1)
    result = soak(args.env, args.steps, num_envs, args.shield, args.cycles, args.seed, progress=not args.json)
    text = "\n".join(f"{k:32s} {v:.4g}" if isinstance(v, float) else f"{k:32s} {v}" for k, v in result.items())
    emit(args, result, text)


def register(sub: argparse._SubParsersAction) -> None:
    import crane_gym

    p = sub.add_parser("soak", help="a long run of one env: memory, non-finite values, make/close cycles")
    p.add_argument("--env", default="MobileBoomCrane-v0", choices=(*crane_gym.ENV_IDS, *crane_gym.FAST_ENV_IDS))
    p.add_argument("--steps", type=int, default=100_000, help="env steps (a fast vector step counts num-envs)")
    p.add_argument("--num-envs", type=int, help="fast env: envs in the vector env (default 1024)")
    p.add_argument("--shield", action="store_true", help="PyBullet env: through the stability shield")
    p.add_argument("--cycles", type=int, default=0, help="then make, step and close the env this many times")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_soak)
