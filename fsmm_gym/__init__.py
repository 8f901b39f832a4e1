"""fsmm_gym: contact control benchmarks for flexible-structure-mounted manipulators.

Importing the package registers the environments with Gymnasium:

* ``FSMMContact-v0``: the 2-DOF lab rig of the report (Table 4.1) against a wall;
* ``FSMMContact1D-v0``: the 1-DOF contact model of the report (Fig 3.2);
* ``FSMMContactResidual-v0``: ``FSMMContact-v0`` with the inner controller named by the kwarg
  ``baseline`` (default ``robust_force_fig4_7``), for rl-zoo3's data-only ``env_kwargs``.

``controller=`` of every env takes a controller object or the name of a ``configs/baselines``
config (``"robust_force_fig4_7"``); a baseline pinned to the other task dimension is refused
with the name of the shipped config that fits.

Compiled code (numba) is cached in a folder named by a hash of every ``.py`` file of the package
(``compiled_sources_digest``): numba's own cache tracks only the file of each function, not the
files of the functions it calls nor the module constants compiled in (``rig.py``'s link lengths),
so an edited physics, law or rig would otherwise run stale. The folder is under
``NUMBA_CACHE_DIR`` or ``$XDG_CACHE_HOME/fsmm_gym/numba``; if that cannot be written (numba would
then fall back to the in-tree ``__pycache__``, keyed per file), a ``CompiledCacheWarning`` says
so and a private temporary folder is used instead, also by worker processes (through
``NUMBA_CACHE_DIR``), and removed at exit.

It also routes MuJoCo's warnings (for example "Nan, Inf or huge value in QACC") to the
``fsmm_gym.mujoco`` logger instead of MuJoCo's default, which appends them to
``MUJOCO_LOG.TXT`` in the working directory. On Linux without a display it sets
``MUJOCO_GL=egl`` (unless set) before importing MuJoCo, so that ``render_mode="rgb_array"``
renders offscreen (``fsmm_gym.sim.rendering``).
"""

import atexit
import hashlib
import logging
import os
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    os.environ.setdefault("MUJOCO_GL", "egl")  # read by mujoco at import: headless rendering

import mujoco  # noqa: E402  (after MUJOCO_GL)
import numba  # noqa: E402
from gymnasium.envs.registration import register

from fsmm_gym.identity import (BASE_SHAKER_STEPS, CONTACT_ACQUISITION_STEPS, ENV_IDS, EPISODE_STEPS,  # noqa: E402
                               FORCE_TRACKING_STEPS, LAYERED_WALL_STEPS, SURFACE_FOLLOW_STEPS, TASK_ENV_IDS,
                               __version__)  # noqa: E402  (re-exported)
from fsmm_gym.moved import install as _install_moved_paths  # noqa: E402

_install_moved_paths()  # the pre-0.2 import paths (fsmm_gym.physics, ...) as deprecated aliases


class CompiledCacheWarning(UserWarning):
    """The compiled-code cache folder cannot be written; a private temporary folder is used instead."""


def compiled_sources_digest(package: Path) -> str:
    """Short SHA-256 over the relative paths and bytes of every ``.py`` file under ``package`` (sorted),
    and the numba and mujoco versions: the name of the compiled-code cache folder.

    Every source counts, not a hand-kept list of compiled modules: a kernel also reads the
    functions and constants of the modules it imports.
    """
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    digest.update(f"{numba.__version__} {mujoco.__version__}".encode())
    return digest.hexdigest()[:16]


def _writable(folder: str) -> bool:
    """Whether ``folder`` exists or can be made, and a file can be created in it (tried, not guessed)."""
    try:
        os.makedirs(folder, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError:
        return False
    return True


def _compiled_cache_dir() -> str:
    """The compiled-code cache folder of this package's sources, made and checked writable.

    If the folder under ``NUMBA_CACHE_DIR`` (or the XDG default) cannot be written, warns
    (``CompiledCacheWarning``) and points ``NUMBA_CACHE_DIR`` at a private temporary folder,
    which worker processes then share, and which is removed at exit.
    """
    digest = compiled_sources_digest(Path(__file__).resolve().parent)
    root = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "fsmm_gym", "numba")
    folder = os.path.join(root, digest)
    if _writable(folder):
        return folder
    private = tempfile.mkdtemp(prefix="fsmm_gym-numba-")
    atexit.register(shutil.rmtree, private, True)
    warnings.warn(f"the compiled-code cache folder {folder!r} cannot be written; compiling into the private "
                  f"temporary folder {private!r} instead, for this process and its workers (compiled code is "
                  "not kept after exit: set NUMBA_CACHE_DIR to a writable folder to keep it)",
                  CompiledCacheWarning, stacklevel=2)
    os.environ["NUMBA_CACHE_DIR"] = private
    numba.config.reload_config()  # now, so that the compiler's reload does not reset CACHE_DIR to the bare root
    return os.path.join(private, digest)


