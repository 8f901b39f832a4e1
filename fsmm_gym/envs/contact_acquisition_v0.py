"""FSMMContactAcquisition-v0: the 2-DOF rig approaching the wall from free space (issue 18, task 2)."""

from __future__ import annotations

from fsmm_gym.envs.contact_v0 import FSMMContactRigEnv, FSMMContactRigVectorEnv
from fsmm_gym.identity import CONTACT_ACQUISITION_STEPS
from fsmm_gym.tasks.contact_acquisition import ContactAcquisitionTask


class FSMMContactAcquisitionEnv(FSMMContactRigEnv):
    __doc__ = """``FSMMContact-v0``'s rig, spaces and observation on the task
    ``fsmm_gym.tasks.contact_acquisition.ContactAcquisitionTask``: each episode starts 0.5–5 cm
    (unknown) from the wall, at rest, with a 15–40 N target from the start; approach, touch and
    regulate; 4 s episodes (400 agent steps); ``info["step_contact_start_s"]``.

    ## Action Space""" + (FSMMContactRigEnv.__doc__ or "").split("## Action Space", 1)[1]

    default_task = ContactAcquisitionTask
    episode_steps = CONTACT_ACQUISITION_STEPS


class FSMMContactAcquisitionVectorEnv(FSMMContactRigVectorEnv):
    """``num_envs`` episodes of ``FSMMContactAcquisition-v0`` in one batched core (``fsmm_gym.envs.vector``)."""

    env_class = FSMMContactAcquisitionEnv
