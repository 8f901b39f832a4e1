"""The seeded, bounded-time fuzz of ``bench/fuzz.py`` (issues 9, 16) on the single env, the vector env
and the SB3 ``VecEnv``, in both action modes: its failure counts must be 0."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

STEPS, SEED = 20_000, 0  # (sub-)env steps over the three faces: ~15 s on one core


@pytest.fixture(scope="module")
def tally():
    path = Path(__file__).resolve().parents[1] / "bench" / "fuzz.py"
    spec = importlib.util.spec_from_file_location("fuzz_bench", path)
    fuzz = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = fuzz  # dataclasses look their module up there
    spec.loader.exec_module(fuzz)
    return fuzz.run(STEPS, SEED)


def test_the_fuzz_covers_both_envs_and_rejects_bad_input_by_name(tally):
    assert tally.steps >= STEPS and tally.constructions > 100 and tally.resets > 90
    assert {"InvalidActionError", "InvalidParameterError", "UnknownParameterError",
            "ResetNeeded"} <= set(tally.named_rejections)


def test_the_fuzz_steps_every_face_and_the_variable_impedance_mode(tally):
    assert set(tally.steps_by_face) == {"single", "vector", "sb3"}
    assert min(tally.steps_by_face.values()) > STEPS // 20 and tally.variable_impedance_steps > STEPS // 50


def test_no_malformed_action_is_accepted(tally):
    assert tally.accepted_malformed == 0, tally.examples.get("accepted malformed action")


def test_no_unnamed_exceptions(tally):
    assert tally.unnamed_exceptions == 0, sorted(tally.unnamed_groups)


def test_no_nan_or_inf(tally):
    assert tally.nan_inf == 0, tally.examples.get("nan_inf")


def test_no_undetected_divergence(tally):
    assert tally.undetected_divergences == 0, dict(tally.divergence_groups)


def test_no_hangs(tally):
    assert tally.hangs == 0, tally.examples.get("hang")
