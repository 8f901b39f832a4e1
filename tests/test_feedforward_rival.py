"""scripts/feedforward_rival.py: the tuned law plus a target feedforward, the force-tracking SAC's one-line rival."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def ff():
    spec = importlib.util.spec_from_file_location("feedforward_rival_script", ROOT / "scripts" / "feedforward_rival.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_residual_is_the_static_gain_and_the_lead_of_the_observed_target(ff):
    e = ff.entry(0.002, 0.001)
    env = e.make_env(ff.ENV_ID)
    policy = e.make_policy(env, "single")
    obs = np.zeros((2, env.observation_space.shape[0]), np.float32)
    obs[:, ff.TARGET_INDEX] = [20.0 / 50.0, 10.0 / 50.0]  # F* = 20 N, 10 N
    obs[:, ff.PREVIEW_INDEX] = [21.0 / 50.0, 10.0 / 50.0]  # rising at 20 N/s, then flat
    action, _ = policy.predict(obs)
    expected = [(0.002 * 20.0 + 0.001 * 20.0) / ff.RESIDUAL_SCALE_N, 0.002 * 10.0 / ff.RESIDUAL_SCALE_N]
    np.testing.assert_allclose(action[:, 0], expected, rtol=1e-5)
    assert np.all(action[:, 1] == 0.0)
    env.close()


def test_no_feedforward_is_the_tuned_law(ff):
    """With both gains 0 the entry's episodes are the tuned law's (a zero residual), bit for bit."""
    from fsmm_gym.evaluation.entries import load_entry
    from fsmm_gym.evaluation.gap_run import episode_specs

    episodes = episode_specs("train", 300000, 3)
    tuned = load_entry("robust_force_tuned").for_task(ff.ENV_ID)
    assert ff.run(ff.entry(0.0, 0.0), episodes) == ff.run(tuned, episodes)


def test_the_committed_search_is_ranked_by_the_leaderboards_rule(ff):
    record = json.loads((ROOT / "results" / "rivals" / "feedforward" / "feedforward.json").read_text())
    trials = record["trials"]
    assert len(trials) == len(ff.C_STATIC) * len(ff.TAU_LEAD_S) == 20
    best = min(trials, key=lambda r: (-r["stability_rate"], r["iqm_force_error_rel"], r["c_static"], r["tau_lead_s"]))
    assert record["chosen"] == {"c_static": best["c_static"], "tau_lead_s": best["tau_lead_s"]}
