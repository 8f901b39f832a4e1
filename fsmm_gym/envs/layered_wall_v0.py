"""FSMMLayeredWall-v0: the 2-DOF rig's force step on a layered wall (issue 18, task 4)."""

from __future__ import annotations

from fsmm_gym.envs.contact_v0 import FSMMContactRigEnv, FSMMContactRigVectorEnv
from fsmm_gym.identity import LAYERED_WALL_STEPS
from fsmm_gym.tasks.layered_wall import LayeredWallTask


class FSMMLayeredWallEnv(FSMMContactRigEnv):
    __doc__ = """``FSMMContact-v0``'s rig, spaces and observation on the task
    ``fsmm_gym.tasks.layered_wall.LayeredWallTask``: the force step of ``FSMMContact-v0`` on a wall
    whose stiffness changes at an unknown depth under its surface (a skin that breaks into a core
    10-1000x softer, or a soft layer on a plate 10-1000x stiffer), met during the step; 4 s
    episodes (400 agent steps).

    ## Action Space""" + (FSMMContactRigEnv.__doc__ or "").split("## Action Space", 1)[1]

    default_task = LayeredWallTask
    episode_steps = LAYERED_WALL_STEPS


class FSMMLayeredWallVectorEnv(FSMMContactRigVectorEnv):
    """``num_envs`` episodes of ``FSMMLayeredWall-v0`` in one batched core (``fsmm_gym.envs.vector``)."""

    env_class = FSMMLayeredWallEnv
