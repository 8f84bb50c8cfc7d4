"""What the subcommands share: the parser class, crane arguments, angles, output."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from crane_gym.errors import UserError
from crane_gym.params import PENDULUMS, CraneParams


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line instead of usage + message
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_crane_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--crane", metavar="FILE.yaml", help="crane parameters (default: the lab apparatus)")
    p.add_argument("--pendulum", choices=PENDULUMS, help="override the crane file's pendulum")


def crane(args: argparse.Namespace) -> CraneParams:
    params = CraneParams.from_yaml(args.crane) if args.crane else CraneParams()
    return params.replace(pendulum=args.pendulum) if args.pendulum else params


def angle(value: float, name: str, lo: float = -math.inf, hi: float = math.inf) -> float:
    """Degrees in [lo, hi] to radians; a UserError naming ``name`` otherwise."""
    if not (math.isfinite(value) and lo <= value <= hi):
        raise UserError(f"{name}: must be finite and within [{lo:g}, {hi:g}] deg, got {value}")
    return math.radians(value)


def at_least(value: int, name: str, low: int = 1) -> int:
    if value < low:
        raise UserError(f"{name}: must be at least {low}, got {value}")
    return value


def emit(args: argparse.Namespace, data: dict[str, Any], text: str) -> None:
    """``data`` as one JSON line with ``--json``, else ``text``."""
    print(json.dumps(data) if args.json else text)


def footer(args: argparse.Namespace) -> str:
    """The command line as typed (``main`` puts it on ``args``), for figure footers."""
    return args.command_line


def add_batch_args(p: argparse.ArgumentParser, config: str, out_dir: str) -> None:
    """``--config``, ``--out-dir`` and ``--workers`` of a subcommand that regenerates a
    results/ folder."""
    p.add_argument("--config", default=config)
    p.add_argument("--out-dir", default=out_dir)
    p.add_argument("--workers", type=int, default=2, help="processes")


def batch_command(args: argparse.Namespace) -> str:
    """The command line a regenerated folder records: the subcommand, its config and
    output folder (not ``--workers``, which does not change the results)."""
    return f"crane-gym {args.command} --config {Path(args.config).as_posix()} --out-dir {Path(args.out_dir).as_posix()}"
