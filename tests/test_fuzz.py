"""The seeded, bounded-time fuzz of ``bench/fuzz.py`` (issue 9): its four failure counts must be 0.

Where the current core fails one, the assertion is a strict xfail naming the input that fails
(a fix in the core turns it into an XPASS, which fails the suite until the mark is removed).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

STEPS, SEED = 20_000, 0  # ~20 s on one core; reaches the 1-D base_mass=1e-3 divergence of issue 9


@pytest.fixture(scope="module")
def tally():
    path = Path(__file__).resolve().parents[1] / "bench" / "fuzz.py"
    spec = importlib.util.spec_from_file_location("fuzz_bench", path)
    fuzz = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = fuzz  # dataclasses look their module up there
    spec.loader.exec_module(fuzz)
    return fuzz.run(STEPS, SEED)


def test_the_fuzz_covers_both_envs_and_rejects_bad_input_by_name(tally):
    assert tally.steps >= STEPS and tally.constructions > 100 and tally.resets > 100
    assert {"InvalidActionError", "InvalidParameterError", "UnknownParameterError"} <= set(tally.named_rejections)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "envs/base.py (lead): step([10**400]*d) raises OverflowError at np.asarray (base.py:130); "
    "reset(seed=1.5 or '1') raises gymnasium.error.Error (base.py:122, super().reset); "
    "initial_gap_m=10**400 / force_weight=10**400 raise OverflowError in _number (base.py:36); "
    "an unknown kwarg (wall_stifness=1e4) raises TypeError from make_core's signature"))
def test_no_unnamed_exceptions(tally):
    assert tally.unnamed_exceptions == 0, sorted(tally.unnamed_groups)


def test_no_nan_or_inf(tally):
    assert tally.nan_inf == 0, tally.examples.get("nan_inf")


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "physics divergence checks (lead): FSMMContact1D-v0 with controller=force_1d and "
    "options={'base_mass': 1e-3} reaches |qvel| = 482 at t = 0.01 s with diverged=False; "
    "FSMMContact-v0 without controller, control_frequency_hz=2000, max_command_force=1e6 and "
    "options={'target_force': 1e-9} reaches |qvel| = 51 at t = 0.14 s with diverged=False"))
def test_no_undetected_divergence(tally):
    assert tally.undetected_divergences == 0, dict(tally.divergence_groups)


def test_no_hangs(tally):
    assert tally.hangs == 0, tally.examples.get("hang")
