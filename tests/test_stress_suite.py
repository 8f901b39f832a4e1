"""The stress suite (issue 12) and the summary of scripts/stability_eval.py."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.evaluation.suites import load_suite, shipped_suites

REPO = Path(__file__).resolve().parents[1]
DECADES = {"walls_1e3_1e4": (1e3, 1e4), "walls_1e4_1e5": (1e4, 1e5), "walls_1e5_1e6": (1e5, 1e6),
           "wide_base": (1e3, 3e6)}


@pytest.mark.parametrize("name, first_seed", [("stress", 5_000_000), ("stress_confirm", 6_000_000)])
def test_stress_suite_sizes_and_seeds_disjoint_from_every_other_suite(name, first_seed):
    stress = load_suite(name)
    parts = [e.part for e in stress.episodes]
    assert {p: parts.count(p) for p in DECADES} == dict.fromkeys(DECADES, 1000)
    seeds = {e.seed for e in stress.episodes}
    assert min(seeds) >= first_seed and len(seeds) == len(stress.episodes)
    for other in set(shipped_suites()) - {name}:
        assert not seeds & {e.seed for e in load_suite(other).episodes}, other


@pytest.mark.parametrize("part", sorted(DECADES))
def test_stress_parts_draw_walls_in_their_range(part):
    spec = next(e for e in load_suite("stress").episodes if e.part == part)
    env = gym.make("FSMMContact-v0", **spec.env_kwargs)
    low, high = DECADES[part]
    walls, freqs = [], []
    for seed in range(spec.seed, spec.seed + 20):
        params = env.reset(seed=seed)[1]["params"]
        walls.append(params["wall_stiffness"])
        freqs.append(params["base_natural_frequency_hz"])
    assert low <= min(walls) and max(walls) <= high
    if part == "wide_base":
        assert min(freqs) < 5.0 or max(freqs) > 10.0  # outside the standard 5-10 Hz


def _script():
    spec = importlib.util.spec_from_file_location("stability_eval", REPO / "scripts" / "stability_eval.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_summary_counts_instabilities_where_the_reference_is_stable():
    arrays = {"stable": np.array([[True, False, False, True], [False, True, True, True]]),
              "force_error_rel": np.array([[0.1, 0.2, 0.3, 0.4], [0.1, 0.2, 0.3, 0.4]]),
              "cost_s": np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])}
    ref = np.array([True, True, False, True])
    s = _script().summarize(arrays, np.array(["a", "a", "b", "b"]), ref)
    assert s["extra_unstable"] == 2  # member 0 episode 1, member 1 episode 0; episode 2 is unstable for the base too
    assert s["stability_rate"] == pytest.approx(5 / 8) and s["mean_cost_s"] == pytest.approx(0.25)
    assert s["stability_ci"][0] < 5 / 8 < s["stability_ci"][1]