numba.config.CACHE_DIR = _compiled_cache_dir()

from fsmm_gym.control.controller import register_controller_names  # noqa: E402  (modules after the cache folder is set)

# Gymnasium's passive env checker is off: the envs pass gymnasium's and SB3's full check_env in
# the tests, and the passive checker turns the first step after a reset that raised (bad input,
# a named error) into a TypeError of its own.
register(id="FSMMContact-v0", entry_point="fsmm_gym.envs.contact_v0:FSMMContactRigEnv",
         vector_entry_point="fsmm_gym.envs.contact_v0:FSMMContactRigVectorEnv", max_episode_steps=EPISODE_STEPS,
         disable_env_checker=True)
register(id="FSMMContact1D-v0", entry_point="fsmm_gym.envs.contact_1d_v0:FSMMContact1DEnv",
         vector_entry_point="fsmm_gym.envs.contact_1d_v0:FSMMContact1DVectorEnv", max_episode_steps=EPISODE_STEPS,
         disable_env_checker=True)

# the suite's tasks (fsmm_gym/tasks): the rig's envs with another default task, each in
# fsmm_gym/envs/<module>.py as <Stem>Env and <Stem>VectorEnv. FSMMDegradedSensing-v0 is FSMMContact-v0's
# force step with a degraded F/T sensor (its own id, not FSMMContact-v1: Gymnasium would call every
# FSMMContact-v0 out of date, and v0 is not replaced).
_TASK_ENVS = (  # (id, module, class stem, episode steps)
    ("FSMMForceTracking-v0", "force_tracking_v0", "FSMMForceTracking", FORCE_TRACKING_STEPS),
    ("FSMMContactAcquisition-v0", "contact_acquisition_v0", "FSMMContactAcquisition", CONTACT_ACQUISITION_STEPS),
    ("FSMMBaseShaker-v0", "base_shaker_v0", "FSMMBaseShaker", BASE_SHAKER_STEPS),
    ("FSMMLayeredWall-v0", "layered_wall_v0", "FSMMLayeredWall", LAYERED_WALL_STEPS),
    ("FSMMSurfaceFollow-v0", "surface_follow_v0", "FSMMSurfaceFollow", SURFACE_FOLLOW_STEPS),
    ("FSMMDegradedSensing-v0", "degraded_sensing_v0", "FSMMDegradedSensing", EPISODE_STEPS),
)
for _id, _module, _stem, _steps in _TASK_ENVS:
    register(id=_id, entry_point=f"fsmm_gym.envs.{_module}:{_stem}Env",
             vector_entry_point=f"fsmm_gym.envs.{_module}:{_stem}VectorEnv", max_episode_steps=_steps,
             disable_env_checker=True)
del _id, _module, _stem, _steps

# FSMMContact-v0 with an inner controller named by a plain-string kwarg (``baseline``), for tools
# whose env kwargs hold data only (rl-zoo3); its entry point lives with the training envs.
register(id="FSMMContactResidual-v0", entry_point="fsmm_gym.agents.envs:make_residual_env",
         max_episode_steps=EPISODE_STEPS, disable_env_checker=True)


def _baseline_controller(name: str):
    """The controller of a ``configs/baselines`` name or YAML path (``fsmm_gym.baselines.load_baseline``).

    The names ``controller=`` takes (``fsmm_gym.control.controller.register_controller_names``): the
    baselines sit above the envs, so the package, above both, hands the envs their loader.
    """
    from fsmm_gym.baselines import load_baseline

    return load_baseline(name)


register_controller_names(_baseline_controller)

MUJOCO_LOGGER = logging.getLogger("fsmm_gym.mujoco")


def _log_mujoco_warning(message: str) -> None:
    MUJOCO_LOGGER.warning("MuJoCo warning: %s", message)


mujoco.set_mju_user_warning(_log_mujoco_warning)
