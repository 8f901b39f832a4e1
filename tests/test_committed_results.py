"""The committed results reproduce from a fresh run: to their printed precision on the platform
that made them, within a stated tolerance on any other.

``results/leaderboard.md`` is what the docs quote and ``make leaderboard`` writes; a run of the
same command into an empty folder must print the same table. Where the platform fingerprint
(``fsmm_gym.platform_info``, stored in ``results/leaderboard.json``) is the committed run's, a
printed number may differ by one unit in its last printed digit (a value that the last bits carry
across a rounding edge) and text (entry names, ranks, "not settled", the sweep lists) is equal.
Elsewhere another CPU or libm moves the last bits of every episode, and an unstable episode
amplifies them until its verdict can flip (measured: a last-bit change of the hot path flipped one
of 639 member-episodes of two SAC entries, 0.989 -> 0.987, and moved position_fig4_8's IQM on
1e5-1e6 N/m from 0.952 to 0.944; this machine emulating another CPU and libm flipped 10 of the 639
of sac_no_baseline, which diverges in half its episodes, 0.504 -> 0.488): each entry's numbers,
found by name, are then within ``OFF_PLATFORM_RTOL`` relative, ``OFF_PLATFORM_ATOL`` absolute or
one unit of their last printed digit of the committed ones, whichever is largest, and the entries
and their sweep rows' predictions are the same.

The run re-checks ``SAMPLED_ENTRIES`` (each kind of controller and each path through the
evaluation: the report's laws with and without unstable walls, the tuned, PI, D(s) and adaptive
rivals, a residual PPO, a residual and a variable-impedance SAC, and the plain SAC that diverges)
rather than all the committed entries, whose count grows with every row (27 took 320 s of the
suite on a 2-core znver1): an entry's row does not depend on the other entries of its run.
``FSMM_CHECK_ALL_ENTRIES=1`` re-runs every committed entry instead.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from fsmm_gym.platform_info import platform_fingerprint

ROOT = Path(__file__).resolve().parents[1]
NUMBER = re.compile(r"[-+]?\d+(?:\.(\d+))?(?:e([-+]?\d+))?")
# off the recording platform: a few flipped verdicts of chaotic episodes in ~200 per member
OFF_PLATFORM_RTOL = 0.03
OFF_PLATFORM_ATOL = 0.03  # on rates and errors in [0, 1]: ~19 of 639 member-episodes
SAMPLED_ENTRIES = ("force_fig4_5", "position_fig4_8", "robust_force_tuned", "accel_feedback_tuned",
                   "pi_robust_force_tuned", "adaptive_robust_force", "residual_ppo_integral_contact_acquisition",
                   "residual_sac_robust_force", "sac_variable_impedance_robust_force", "sac_no_baseline")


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


def _entry(row: str) -> str:
    """The entry a table row is about: after the rank in the ranking table, first in the sweep table."""
    cells = [c.strip() for c in row.split("|")]
    return cells[2] if cells[1].isdigit() else cells[1]


def entry_rows(markdown: str, entries: tuple[str, ...]) -> str:
    """The table lines of a leaderboard.md about ``entries`` (ranking and sweep rows), their rank
    cell set to 0: a run of some entries ranks them among themselves."""
    rows = []
    for row in table_rows(markdown):
        if _entry(row) in entries:
            cells = row.split("|")
            if cells[1].strip().isdigit():
                cells[1] = " 0 "
            rows.append("|".join(cells))
    return "\n".join(rows)


def printed_differences(committed: str, fresh: str, rtol: float = 0.0, atol: float = 0.0) -> list[str]:
    """Where ``fresh`` differs from ``committed`` beyond ``max(one unit of the last printed digit,
    rtol * |committed|, atol)``, or in text. With a tolerance (another platform) rows are matched by
    entry name (close entries may swap ranks), ranks and the sweep's lists of walls are not compared."""
    old_rows, new_rows = table_rows(committed), table_rows(fresh)
    if len(old_rows) != len(new_rows):
        return [f"{len(new_rows)} table lines instead of {len(old_rows)}"]
    off_platform = rtol > 0 or atol > 0
    if off_platform:
        old_rows, new_rows = sorted(old_rows, key=_entry), sorted(new_rows, key=_entry)
    problems = []
    for old, new in zip(old_rows, new_rows):
        if off_platform:
            if _entry(old) != _entry(new):
                problems.append(f"entry {_entry(new)!r} instead of {_entry(old)!r}")
                continue
            # from the third cell: a table row's numbers after rank and entry, a sweep row's predictions
            # after its measured walls
            old, new = "|".join(old.split("|")[3:]), "|".join(new.split("|")[3:])
        old_numbers, new_numbers = NUMBER.finditer(old), NUMBER.finditer(new)
        if NUMBER.sub("#", old) != NUMBER.sub("#", new):
            problems.append(f"text differs:\n  committed: {old}\n  fresh:     {new}")
            continue
        for a, b in zip(old_numbers, new_numbers):
            allowed = max(last_digit_unit(a.group()) * (1 + 1e-9), rtol * abs(float(a.group())), atol)
            if abs(float(a.group()) - float(b.group())) > allowed:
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


