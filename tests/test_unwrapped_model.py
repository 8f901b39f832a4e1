"""``env.unwrapped.model`` / ``.data`` are the slot's ``mujoco.MjModel`` / ``MjData``, as on Gymnasium's MuJoCo
envs (issue 20, item 10); the contact model that builds the core is ``contact_model``."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import fsmm_gym
from fsmm_gym.tasks.models import OneDofModel, RigModel


@pytest.mark.parametrize("env_id, contact_model", [("FSMMContact-v0", RigModel), ("FSMMContact1D-v0", OneDofModel)])
def test_model_and_data_are_the_slots_mujoco_structs(env_id, contact_model):
    env = gym.make(env_id, physics_timestep_s=0.00025)
    u = env.unwrapped
    assert isinstance(u.model, mujoco.MjModel) and isinstance(u.data, mujoco.MjData)
    assert u.model.opt.timestep == 0.00025
    assert isinstance(u.contact_model, contact_model) and type(u).contact_model is u.contact_model
    env.reset(seed=0)
    t0 = u.data.time
    env.step(np.zeros(env.action_space.shape, np.float32))
    assert u.data.time == pytest.approx(t0 + u.dt)  # live: the step advanced this MjData
    assert env.get_wrapper_attr("model") is u.model


def test_the_model_carries_the_episodes_parameters():
    env = gym.make("FSMMContact1D-v0").unwrapped
    for seed in (0, 1):
        _, info = env.reset(seed=seed)
        assert env.model.body_mass[env.model.body("end_effector").id] == info["params"]["ee_mass"]


def test_the_vector_env_names_the_contact_model_too():
    env = gym.make_vec("FSMMContact-v0", num_envs=2, vectorization_mode="vector_entry_point")
    assert env.unwrapped.core.model is fsmm_gym.envs.contact_v0.FSMMContactRigEnv.contact_model
