"""fsmm_gym: contact control benchmarks for flexible-structure-mounted manipulators.

Importing the package registers the environments with Gymnasium:

* ``FSMMContact-v0``: the 2-DOF lab rig of the report (Table 4.1) against a wall;
* ``FSMMContact1D-v0``: the 1-DOF contact model of the report (Fig 3.2).

It also routes MuJoCo's warnings (for example "Nan, Inf or huge value in QACC") to the
``fsmm_gym.mujoco`` logger instead of MuJoCo's default, which appends them to
``MUJOCO_LOG.TXT`` in the working directory. On Linux without a display it sets
``MUJOCO_GL=egl`` (unless set) before importing MuJoCo, so that ``render_mode="rgb_array"``
renders offscreen (``fsmm_gym.rendering``).
"""

import logging
import os
import sys

if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    os.environ.setdefault("MUJOCO_GL", "egl")  # read by mujoco at import: headless rendering

import mujoco  # noqa: E402  (after MUJOCO_GL)
from gymnasium.envs.registration import register

__version__ = "0.1.0"

EPISODE_STEPS = 300  # 3 s at the default 100 Hz agent rate

register(id="FSMMContact-v0", entry_point="fsmm_gym.envs.contact_v0:FSMMContactRigEnv",
         vector_entry_point="fsmm_gym.envs.contact_v0:FSMMContactRigVectorEnv", max_episode_steps=EPISODE_STEPS)
register(id="FSMMContact1D-v0", entry_point="fsmm_gym.envs.contact_1d_v0:FSMMContact1DEnv",
         vector_entry_point="fsmm_gym.envs.contact_1d_v0:FSMMContact1DVectorEnv", max_episode_steps=EPISODE_STEPS)

ENV_IDS = ("FSMMContact-v0", "FSMMContact1D-v0")

MUJOCO_LOGGER = logging.getLogger("fsmm_gym.mujoco")


def _log_mujoco_warning(message: str) -> None:
    MUJOCO_LOGGER.warning("MuJoCo warning: %s", message)


mujoco.set_mju_user_warning(_log_mujoco_warning)
