"""The ``fsmm`` command line: one entry point, one subcommand per task.

Each subcommand lives in its own module exposing ``add_parser(subparsers)``, which
registers the parser and sets ``func`` (a callable taking the parsed args and returning
an exit code).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from fsmm_gym.errors import FSMMError

# subcommand modules, in the order --help lists them
SUBCOMMANDS = (
    "fsmm_gym.demo",
    "fsmm_gym.analysis.cli",
    "fsmm_gym.evaluation.cli",
    "fsmm_gym.agents.cli",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fsmm", description="fsmm_gym: contact control benchmarks for FSMMs")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:  # a real missing dependency, not an absent subcommand
                raise
            continue
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except FSMMError as exc:
        print(f"fsmm {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"fsmm {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
