"""FSMMForceTracking-v0: the 2-DOF rig following time-varying normal-force profiles (issue 18, task 1)."""

from __future__ import annotations

from fsmm_gym.envs.contact_v0 import FSMMContactRigEnv, FSMMContactRigVectorEnv
from fsmm_gym.identity import FORCE_TRACKING_STEPS
from fsmm_gym.tasks.force_tracking import ForceTrackingTask


class FSMMForceTrackingEnv(FSMMContactRigEnv):
    __doc__ = """``FSMMContact-v0``'s rig and spaces on the task ``fsmm_gym.tasks.force_tracking.ForceTrackingTask``:
    after the preload, a ramp, sine, chirp or multi-step profile of the normal force, drawn per
    episode; 6 s episodes (600 agent steps); the observation adds ``target_preview`` (the target
    50 ms ahead, / 50 N) after the entries of ``FSMMContact-v0``.

    ## Action Space""" + (FSMMContactRigEnv.__doc__ or "").split("## Action Space", 1)[1]

    default_task = ForceTrackingTask
    episode_steps = FORCE_TRACKING_STEPS


class FSMMForceTrackingVectorEnv(FSMMContactRigVectorEnv):
    """``num_envs`` episodes of ``FSMMForceTracking-v0`` in one batched core (``fsmm_gym.envs.vector``)."""

    env_class = FSMMForceTrackingEnv
