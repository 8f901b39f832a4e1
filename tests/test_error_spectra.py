"""scripts/error_spectra.py: the force error split into its static offset and frequency bands (issue 19)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from fsmm_gym.evaluation.metrics import episode_metrics

PATH = Path(__file__).resolve().parents[1] / "scripts" / "error_spectra.py"


@pytest.fixture(scope="module")
def spectra():
    spec = importlib.util.spec_from_file_location("error_spectra_script", PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_bands_of_a_known_signal_hold_its_power(spectra):
    dt = 1e-3
    t = np.arange(3000) * dt  # 3 s: whole periods of 1, 8 and 40 Hz
    error = 0.05 + 0.1 * np.sin(2 * np.pi * 1.0 * t) + 0.2 * np.sin(2 * np.pi * 8.0 * t) + 0.03 * np.cos(2 * np.pi * 40 * t)
    offset, bands = spectra.band_mean_squares(error, dt)
    assert offset == pytest.approx(0.05**2, rel=1e-9)
    np.testing.assert_allclose(bands, [0.1**2 / 2, 0.2**2 / 2, 0.03**2 / 2], rtol=1e-9, atol=1e-15)
    assert offset + sum(bands) == pytest.approx(np.mean(error**2), rel=1e-12)  # Parseval, any length
    odd = error[:2999]
    assert sum(spectra.band_mean_squares(odd, dt)[1]) + np.mean(odd) ** 2 == pytest.approx(np.mean(odd**2), rel=1e-12)


def test_an_entrys_parts_add_up_to_the_leaderboards_error(spectra, tmp_path):
    row = spectra.entry_spectrum("robust_force_tuned", "quick", "force_tracking")
    assert row["member_episodes"] + row["diverged"] > 0
    assert row["total_rms"] ** 2 == pytest.approx(row["static_offset_rms"] ** 2 + sum(v**2 for v in row["band_rms"]))
    # the total is the root of the mean over episodes of force_error_rel's square
    from fsmm_gym.evaluation.entries import load_entry
    from fsmm_gym.evaluation.rollout import lockstep_rollouts
    from fsmm_gym.evaluation.suites import load_suite

    suite = load_suite("quick", task="force_tracking")
    entry = load_entry("robust_force_tuned").for_task(suite.env_id)
    env = entry.make_env(suite.env_id)
    rels = [episode_metrics(trace).force_error_rel
            for _, trace in lockstep_rollouts(suite.env_id, entry.env_config(), suite.episodes, entry.make_policy(env, "single"))
            if not trace.diverged]
    env.close()
    assert row["total_rms"] == pytest.approx(np.sqrt(np.mean(np.square(rels))), rel=1e-9)
    text = spectra.markdown("force_tracking", [row])
    assert "robust_force_tuned" in text and "static offset" in text
    assert spectra.plot("force_tracking", [row], tmp_path / "s.png").stat().st_size > 0
