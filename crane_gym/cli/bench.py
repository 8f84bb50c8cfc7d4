"""``bench``: speed figures (printed, never asserted)."""

from __future__ import annotations

import argparse
import json

from crane_gym.errors import UserError

#: What one timing covers when ``--states`` is left out, per target.
DEFAULT_STATES = {"stability": 10_000, "sim": 2_400, "env": 2_400, "fast": 48}


def cmd_bench(args: argparse.Namespace) -> None:
    from crane_gym.experiments import bench

    states = DEFAULT_STATES[args.target] if args.states is None else args.states
    if args.shield and args.target not in ("env", "fast"):
        raise UserError("--shield: only with 'bench env' or 'bench fast'")
    if args.target != "fast" and (args.num_envs is not None or args.ppo_steps):
        raise UserError("--num-envs, --ppo-steps: only with 'bench fast'")
    results = bench.run(
        args.target,
        states=states,
        repeat=args.repeat,
        shield=args.shield,
        num_envs=1024 if args.num_envs is None else args.num_envs,
        ppo_steps=args.ppo_steps,
    )
    print(json.dumps(results) if args.json else bench.format_results(results))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="speed figures")
    p.add_argument("target", choices=tuple(DEFAULT_STATES))
    p.add_argument(
        "--states",
        type=int,
        default=None,
        help="stability: batch size (10000); sim, env: steps per timing (2400); fast: vector steps per timing (48)",
    )
    p.add_argument("--num-envs", type=int, default=None, help="fast: envs in the vector env (1024)")
    p.add_argument("--ppo-steps", type=int, default=0, help="fast: also time this many PPO training steps (2 threads)")
    p.add_argument("--repeat", type=int, default=5, help="timing repeats (the best is reported)")
    p.add_argument("--shield", action="store_true", help="env, fast: also time the env through the stability shield")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench)
