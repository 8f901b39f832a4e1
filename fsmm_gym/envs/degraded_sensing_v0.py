"""FSMMDegradedSensing-v0: FSMMContact-v0's force step with a degraded F/T sensor (issue 18, task 6)."""

from __future__ import annotations

from fsmm_gym.envs.contact_v0 import FSMMContactRigEnv, FSMMContactRigVectorEnv
from fsmm_gym.identity import EPISODE_STEPS
from fsmm_gym.tasks.degraded_sensing import DegradedSensingTask


class FSMMDegradedSensingEnv(FSMMContactRigEnv):
    __doc__ = """``FSMMContact-v0``'s rig, spaces, observation and force step on the task
    ``fsmm_gym.tasks.degraded_sensing.DegradedSensingTask``: the F/T reading is delayed 0-20 ms,
    low-passed at 50-200 Hz and biased by +-1 N drifting at +-0.5 N/s along the wall normal, drawn per
    episode and not observed; 3 s episodes (300 agent steps).

    ## Action Space""" + (FSMMContactRigEnv.__doc__ or "").split("## Action Space", 1)[1]

    default_task = DegradedSensingTask
    episode_steps = EPISODE_STEPS


class FSMMDegradedSensingVectorEnv(FSMMContactRigVectorEnv):
    """``num_envs`` episodes of ``FSMMDegradedSensing-v0`` in one batched core (``fsmm_gym.envs.vector``)."""

    env_class = FSMMDegradedSensingEnv
