"""One episode of FSMMContact-v0 with the robust force-based law and a zero residual."""

import gymnasium as gym
import numpy as np

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.baselines import load_baseline

env = gym.make("FSMMContact-v0", controller=load_baseline("robust_force_fig4_7"))
obs, info = env.reset(seed=0, options={"wall_stiffness": 2e5})
for _ in range(300):  # 3 s at 100 Hz
    obs, reward, terminated, truncated, info = env.step(np.zeros(2, np.float32))
    if terminated or truncated:
        break
print(f"contact force {info['contact_force']:.2f} N, target {info['target_force']:.2f} N")
env.close()
