"""No stale number survives an edit (issue 16, section 2): the compiled-code cache folder and the
episode cache are keyed on every source that decides a result, a suite's env id keeps its own
records, and member labels cannot collide or leave the entry's folder."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import fsmm_gym
from fsmm_gym.errors import ConfigFileError
from fsmm_gym.evaluation import cache, runner
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.runner import evaluate
from fsmm_gym.evaluation.suites import load_suite

PACKAGE = Path(fsmm_gym.__file__).resolve().parent

# Run in a fresh interpreter: import the package with warnings recorded, then report where numba
# caches (after the reload the compiler does before each compile), whether a locator for a package
# module points there, and what a child process (a leaderboard worker) sees.
PROBE = r"""
import json, os, subprocess, sys, tempfile, warnings
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import fsmm_gym
import numba
from numba.core.caching import UserProvidedCacheLocator
import fsmm_gym.sim.physics

numba.config.reload_config()
locator = UserProvidedCacheLocator.from_function(lambda: 0, fsmm_gym.sim.physics.__file__)
child = subprocess.run([sys.executable, "-c", sys.argv[1]], capture_output=True, text=True, check=True) \
    if len(sys.argv) > 1 else None
print(json.dumps({"warnings": [(w.category.__name__, str(w.message)) for w in caught],
                  "cache_dir": numba.config.CACHE_DIR,
                  "locator": locator.get_cache_path() if locator is not None else None,
                  "child": json.loads(child.stdout.splitlines()[-1]) if child else None}))
"""


def _probe(numba_cache_dir: str, child: bool = True) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": numba_cache_dir}
    args = [sys.executable, "-c", PROBE] + ([PROBE] if child else [])
    done = subprocess.run(args, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def _unwritable(tmp_path: Path, how: str) -> Path:
    if how == "under-a-file":  # cannot be made, even by root
        (tmp_path / "a_file").write_text("")
        return tmp_path / "a_file" / "cache"
    folder = tmp_path / "read_only"
    folder.mkdir()
    folder.chmod(0o555)  # pytest's tmp_path cleanup deletes it all the same
    try:
        (folder / "probe").write_text("")
    except OSError:
        return folder
    pytest.skip("this user (root?) writes into a 0o555 folder; 'under-a-file' covers it")


@pytest.mark.parametrize("how", ["under-a-file", "read-only-folder"])
def test_an_unwritable_numba_cache_dir_warns_and_compiles_into_a_private_folder_the_workers_share(tmp_path, how):
    bad = _unwritable(tmp_path, how)
    seen = _probe(str(bad))
    (category, message), = seen["warnings"]
    assert category == "CompiledCacheWarning" and str(bad) in message
    cache_dir = Path(seen["cache_dir"])
    assert not cache_dir.is_relative_to(bad) and not cache_dir.is_relative_to(PACKAGE)  # not __pycache__
    assert seen["locator"] is not None and Path(seen["locator"]).is_relative_to(cache_dir)
    assert cache_dir.name == fsmm_gym.compiled_sources_digest(PACKAGE)  # still keyed by the sources
    assert seen["child"]["warnings"] == [] and seen["child"]["cache_dir"] == seen["cache_dir"]
    assert not cache_dir.parent.exists()  # the private folder is removed at exit


def test_a_writable_numba_cache_dir_is_used_without_a_warning(tmp_path):
    seen = _probe(str(tmp_path / "numba"), child=False)
    assert seen["warnings"] == []
    assert seen["cache_dir"] == str(tmp_path / "numba" / fsmm_gym.compiled_sources_digest(PACKAGE))
    assert Path(seen["locator"]).is_relative_to(seen["cache_dir"])


@pytest.fixture
def package_copy(tmp_path) -> Path:
    """A copy of the package's sources (no caches) in a folder named ``fsmm_gym``."""
    copy = tmp_path / "fsmm_gym"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def _compiled_modules(package: Path) -> list[str]:
    return sorted(p.relative_to(package).as_posix() for p in package.rglob("*.py") if "@njit" in p.read_text())


def test_the_compiled_cache_folder_changes_with_every_source_the_kernels_read(package_copy):
    """sim/rig.py has no compiled function but its link lengths are compiled in; none is listed by hand."""
    digest = fsmm_gym.compiled_sources_digest(package_copy)
    assert digest == fsmm_gym.compiled_sources_digest(PACKAGE)  # does not depend on where the package is
    compiled = _compiled_modules(package_copy)
    assert "sim/physics.py" in compiled and "evaluation/policies.py" in compiled
    for name in ["sim/rig.py", *compiled]:
        path = package_copy / name
        original = path.read_bytes()
        path.write_bytes(original.replace(b"\n", b"\n ", 1))
        assert fsmm_gym.compiled_sources_digest(package_copy) != digest, name
        path.write_bytes(original)
    assert fsmm_gym.compiled_sources_digest(package_copy) == digest
    (package_copy / "envs" / "new_module.py").write_text("LINK = 1.0\n")  # a new module counts too
    assert fsmm_gym.compiled_sources_digest(package_copy) != digest


