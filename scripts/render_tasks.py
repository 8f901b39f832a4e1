"""Render docs/tasks.png, the README's picture of the task suite: one frame of each task under the
report's robust force-based law, at a moment that shows the task (the rendering reddens the wall
and grows an arrow with the contact force; the label names the task and its moment).

Run from the repository root: ``python scripts/render_tasks.py`` (offscreen: ``MUJOCO_GL=egl``,
which ``import fsmm_gym`` sets on a headless Linux machine).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np
from PIL import Image, ImageDraw

import fsmm_gym
from fsmm_gym.baselines import load_baseline

OUT = Path(__file__).resolve().parents[1] / "docs" / "tasks.png"
SIZE = 320
# (env id, seconds into the episode of the frame, options pinned for a telling episode)
MOMENTS = {
    "FSMMContact-v0": (1.5, {"wall_stiffness": 1e5}),
    "FSMMForceTracking-v0": (3.2, {"profile_kind": 1.0, "sine_frequency_hz": 1.0}),
    "FSMMContactAcquisition-v0": (0.3, {"approach_gap_m": 0.04}),
    "FSMMBaseShaker-v0": (3.0, {"shaker_amplitude_n": 20.0, "shaker_ratio_1": 1.0}),
    "FSMMLayeredWall-v0": (2.0, {"layer_kind": 0.0, "wall_stiffness": 1e4}),
    "FSMMSurfaceFollow-v0": (3.0, {"slide_speed_m_s": 0.06}),
    "FSMMDegradedSensing-v0": (1.5, {"ft_delay_s": 0.02}),
}


def frame(env_id: str, at_s: float, options: dict[str, float]) -> np.ndarray:
    env = gym.make(env_id, controller=load_baseline("robust_force_fig4_7"), render_mode="rgb_array",
                   width=SIZE, height=SIZE)
    env.reset(seed=0, options=options)
    for _ in range(int(round(at_s / env.unwrapped.dt))):
        env.step(np.zeros(env.action_space.shape, np.float32))
    image = Image.fromarray(env.render())
    env.close()
    ImageDraw.Draw(image).text((6, 6), f"{env_id}  t = {at_s:g} s", fill=(0, 0, 0))
    return np.asarray(image)


if __name__ == "__main__":
    assert set(MOMENTS) == {"FSMMContact-v0", *fsmm_gym.TASK_ENV_IDS}, "a task without a picture"
    frames = [frame(env_id, *moment) for env_id, moment in MOMENTS.items()]
    frames.append(np.full_like(frames[0], 255))  # 8 tiles: 2 rows of 4
    rows = [np.concatenate(frames[i:i + 4], axis=1) for i in (0, 4)]
    imageio.imwrite(OUT, np.concatenate(rows, axis=0))
    print(OUT)
