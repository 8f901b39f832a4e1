"""Render docs/rig.png, the README's picture: both envs pressing on the wall under the robust force law.

Run from the repository root: ``python scripts/render_rig.py`` (offscreen: ``MUJOCO_GL=egl``,
which ``import fsmm_gym`` sets on a headless Linux machine).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.baselines import load_baseline
from fsmm_gym.demo import DEFAULT_BASELINES

OUT = Path(__file__).resolve().parents[1] / "docs" / "rig.png"
STEPS = 150  # 1.5 s: after the force step at 1 s, in steady contact


def frame(env_id: str) -> np.ndarray:
    env = gym.make(env_id, controller=load_baseline(DEFAULT_BASELINES[env_id]), render_mode="rgb_array",
                   width=400, height=400)
    env.reset(seed=0, options={"wall_stiffness": 1e5})
    for _ in range(STEPS):
        env.step(np.zeros(env.action_space.shape, np.float32))
    image = env.render()
    env.close()
    return image


if __name__ == "__main__":
    OUT.parent.mkdir(exist_ok=True)
    imageio.imwrite(OUT, np.concatenate([frame("FSMMContact-v0"), frame("FSMMContact1D-v0")], axis=1))
    print(OUT)
