"""The committed results reproduce from a fresh run, to the precision they are printed with.

``results/leaderboard.md`` is what the README quotes and ``make leaderboard`` writes; a run of the
same command into an empty folder must print the same table. Another CPU or libm moves the last
bits of every episode (tests/test_reference_trajectories.py), which can carry a value across a
rounding edge, so a printed number may differ from the committed one by one unit in its last
printed digit and by nothing more; text (entry names, ranks, "not settled", "none") is equal.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NUMBER = re.compile(r"[-+]?\d+(?:\.(\d+))?(?:e([-+]?\d+))?")


def last_digit_unit(token: str) -> float:
    """The value of one unit in the last printed digit of a number token (``0.146`` -> 1e-3, ``1.78e+04`` -> 100)."""
    match = NUMBER.fullmatch(token)
    if match is None:
        raise ValueError(f"{token!r} is not a number")
    decimals = len(match.group(1) or "")
    exponent = int(match.group(2) or 0)
    return 10.0 ** (exponent - decimals)


def table_rows(markdown: str) -> list[str]:
    """The table lines of a leaderboard.md (the run's wall time, which varies, is not a table line)."""
    return [line for line in markdown.splitlines() if line.startswith("|")]


def printed_differences(committed: str, fresh: str) -> list[str]:
    """Where ``fresh`` differs from ``committed`` beyond one unit of the last printed digit, or in text."""
    old_rows, new_rows = table_rows(committed), table_rows(fresh)
    if len(old_rows) != len(new_rows):
        return [f"{len(new_rows)} table lines instead of {len(old_rows)}"]
    problems = []
    for old, new in zip(old_rows, new_rows):
        old_numbers, new_numbers = NUMBER.finditer(old), NUMBER.finditer(new)
        if NUMBER.sub("#", old) != NUMBER.sub("#", new):
            problems.append(f"text differs:\n  committed: {old}\n  fresh:     {new}")
            continue
        for a, b in zip(old_numbers, new_numbers):
            if abs(float(a.group()) - float(b.group())) > last_digit_unit(a.group()) * (1 + 1e-9):
                problems.append(f"{a.group()} -> {b.group()} in:\n  committed: {old}\n  fresh:     {new}")
    return problems


def test_the_comparison_allows_one_unit_of_the_last_digit_and_nothing_else():
    row = "| 3 | robust_force_fig4_7 | 1.000 | [0.98, 1.00] | 0.146 | 1.78e+04, 1e+06 | not settled |"
    assert printed_differences(row, row.replace("0.146", "0.145").replace("1.78e+04", "1.79e+04")) == []
    assert printed_differences(row, row.replace("0.146", "0.144"))
    assert printed_differences(row, row.replace("1.000", "0.995"))
    assert printed_differences(row, row.replace("not settled", "0.15"))
    assert printed_differences(row, row.replace("robust_force_fig4_7", "force_fig4_5"))
    assert last_digit_unit("1e+06") == 1e6 and last_digit_unit("0.98") == pytest.approx(0.01)


@pytest.mark.timeout(900)
def test_the_committed_leaderboard_reproduces_to_its_printed_precision(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "fsmm_gym.cli", "leaderboard", "--suite", "standard",
                           "--out", str(tmp_path / "lb"), "--no-progress", "--no-plots"],
                          capture_output=True, text=True, timeout=880, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    committed = (ROOT / "results" / "leaderboard.md").read_text()
    fresh = (tmp_path / "lb" / "leaderboard.md").read_text()
    problems = printed_differences(committed, fresh)
    assert not problems, "\n".join(problems)
