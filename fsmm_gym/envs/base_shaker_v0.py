"""FSMMBaseShaker-v0: the 2-DOF rig holding its contact while a shaker drives the base (issue 18, task 3)."""

from __future__ import annotations

from fsmm_gym.envs.contact_v0 import FSMMContactRigEnv, FSMMContactRigVectorEnv
from fsmm_gym.identity import BASE_SHAKER_STEPS
from fsmm_gym.tasks.base_shaker import BaseShakerTask


class FSMMBaseShakerEnv(FSMMContactRigEnv):
    __doc__ = """``FSMMContact-v0``'s rig, spaces and observation on the task
    ``fsmm_gym.tasks.base_shaker.BaseShakerTask``: hold 20–30 N while, from 1.5 s, an external force
    of 5–20 N along X drives the platform near its mode (a sine switching frequency, or a chirp over
    0.5–1.5 × the mode); 6 s episodes (600 agent steps).

    ## Action Space""" + (FSMMContactRigEnv.__doc__ or "").split("## Action Space", 1)[1]

    default_task = BaseShakerTask
    episode_steps = BASE_SHAKER_STEPS


class FSMMBaseShakerVectorEnv(FSMMContactRigVectorEnv):
    """``num_envs`` episodes of ``FSMMBaseShaker-v0`` in one batched core (``fsmm_gym.envs.vector``)."""

    env_class = FSMMBaseShakerEnv
