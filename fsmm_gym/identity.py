"""What the package is called by: its version, its env ids and their episode length.

Defined here, below every layer, and re-exported by ``fsmm_gym/__init__.py``, so that modules
needing them do not import the package root (the top layer, which registers the envs).
"""

__version__ = "0.1.0"

EPISODE_STEPS = 300  # 3 s at the default 100 Hz agent rate

ENV_IDS = ("FSMMContact-v0", "FSMMContact1D-v0")  # the benchmark's envs (FSMMContactResidual-v0 is their rl-zoo3 face)
# the tasks of the suite (issue 18) on the rig, each a Task of fsmm_gym/tasks and its env id
TASK_ENV_IDS = ("FSMMForceTracking-v0", "FSMMContactAcquisition-v0", "FSMMBaseShaker-v0", "FSMMLayeredWall-v0",
                "FSMMSurfaceFollow-v0", "FSMMDegradedSensing-v0")
FORCE_TRACKING_STEPS = BASE_SHAKER_STEPS = 600  # 6 s at the default 100 Hz agent rate
CONTACT_ACQUISITION_STEPS = LAYERED_WALL_STEPS = 400  # 4 s
SURFACE_FOLLOW_STEPS = 600  # 6 s