@pytest.fixture
def sources_from(monkeypatch):
    """Point the episode cache's ``fsmm_gym`` sources at another folder (hash recomputed each time)."""
    real = cache._package_dir
    cache.simulation_hash.cache_clear()  # computed now, from the sources as they are

    def use(folder: Path) -> None:
        monkeypatch.setattr(cache, "_package_dir", lambda package: folder if package == "fsmm_gym" else real(package))
        cache.simulation_hash.cache_clear()

    yield use
    cache.simulation_hash.cache_clear()


def test_an_edited_metric_changes_the_episode_fingerprint_without_a_version_bump(package_copy, sources_from):
    entry = load_entry("robust_force_fig4_7")
    fingerprint = cache.entry_fingerprint(entry)
    sources_from(package_copy)
    labels = [label for label, _ in cache.simulation_sources()]
    for label in ("fsmm_gym/evaluation/metrics.py", "fsmm_gym/evaluation/rollout.py", "fsmm_gym/sim/rig.py",
                  "fsmm_gym/validation/__init__.py"):
        assert label in labels, label
    assert cache.entry_fingerprint(entry) == fingerprint  # the same sources elsewhere
    metrics = package_copy / "evaluation" / "metrics.py"
    metrics.write_text(metrics.read_text() + "\nSETTLE_BAND = 0.5  # an edited metric, METRICS_VERSION kept\n")
    sources_from(package_copy)
    assert cache.entry_fingerprint(entry) != fingerprint


CONSTANT_PUSH = """
import numpy as np

class Push:
    def __init__(self, env):
        self.shape = env.action_space.shape

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.full((len(obs), *self.shape), 0.2, np.float32), state

def make(env):
    return Push(env)
"""


def test_a_suite_of_the_same_name_on_another_env_gets_its_own_records(tmp_path, monkeypatch):
    (tmp_path / "push.py").write_text(CONSTANT_PUSH)
    entry_file = tmp_path / "entry.yaml"
    entry_file.write_text("name: push\nkind: policy\npolicy: push.py:make\n")  # runs on both envs
    entry, out = load_entry(entry_file), tmp_path / "out"
    suites = {}
    for env_id in ("FSMMContact-v0", "FSMMContact1D-v0"):
        path = tmp_path / f"{env_id}.yaml"
        path.write_text(f"name: same\nenv_id: {env_id}\nparts:\n  randomized: {{episodes: 1, seed: 7}}\n")
        suites[env_id] = load_suite(path)
    ran = []
    run_member = runner.run_member
    monkeypatch.setattr(runner, "run_member", lambda task: ran.append(task.env_id) or run_member(task))

    two_d, = evaluate([entry], suites["FSMMContact-v0"], out, progress=False)
    one_d, = evaluate([entry], suites["FSMMContact1D-v0"], out, progress=False)
    assert ran == ["FSMMContact-v0", "FSMMContact1D-v0"]  # the 1-D episode ran, not read from the 2-D record
    assert (two_d["env_id"], one_d["env_id"]) == ("FSMMContact-v0", "FSMMContact1D-v0")
    assert two_d["key"] == one_d["key"] and two_d["params"] != one_d["params"]
    assert len(list((out / "episodes").rglob("*.json"))) == 2
    assert evaluate([entry], suites["FSMMContact-v0"], out, progress=False) == [two_d]
    assert evaluate([entry], suites["FSMMContact1D-v0"], out, progress=False) == [one_d]
    assert len(ran) == 2  # both read back from their own records

    record = sorted((out / "episodes").rglob("*.json"))[0]
    stored = json.loads(record.read_text())
    other = "FSMMContact1D-v0" if stored["env_id"] == "FSMMContact-v0" else "FSMMContact-v0"
    record.write_text(json.dumps({**stored, "env_id": other}))  # a record claiming the other env is not used
    with pytest.warns(cache.CacheRecordWarning, match="env_id"):
        evaluate([entry], suites[stored["env_id"]], out, progress=False)
    assert len(ran) == 3


def _sb3_entry(folder: Path, models: list[str]) -> Path:
    path = folder / "entry.yaml"
    path.write_text("name: dup\nkind: sb3\nalgo: sac\nmodels:\n" + "".join(f"  - {json.dumps(m)}\n" for m in models))
    return path


def test_two_models_with_the_same_member_label_are_refused_naming_both(tmp_path):
    first, second = str(tmp_path / "a" / "seed0" / "model.zip"), str(tmp_path / "b" / "seed0" / "model.zip")
    with pytest.raises(ConfigFileError, match="'models'") as exc:
        load_entry(_sb3_entry(tmp_path, [first, str(tmp_path / "a" / "seed1" / "model.zip"), second]))
    assert first in str(exc.value) and second in str(exc.value) and "'seed0'" in str(exc.value)
    entry = load_entry(_sb3_entry(tmp_path, [first, str(tmp_path / "b" / "seed1" / "model.zip")]))
    assert entry.members == ("seed0", "seed1")


@pytest.mark.parametrize("model, label", [("../model.zip", ".."), ("x/../model.zip", ".."), ("..zip", "."),
                                          ("runs/a\\b/model.zip", "a\\b"), ("/", "")])
def test_a_member_label_that_is_not_a_folder_name_is_refused(tmp_path, model, label):
    """The label is the member's folder of records: ``..`` would put them outside the entry's folder."""
    with pytest.raises(ConfigFileError, match="'models'") as exc:
        load_entry(_sb3_entry(tmp_path, [model]))
    assert repr(model) in str(exc.value) and repr(label) in str(exc.value)
