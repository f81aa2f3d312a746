"""The `juggling-studio` console command.

Each command group lives in its own module with a `register(commands, bench)` function that adds
its sub-parsers; a sub-parser sets `func` (called with the parsed args, returns the exit status).
Bad input exits with status 2 and the explanation on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Sequence

from juggling_studio import __version__
from juggling_studio.paths import StudioPathError

COMMAND_MODULES = (
    "juggling_studio.cli.siteswap_commands",
    "juggling_studio.cli.planner_commands",
    "juggling_studio.cli.sim_commands",
    "juggling_studio.cli.clearance_command",
    "juggling_studio.cli.limits_command",
    "juggling_studio.cli.campaign_commands",
    "juggling_studio.cli.serve_command",
)


class UsageError(Exception):
    """Raised by a command for bad input: printed to stderr, exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="juggling-studio",
        description="Plan, simulate and watch robot toss juggling of vanilla siteswaps.",
    )
    parser.add_argument("--version", action="version", version=f"juggling-studio {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    bench_parser = commands.add_parser("bench", help="benchmarks that print figures")
    bench = bench_parser.add_subparsers(dest="target", metavar="TARGET")
    bench_parser.set_defaults(func=lambda args: (bench_parser.print_help(), 2)[1])
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(commands, bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (UsageError, StudioPathError) as exc:
        print(f"juggling-studio {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader (`| head`) went away: not an error of ours; silence the flush at exit too.
        sys.stdout = open(os.devnull, "w")
        return 0


if __name__ == "__main__":
    sys.exit(main())
