"""The envs against recorded reference trajectories (tests/data/reference_trajectories.npz).

On the machine that recorded them (same platform fingerprint: CPU, libm, numpy/numba/mujoco
versions) the trajectories are equal bit for bit. On any other machine the last bits differ
(libm's sin/cos and numba's FMA choices follow the CPU), so they are compared with stated
tolerances, relative to each array's peak magnitude:

* contact-stable cases: the whole episode within ``STABLE_RTOL``;
* unstable cases (the contact or base mode grows, so a last-bit difference grows about tenfold
  every 20 agent steps, and a quantized F/T count can flip): the prefix before the growth within
  ``PREFIX_RTOL``, then what is meaningful of the rest: the episode's length (the same
  termination step) and its force statistics within ``METRIC_RTOL``.

Measured deviations that set these (peak-relative): mujoco 4.1.0 on AMD EPYC znver3 vs the first
recording (4.0.1): 6e-13 stable, 1e-9 on p_2d, 3e-7 on f_2d_stiff, 2e-3 on af_2d; on another
AMD EPYC (issue 16): 5e-12, 4e-8, 3e-5 and 2.5%. The closed-form, compiled task-space inertia of
issue 17 (instead of LAPACK's) on the recording machine: 8e-14 stable; p_2d grows from 4e-12 at
step 30 to 1e-7 at step 120, then a quantized F/T count flips at step 130 (force statistics 7e-5),
so p_2d is compared on its first 120 steps like the other unstable cases.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from fsmm_gym.baselines import load_baseline
from fsmm_gym.platform_info import platform_fingerprint

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from record_reference_trajectories import CASES, PLATFORM_KEY, record  # noqa: E402

REFERENCE = np.load(ROOT / "tests" / "data" / "reference_trajectories.npz")
RECORDED_ON = json.loads(str(REFERENCE[PLATFORM_KEY]))

STABLE_RTOL = 1e-9
PREFIX_RTOL = 1e-6
METRIC_RTOL = 0.05
# unstable cases: agent steps compared tightly before the growth
UNSTABLE_PREFIX_STEPS = {"f_2d_stiff": 140, "af_2d": 60, "p_2d": 120}


def _peak_relative_deviation(value: np.ndarray, expected: np.ndarray) -> float:
    scale = float(np.max(np.abs(expected))) if expected.size else 0.0
    return float(np.max(np.abs(value - expected))) / scale if scale > 0 else float(np.max(np.abs(value), initial=0.0))


def _force_statistics(trajectory: dict[str, np.ndarray]) -> np.ndarray:
    force = trajectory["trace_force"].reshape(len(trajectory["trace_force"]), -1)
    return np.array([np.mean(force), np.sqrt(np.mean(force ** 2)), np.max(np.abs(force))])


def _case_arrays(label: str) -> dict[str, np.ndarray]:
    prefix = f"{label}/"
    return {key[len(prefix):]: REFERENCE[key] for key in REFERENCE.files if key.startswith(prefix)}


@pytest.fixture(scope="module", params=CASES, ids=[c[0] for c in CASES])
def run(request):
    label, *args = request.param
    return label, record(*args), _case_arrays(label)


def test_every_recorded_quantity_is_produced_with_the_recorded_length(run):
    label, got, expected = run
    assert set(got) == set(expected), label
    for key in expected:
        assert got[key].shape == expected[key].shape, f"{label}/{key}: the episode ended at another step"


@pytest.mark.skipif(platform_fingerprint() != RECORDED_ON,
                    reason=f"bit-identity holds on the recording platform {RECORDED_ON} only")
def test_trajectories_are_bit_identical_on_the_recording_platform(run):
    label, got, expected = run
    for key in expected:
        assert np.array_equal(got[key], expected[key]), f"{label}/{key}"


def test_trajectories_agree_within_the_stated_tolerance_on_any_platform(run):
    label, got, expected = run
    if label not in UNSTABLE_PREFIX_STEPS:
        for key in expected:
            assert _peak_relative_deviation(got[key], expected[key]) <= STABLE_RTOL, f"{label}/{key}"
        return
    steps = UNSTABLE_PREFIX_STEPS[label]
    for key in expected:
        head = slice(0, steps + (key == "obs"))  # obs holds the reset's too
        assert _peak_relative_deviation(got[key][head], expected[key][head]) <= PREFIX_RTOL, f"{label}/{key}"
    np.testing.assert_allclose(_force_statistics(got), _force_statistics(expected), rtol=METRIC_RTOL,
                               err_msg=f"{label}: mean, RMS and peak contact force")


def test_the_tolerance_catches_a_wall_one_part_in_a_million_stiffer():
    """The stable-case tolerance is far tighter than a physical change: the rf_2d episode on a wall
    1e-6 stiffer than its sampled one deviates beyond STABLE_RTOL."""
    label, env_id, baseline, seed, options, kwargs, steps = next(c for c in CASES if c[0] == "rf_2d")
    env = gym.make(env_id, controller=load_baseline(baseline), **kwargs)
    stiffness = env.reset(seed=seed, options=options)[1]["params"]["wall_stiffness"]
    got = record(env_id, baseline, seed, {**options, "wall_stiffness": stiffness * (1 + 1e-6)}, kwargs, steps)
    assert _peak_relative_deviation(got["trace_force"], _case_arrays(label)["trace_force"]) > STABLE_RTOL
