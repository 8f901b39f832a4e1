"""Record reference trajectories of the envs (run once against a trusted version).

``tests/data/reference_trajectories.npz`` holds, per case, the observations, rewards, actions,
info scalars and 1 kHz traces, and under ``__platform__`` the platform fingerprint
(``fsmm_gym.platform_info``) of the machine that recorded them. ``tests/test_reference_trajectories.py``
compares the envs with them bit for bit on a machine with that fingerprint and with stated
tolerances on any other (another CPU or libm changes the last bits).

History: first recorded with the per-episode Python env of fsmm_gym 0.1.0 (commit c8143d9,
mujoco 4.0.1); re-recorded with the batched core (mujoco 4.1.0, AMD EPYC znver3, glibc 2.36)
to store the fingerprint, after checking that it matched the first recording within the
test's tolerances (largest deviation on the stable cases 6e-13 of the peak); re-recorded for
issue 17 (the task-space inertia in closed form, compiled, instead of LAPACK's) after matching
the previous recording within them (stable cases 8e-13; the 1-D cases unchanged).
Run ``python scripts/record_reference_trajectories.py`` only when a change is meant to move
trajectories, and say why in the commit.
"""

from __future__ import annotations

import json
import sys

import gymnasium as gym
import numpy as np

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines import load_baseline
from fsmm_gym.platform_info import platform_fingerprint

PLATFORM_KEY = "__platform__"  # the recording machine's fingerprint, as JSON

# (label, env id, baseline or None, reset seed, options, env kwargs, steps)
CASES = [
    ("rf_2d", "FSMMContact-v0", "robust_force_fig4_7", 11, {}, {}, 300),
    ("f_2d_stiff", "FSMMContact-v0", "force_fig4_5", 12, {"wall_stiffness": 5.6e4}, {"randomize": False}, 300),
    ("af_2d", "FSMMContact-v0", "accel_feedback_fig4_5", 13, {}, {}, 200),
    ("p_2d", "FSMMContact-v0", "position_fig4_8", 14, {"wall_stiffness": 1e5}, {}, 200),
    ("rp_2d", "FSMMContact-v0", "robust_position_fig4_9", 15, {}, {}, 200),
    ("rf6_2d_nonoise", "FSMMContact-v0", "robust_force_fig4_6", 16, {}, {"sensor_noise": False}, 200),
    ("none_2d", "FSMMContact-v0", None, 17, {}, {}, 150),
    ("f_1d", "FSMMContact1D-v0", "force_1d", 18, {}, {}, 200),
    ("rp_1d", "FSMMContact1D-v0", "robust_position_1d", 19, {}, {}, 200),
    ("af_1d", "FSMMContact1D-v0", "accel_feedback_1d", 20, {}, {"privileged_observation": True}, 150),
    ("none_1d", "FSMMContact1D-v0", None, 21, {}, {}, 150),
]
INFO_SCALARS = ("contact_force", "measured_force", "penetration", "actuator_saturation_fraction",
                "reward_force_tracking", "reward_vibration", "reward_residual_effort", "reward_contact_loss")


def record(env_id, baseline, seed, options, kwargs, steps):
    controller = load_baseline(baseline) if baseline else None
    env = gym.make(env_id, controller=controller, record_trace=True, **kwargs)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed, options=options)
    out = {k: [] for k in ("obs", "reward", "action", "trace_force", "trace_acc", *INFO_SCALARS)}
    out["obs"].append(obs)
    for _ in range(steps):
        action = np.clip(rng.normal(0.0, 0.3, env.action_space.shape), -1.2, 1.2).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        out["obs"].append(obs)
        out["reward"].append(reward)
        out["action"].append(action)
        for k in INFO_SCALARS:
            out[k].append(info[k])
        out["trace_force"].append(info["trace"]["contact_force"])
        out["trace_acc"].append(info["trace"]["base_acceleration"])
        if terminated or truncated:
            break
    return {k: np.asarray(v) for k, v in out.items()}


def main(path: str = "tests/data/reference_trajectories.npz") -> None:
    arrays = {}
    for label, env_id, baseline, seed, options, kwargs, steps in CASES:
        for key, value in record(env_id, baseline, seed, options, kwargs, steps).items():
            arrays[f"{label}/{key}"] = value
        print(label, len(arrays[f"{label}/reward"]), "steps")
    arrays[PLATFORM_KEY] = np.array(json.dumps(platform_fingerprint(), sort_keys=True))
    np.savez_compressed(path, **arrays)


if __name__ == "__main__":
    main(*sys.argv[1:])
