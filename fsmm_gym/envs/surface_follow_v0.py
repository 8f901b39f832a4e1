"""FSMMSurfaceFollow-v0: the 2-DOF rig sliding along a rough wall (issue 18, task 5)."""

from __future__ import annotations

from fsmm_gym.envs.contact_v0 import FSMMContactRigEnv, FSMMContactRigVectorEnv
from fsmm_gym.identity import SURFACE_FOLLOW_STEPS
from fsmm_gym.tasks.surface_follow import SurfaceFollowTask


class FSMMSurfaceFollowEnv(FSMMContactRigEnv):
    __doc__ = """``FSMMContact-v0``'s rig and spaces on the task ``fsmm_gym.tasks.surface_follow.SurfaceFollowTask``:
    hold 15-30 N while the set-point slides 10 cm along the wall and back at 2-10 cm/s, with
    Coulomb friction 0.1-1.0, stiffness and friction per patch, a tilt of up to 2 degrees and a
    waviness; 6 s episodes (600 agent steps); the observation adds ``setpoint_offset`` (/ 0.1 m)
    after the entries of ``FSMMContact-v0``; ``info["tangential_error_m"]``.

    ## Action Space""" + (FSMMContactRigEnv.__doc__ or "").split("## Action Space", 1)[1]

    default_task = SurfaceFollowTask
    episode_steps = SURFACE_FOLLOW_STEPS


class FSMMSurfaceFollowVectorEnv(FSMMContactRigVectorEnv):
    """``num_envs`` episodes of ``FSMMSurfaceFollow-v0`` in one batched core (``fsmm_gym.envs.vector``)."""

    env_class = FSMMSurfaceFollowEnv
