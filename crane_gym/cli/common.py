"""What the subcommands share: the parser class, crane arguments, angles, output."""

from __future__ import annotations

import argparse
import json
import math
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