def test_off_platform_the_comparison_allows_flipped_verdicts_but_not_a_changed_result():
    rows = ("| 1 | a | 1.000 | [0.98, 1.00] | 0.146 | 0.05 |\n"
            "| 2 | b | 0.989 | [0.98, 0.99] | 0.952 | not settled |\n"
            "| a | 5.62e+05 | none | 2.36e+04–1e+07 |\n")
    swapped = ("| 1 | b | 0.987 | [0.98, 0.99] | 0.944 | not settled |\n"
               "| 2 | a | 1.000 | [0.98, 1.00] | 0.146 | 0.05 |\n"
               "| a | 5.62e+05, 1e+06 | none | 2.36e+04–1e+07 |\n")
    tolerance = {"rtol": OFF_PLATFORM_RTOL, "atol": OFF_PLATFORM_ATOL}
    assert printed_differences(rows, swapped, **tolerance) == []  # the sweep list is not compared
    assert printed_differences(rows, swapped.replace("0.944", "0.900"), **tolerance)
    assert printed_differences(rows, swapped.replace("| b |", "| c |"), **tolerance)
    assert printed_differences(rows, swapped)  # on the recording platform both would fail


def test_the_sampled_rows_are_the_committed_rows_of_those_entries_without_their_ranks():
    committed = (ROOT / "results" / "leaderboard.md").read_text()
    sampled = entry_rows(committed, SAMPLED_ENTRIES)
    assert len(sampled.splitlines()) == 2 * len(SAMPLED_ENTRIES)  # each entry's ranking and sweep row
    assert sorted({_entry(line) for line in sampled.splitlines()}) == sorted(SAMPLED_ENTRIES)
    assert all(line.startswith("| 0 |") for line in sampled.splitlines()[:len(SAMPLED_ENTRIES)])
    assert "robust_force_fig4_7" not in sampled


@pytest.mark.timeout(900)
def test_the_committed_leaderboard_reproduces_to_its_printed_precision_on_its_platform(tmp_path):
    every_entry = os.environ.get("FSMM_CHECK_ALL_ENTRIES") == "1"
    selection = [] if every_entry else ["--entries", *SAMPLED_ENTRIES]
    proc = subprocess.run([sys.executable, "-m", "fsmm_gym.cli", "leaderboard", "--suite", "standard",
                           "--out", str(tmp_path / "lb"), "--no-progress", "--no-plots", *selection],
                          capture_output=True, text=True, timeout=880, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    committed = (ROOT / "results" / "leaderboard.md").read_text()
    fresh = (tmp_path / "lb" / "leaderboard.md").read_text()
    if not every_entry:
        committed, fresh = entry_rows(committed, SAMPLED_ENTRIES), entry_rows(fresh, SAMPLED_ENTRIES)
    recorded_on = json.loads((ROOT / "results" / "leaderboard.json").read_text()).get("platform")
    on_platform = recorded_on == platform_fingerprint()
    tolerance = (0.0, 0.0) if on_platform else (OFF_PLATFORM_RTOL, OFF_PLATFORM_ATOL)
    problems = printed_differences(committed, fresh, *tolerance)
    assert not problems, "\n".join(problems)
