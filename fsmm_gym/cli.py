"""The ``fsmm`` command line: one entry point, one subcommand per task.

Each subcommand lives in its own module exposing ``add_parser(subparsers)``, which
registers the parser and sets ``func`` (a callable taking the parsed args and returning
an exit code). ``fsmm --version`` prints the package version. A named error
(``fsmm_gym.errors``, bad input) prints one line and exits 2; a file that cannot be
written or read (``OSError``: read-only folder, full disk) prints one line naming it and
exits 1.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from fsmm_gym.identity import __version__
from fsmm_gym.errors import FSMMError, OutputWriteError

# subcommand modules, in the order --help lists them
SUBCOMMANDS = (
    "fsmm_gym.demo",
    "fsmm_gym.analysis.cli",
    "fsmm_gym.evaluation.cli",
    "fsmm_gym.evaluation.gap_cli",
    "fsmm_gym.agents.cli",
    "fsmm_gym.agents.sweep_cli",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fsmm", description="fsmm_gym: contact control benchmarks for FSMMs")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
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


def _os_error_text(exc: OSError) -> str:
    """One line for an ``OSError``: ``OutputWriteError``'s own message, else the file and the reason."""
    if isinstance(exc, OutputWriteError) or exc.filename is None:
        return str(exc)
    return f"{exc.filename}: {exc.strerror}"


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except FSMMError as exc:  # bad input (exit 2), or a write that failed mid-run (OutputWriteError: exit 1)
        print(f"fsmm {args.command}: error: {exc}", file=sys.stderr)
        return 1 if isinstance(exc, OutputWriteError) else 2
    except OSError as exc:  # a read-only or full disk: the atomic writes left no half-written file
        print(f"fsmm {args.command}: error: {_os_error_text(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"fsmm {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
