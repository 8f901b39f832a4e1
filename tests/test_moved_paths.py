"""The pre-subpackage import paths keep working as deprecated aliases (issue 17, item 4)."""

from __future__ import annotations

import importlib
import pickle
import subprocess
import sys

import pytest

from fsmm_gym.moved import MOVED_MODULES


@pytest.mark.parametrize("old", sorted(MOVED_MODULES))
def test_an_old_path_warns_and_is_the_new_module(old):
    new = importlib.import_module(MOVED_MODULES[old])
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=f"{old} moved to {MOVED_MODULES[old]}"):
        alias = importlib.import_module(old)
    assert alias is new


def test_from_imports_of_old_paths_give_the_same_objects():
    code = ("import warnings; warnings.simplefilter('error', DeprecationWarning)\n"
            "import fsmm_gym\n"
            "from fsmm_gym.batch.core import BatchedCore\n"
            "warnings.simplefilter('ignore', DeprecationWarning)\n"
            "from fsmm_gym.core import BatchedCore as Old\n"
            "from fsmm_gym.task import ContactTask\n"
            "from fsmm_gym.tasks.force_step import ContactTask as New\n"
            "assert Old is BatchedCore and ContactTask is New\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_objects_pickled_under_an_old_path_load():
    from fsmm_gym.tasks.force_step import RewardWeights  # defined in tasks.contact_terms, re-exported

    # protocol 0 names the class as text lines ("c<module>\n<name>\n"), as a pickle of 0.1.0 did
    data = pickle.dumps(RewardWeights(force=2.0), protocol=0)
    old = data.replace(b"cfsmm_gym.tasks.contact_terms\n", b"cfsmm_gym.task\n")
    assert old != data
    sys.modules.pop("fsmm_gym.task", None)
    with pytest.warns(DeprecationWarning, match="fsmm_gym.task moved"):
        assert pickle.loads(old) == RewardWeights(force=2.0)


def test_every_new_path_exists_and_no_old_file_is_left():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    for old, new in MOVED_MODULES.items():
        assert (root / (new.replace(".", "/") + ".py")).is_file(), new
        assert not (root / (old.replace(".", "/") + ".py")).exists(), old
