"""Every ``fsmm`` command that README.md shows exists, parses, and (where cheap) runs.

Commands are taken from the code blocks (lines starting with ``fsmm``, backslash
continuations joined) and from inline code (which may wrap over a line break). Each one's
subcommand answers ``--help``; each concrete command (not a synopsis with ``[...]``,
``{...}``, ``<...>`` or UPPER-CASE placeholders) parses, and runs for real from the
repository root with its output folders moved to a temporary folder and its budget cut to
a few steps. Commands on a suite other than ``quick`` take minutes and are only parsed.
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from fsmm_gym.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
OUTPUT_OPTIONS = ("--out", "--runs-dir")
FILE_OPTIONS = ("--video",)  # an output file, moved into the temporary folder under its own name
TINY_BUDGET = {"--timesteps": "64"}  # replaces the shown value
TINY_EXTRA = {"train": ["--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress"],
              "leaderboard": ["--no-progress"]}


def readme_commands(text: str = README) -> list[str]:
    """The ``fsmm`` commands of a Markdown text, whitespace-normalized, in order, without repeats."""
    blocks = re.findall(r"^```[^\n]*\n(.*?)^```", text, flags=re.S | re.M)
    prose = re.sub(r"^```[^\n]*\n.*?^```", "", text, flags=re.S | re.M)
    found = []
    for block in blocks:
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split("  #")[0].strip()
            if line.startswith("fsmm "):
                found.append(line)
    found += re.findall(r"`(fsmm(?: [^`]*)?)`", prose)
    commands = [" ".join(c.split()) for c in found]
    return list(dict.fromkeys(commands))


def is_synopsis(command: str) -> bool:
    return bool(re.search(r"[\[\]{}<>]|(?:^| )[A-Z][A-Z_]*(?: |$)", command))


def needs_no_arguments(subcommand: str) -> bool:
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            build_parser().parse_args([subcommand])
    except SystemExit:
        return False
    return True


COMMANDS = readme_commands()
# a bare `fsmm X` names the subcommand; it is a command to run only where X needs no argument
CONCRETE = [c for c in COMMANDS if not is_synopsis(c) and (len(c.split()) > 2 or needs_no_arguments(c.split()[1]))]


def test_the_readme_shows_a_command_of_every_subcommand():
    assert {c.split()[1] for c in COMMANDS} >= {"demo", "analyze", "leaderboard", "train"}
    assert any("--config" in c for c in CONCRETE)  # the train example is run, not only parsed


@pytest.mark.parametrize("command", COMMANDS)
def test_readme_command_answers_help(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command.split()[1], "--help"])
    assert exc.value.code == 0
    assert "usage: fsmm " + command.split()[1] in capsys.readouterr().out


@pytest.mark.parametrize("command", CONCRETE)
def test_readme_command_parses(command):
    build_parser().parse_args(shlex.split(command)[1:])


def tiny(command: str, tmp_path: Path) -> list[str]:
    """The argv of a README command with every output folder under ``tmp_path`` and a tiny budget."""
    argv = shlex.split(command)[1:]
    for i, arg in enumerate(argv[:-1]):
        if arg in OUTPUT_OPTIONS:
            argv[i + 1] = str(tmp_path / arg.lstrip("-"))
        elif arg in FILE_OPTIONS:
            argv[i + 1] = str(tmp_path / Path(argv[i + 1]).name)
        elif arg in TINY_BUDGET:
            argv[i + 1] = TINY_BUDGET[arg]
    defaults = vars(build_parser().parse_args(argv))
    for option in OUTPUT_OPTIONS:  # those left at their default would write into the repository
        if option not in argv and option.lstrip("-").replace("-", "_") in defaults:
            argv += [option, str(tmp_path / option.lstrip("-"))]
    return argv + TINY_EXTRA.get(argv[0], [])


# runs, one per distinct argv (`fsmm analyze` and `fsmm analyze --out figs/` are the same run here)
RUN = list({tuple(tiny(c, Path("TMP"))): c for c in CONCRETE
            if c.split()[1] != "leaderboard" or "--suite quick" in c}.values())


@pytest.mark.timeout(180)
@pytest.mark.parametrize("command", RUN, ids=str)
def test_readme_command_runs(command, tmp_path):
    argv = tiny(command, tmp_path)
    proc = subprocess.run([sys.executable, "-m", "fsmm_gym.cli", *argv], cwd=ROOT, capture_output=True, text=True,
                          timeout=170)
    assert proc.returncode == 0, f"fsmm {' '.join(argv)}\n{proc.stderr[-2000:]}"
