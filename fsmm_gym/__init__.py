"""fsmm_gym: contact control benchmarks for flexible-structure-mounted manipulators.

Importing the package registers the environments with Gymnasium:

* ``FSMMContact-v0``: the 2-DOF lab rig of the report (Table 4.1) against a wall;
* ``FSMMContact1D-v0``: the 1-DOF contact model of the report (Fig 3.2).

Compiled code (numba) is cached in a folder named by a hash of the sources of every compiled
module (``COMPILED_MODULES``): numba's own cache tracks only the file of each function, not the
files of the functions it calls, so an edited physics or law would otherwise run stale.

It also routes MuJoCo's warnings (for example "Nan, Inf or huge value in QACC") to the
``fsmm_gym.mujoco`` logger instead of MuJoCo's default, which appends them to
``MUJOCO_LOG.TXT`` in the working directory. On Linux without a display it sets
``MUJOCO_GL=egl`` (unless set) before importing MuJoCo, so that ``render_mode="rgb_array"``
renders offscreen (``fsmm_gym.rendering``).
"""

import hashlib
import logging
import os
import sys
from pathlib import Path

if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    os.environ.setdefault("MUJOCO_GL", "egl")  # read by mujoco at import: headless rendering

import mujoco  # noqa: E402  (after MUJOCO_GL)
import numba  # noqa: E402
from gymnasium.envs.registration import register

__version__ = "0.1.0"

EPISODE_STEPS = 300  # 3 s at the default 100 Hz agent rate

# every module with compiled (numba) functions, relative to this folder
COMPILED_MODULES = ("native.py", "physics.py", "sensors.py", "discrete.py", "law.py", "observation.py", "task.py",
                    "impedance.py", "passivity.py", "kernel.py", "evaluation/policies.py")


def _compiled_cache_dir() -> str:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for name in COMPILED_MODULES:
        digest.update(name.encode() + b"\0" + (here / name).read_bytes())
    digest.update(f"{numba.__version__} {mujoco.__version__}".encode())
    root = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "fsmm_gym", "numba")
    return os.path.join(root, digest.hexdigest()[:16])


numba.config.CACHE_DIR = _compiled_cache_dir()

# Gymnasium's passive env checker is off: the envs pass gymnasium's and SB3's full check_env in
# the tests, and the passive checker turns the first step after a reset that raised (bad input,
# a named error) into a TypeError of its own.
register(id="FSMMContact-v0", entry_point="fsmm_gym.envs.contact_v0:FSMMContactRigEnv",
         vector_entry_point="fsmm_gym.envs.contact_v0:FSMMContactRigVectorEnv", max_episode_steps=EPISODE_STEPS,
         disable_env_checker=True)
register(id="FSMMContact1D-v0", entry_point="fsmm_gym.envs.contact_1d_v0:FSMMContact1DEnv",
         vector_entry_point="fsmm_gym.envs.contact_1d_v0:FSMMContact1DVectorEnv", max_episode_steps=EPISODE_STEPS,
         disable_env_checker=True)

ENV_IDS = ("FSMMContact-v0", "FSMMContact1D-v0")

MUJOCO_LOGGER = logging.getLogger("fsmm_gym.mujoco")


def _log_mujoco_warning(message: str) -> None:
    MUJOCO_LOGGER.warning("MuJoCo warning: %s", message)


mujoco.set_mju_user_warning(_log_mujoco_warning)
