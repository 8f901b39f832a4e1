"""Deprecated import paths of modules that moved into the layer subpackages.

``import fsmm_gym.physics`` still works: it warns (``DeprecationWarning``) and gives the module
``fsmm_gym.sim.physics`` itself (the same object, so pickles and ``isinstance`` keep working).
``fsmm_gym/__init__.py`` installs the finder first thing; ``MOVED_MODULES`` lists every old path.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

MOVED_MODULES = {
    "fsmm_gym.rig": "fsmm_gym.sim.rig",
    "fsmm_gym.kinematics": "fsmm_gym.sim.kinematics",
    "fsmm_gym.native": "fsmm_gym.sim.native",
    "fsmm_gym.physics": "fsmm_gym.sim.physics",
    "fsmm_gym.sensors": "fsmm_gym.sim.sensors",
    "fsmm_gym.rendering": "fsmm_gym.sim.rendering",
    "fsmm_gym.controller": "fsmm_gym.control.controller",
    "fsmm_gym.observation": "fsmm_gym.control.observation",
    "fsmm_gym.discrete": "fsmm_gym.control.discrete",
    "fsmm_gym.law": "fsmm_gym.control.law",
    "fsmm_gym.impedance": "fsmm_gym.control.impedance",
    "fsmm_gym.passivity": "fsmm_gym.control.passivity",
    "fsmm_gym.parameters": "fsmm_gym.tasks.parameters",
    "fsmm_gym.randomization": "fsmm_gym.tasks.randomization",
    "fsmm_gym.models": "fsmm_gym.tasks.models",
    "fsmm_gym.task": "fsmm_gym.tasks.force_step",
    "fsmm_gym.kernel": "fsmm_gym.batch.kernel",
    "fsmm_gym.core": "fsmm_gym.batch.core",
}


class _MovedModuleLoader(importlib.abc.Loader):
    """Loads an old path as the module at its new path (warning once per import of the old path)."""

    def __init__(self, new_name: str) -> None:
        self.new_name = new_name

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        warnings.warn(f"{spec.name} moved to {self.new_name}; import it from there (the old path will be removed)",
                      DeprecationWarning, stacklevel=2)
        return importlib.import_module(self.new_name)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the module at the new path is already executed."""


class MovedModuleFinder(importlib.abc.MetaPathFinder):
    """Finds the old paths of ``MOVED_MODULES``."""

    def find_spec(self, fullname: str, path=None, target=None) -> importlib.machinery.ModuleSpec | None:
        new_name = MOVED_MODULES.get(fullname)
        if new_name is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _MovedModuleLoader(new_name))


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, MovedModuleFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, MovedModuleFinder())
