"""The leaderboard's episode cache (fsmm_gym.evaluation.cache): keyed on every input, checked on read."""

from __future__ import annotations

import json
import re
import shutil
import warnings
from pathlib import Path

import pytest

from fsmm_gym.config import config_path
from fsmm_gym.evaluation.cache import CacheRecordWarning, entry_fingerprint, simulation_hash, simulation_sources
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.runner import evaluate
from fsmm_gym.evaluation.suites import load_suite

BASELINE = "robust_force_fig4_7"


@pytest.fixture(scope="module")
def one_episode_suite(tmp_path_factory) -> Path:
    """The first episode of the quick suite."""
    path = tmp_path_factory.mktemp("suite") / "one.yaml"
    path.write_text("name: one\nenv_id: FSMMContact-v0\nparts:\n  randomized: {episodes: 1, seed: 100}\n")
    return path


@pytest.fixture
def entry_with_own_baseline(tmp_path) -> tuple[Path, Path]:
    """An entry YAML whose baseline is a temporary copy of a shipped baseline config."""
    baseline = tmp_path / "my_baseline.yaml"
    shutil.copyfile(config_path("baselines", f"{BASELINE}.yaml"), baseline)
    entry = tmp_path / "my_entry.yaml"
    entry.write_text(f"name: my_entry\nkind: baseline\nbaseline: {baseline}\n")
    return entry, baseline


def _cached_files(out: Path) -> list[Path]:
    return sorted((out / "episodes").rglob("*.json"))


def test_editing_the_referenced_baseline_config_changes_the_fingerprint_and_recomputes(
        one_episode_suite, entry_with_own_baseline, tmp_path):
    entry_file, baseline = entry_with_own_baseline
    suite, out = load_suite(one_episode_suite), tmp_path / "out"
    before = entry_fingerprint(load_entry(entry_file))
    first, = evaluate([load_entry(entry_file)], suite, out, progress=False)
    baseline.write_text(baseline.read_text().replace("k_d: 1974.0", "k_d: 3000.0"))
    assert entry_fingerprint(load_entry(entry_file)) != before  # same entry YAML, other baseline contents
    second, = evaluate([load_entry(entry_file)], suite, out, progress=False)
    assert len(_cached_files(out)) == 2 and second["fingerprint"] != first["fingerprint"]
    assert second["metrics"] != first["metrics"]  # recomputed with the new gains, not read back


def test_a_policy_modules_source_is_in_the_fingerprint(tmp_path, monkeypatch):
    module = tmp_path / "my_cache_policy.py"
    module.write_text("def make(env):\n    raise AssertionError('never built here')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    entry_file = tmp_path / "policy_entry.yaml"
    entry_file.write_text("name: p\nkind: policy\npolicy: my_cache_policy:make\n")
    entry = load_entry(entry_file)
    before = entry_fingerprint(entry)
    module.write_text(module.read_text() + "# edited\n")
    assert entry_fingerprint(entry) != before  # load_entry imported it to check the factory, never called it


def test_simulation_sources_cover_the_code_and_data_that_determine_an_episode():
    labels = [label for label, _ in simulation_sources()]
    assert labels == sorted(labels)
    for label in ("fsmm_gym/sim/physics.py", "fsmm_gym/control/controller.py", "fsmm_gym/envs/base.py",
                  "fsmm_gym/envs/contact_v0.py", "fsmm_gym/assets/fsmm_2dof.xml", "fsmm_gym.baselines/force_based.py",
                  "fsmm_gym.configs/randomization/fsmm_contact_v0.yaml"):
        assert label in labels, label
    assert len(simulation_hash()) == 64


def _foreign(record: dict) -> str:
    return json.dumps({**record, "key": "randomized-0001-000000000000"})


@pytest.mark.parametrize("corrupt", [
    pytest.param(lambda text, record: text[: len(text) // 2], id="truncated"),
    pytest.param(lambda text, record: "\x00\xff garbage", id="garbage"),
    pytest.param(lambda text, record: "[1, 2, 3]", id="not-a-record"),
    pytest.param(lambda text, record: _foreign(record), id="foreign-episode"),
    pytest.param(lambda text, record: json.dumps({**record, "fingerprint": "0" * 12}), id="foreign-fingerprint"),
    pytest.param(lambda text, record: json.dumps({k: v for k, v in record.items() if k != "metrics"}),
                 id="incomplete"),
])
def test_a_bad_cache_file_is_recomputed_with_a_warning_naming_it(one_episode_suite, tmp_path, corrupt):
    suite, entry, out = load_suite(one_episode_suite), load_entry(BASELINE), tmp_path / "out"
    record, = evaluate([entry], suite, out, progress=False)
    path, = _cached_files(out)
    text = path.read_text()
    path.write_text(corrupt(text, record))
    with pytest.warns(CacheRecordWarning, match=re.escape(str(path))):
        again, = evaluate([entry], suite, out, progress=False)
    assert again == record and path.read_text() == text
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the rewritten file is used silently
        assert evaluate([entry], suite, out, progress=False) == [record]
