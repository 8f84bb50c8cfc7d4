"""crane-gym command line: parse, call the library, print.

One module per group of subcommands, each holding its parsers and their handlers
together (``stability``, ``validation``, ``shield``, ``record``, ``fast``, ``bench``,
``soak``);
each registers itself with :func:`build_parser`. Degrees at the command line, radians
inside (except ``--steer`` [rad] and ``--rate`` [rad/s], as named). Bad input
(:class:`~crane_gym.errors.UserError`, config errors included) exits with code 2 and one
line; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Sequence

from crane_gym.cli import bench, fast, record, shield, soak, stability, validation
from crane_gym.cli.common import Parser
from crane_gym.errors import UserError

GROUPS = (stability, validation, shield, record, fast, bench, soak)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="crane-gym", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for group in GROUPS:
        group.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    args.command_line = shlex.join(["crane-gym", *argv])
    try:
        args.func(args)
    except UserError as exc:
        print(f"crane-gym {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
