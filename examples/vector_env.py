"""16 episodes in one batched core; mean cost and force error per sub-env after 3 s."""

import gymnasium as gym
import numpy as np

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines import load_baseline

n = 16
venv = gym.make_vec("FSMMContact-v0", num_envs=n, vectorization_mode="vector_entry_point",
                    controller=load_baseline("robust_force_fig4_7"))
obs, info = venv.reset(seed=0)
cost = np.zeros(n)
for _ in range(299):  # the last step of an episode is step 300; stay inside the first episode
    obs, reward, terminated, truncated, info = venv.step(np.zeros((n, 2), np.float32))
    cost += info["cost"]
error = np.abs(info["contact_force"] - info["target_force"]) / info["target_force"]
print(f"mean relative force error {error.mean():.3f}, mean cost per step {cost.mean() / 299:.4f}")
venv.close()
