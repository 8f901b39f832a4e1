"""Custom ``kind: policy`` entries: file paths, ``policy_kwargs``, import checks at load, the docs example."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.errors import ConfigFileError
from fsmm_gym.evaluation.entries import load_entry

ROOT = Path(__file__).resolve().parents[1]
DOCS_PAGE = ROOT / "docs" / "leaderboard.md"  # "Your own entry" holds pi_force.yaml and pi_force.py
POLICY = """
import numpy as np

class Constant:
    def __init__(self, env, push):
        self.push, self.shape = push, env.action_space.shape

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.full((len(obs), *self.shape), self.push, np.float32), state

def make(env, push=0.0):
    return Constant(env, push)

not_a_factory = 3
"""


def readme_files(text: str) -> dict[str, str]:
    """The Markdown code blocks whose first line is ``# <file name>``, by file name."""
    return dict(re.findall(r"^```(?:yaml|python)\n# (\S+\.(?:yaml|py))\n(.*?)^```", text, flags=re.S | re.M))


def _entry(folder: Path, policy: str, extra: str = "") -> Path:
    path = folder / "entry.yaml"
    path.write_text(f"name: mine\nkind: policy\nbaseline: robust_force_fig4_7\npolicy: {policy}\n{extra}")
    return path


def test_a_file_path_is_resolved_against_the_entry_folder_and_gets_policy_kwargs(tmp_path):
    (tmp_path / "policies").mkdir()
    (tmp_path / "policies" / "constant.py").write_text(POLICY)
    entry = load_entry(_entry(tmp_path, "policies/constant.py:make", "policy_kwargs: {push: 0.25}\n"))
    assert entry.policy == f"{tmp_path / 'policies' / 'constant.py'}:make" and entry.policy_kwargs == {"push": 0.25}
    env = entry.make_env("FSMMContact-v0")
    action, _ = entry.make_policy(env, "single").predict(np.zeros((3, 9)), episode_start=np.ones(3, bool))
    assert action.shape == (3, 2) and np.all(action == 0.25)
    assert entry.config()["policy_kwargs"] == {"push": 0.25}


@pytest.mark.parametrize("policy, extra, field, message", [
    ("missing.py:make", "", "policy", "not found"),
    ("fsmm_no_such_module_anywhere:make", "", "policy", "PYTHONPATH"),
    ("constant.py:nothing", "", "policy", "no callable 'nothing'"),
    ("constant.py:not_a_factory", "", "policy", "no callable"),
    ("broken.py:make", "", "policy", "SyntaxError"),
    ("constant.py", "", "policy", "expected 'module:factory'"),
    ("constant.py:make", "policy_kwargs: [1, 2]\n", "policy_kwargs", "mapping"),
])
def test_a_bad_policy_is_a_config_error_naming_file_and_field(tmp_path, policy, extra, field, message):
    (tmp_path / "constant.py").write_text(POLICY)
    (tmp_path / "broken.py").write_text("def make(env):\n    return (\n")
    path = _entry(tmp_path, policy, extra)
    with pytest.raises(ConfigFileError, match=message) as exc:
        load_entry(path)
    assert exc.value.path == str(path) and exc.value.field == field


def test_policy_kwargs_on_a_baseline_entry_is_refused(tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text("name: b\nkind: baseline\nbaseline: robust_force_fig4_7\npolicy_kwargs: {a: 1}\n")
    with pytest.raises(ConfigFileError, match="only a kind: policy"):
        load_entry(path)


def test_the_cli_reports_a_missing_module_in_one_line_before_any_episode(tmp_path):
    path = _entry(tmp_path, "fsmm_no_such_module_anywhere:make")
    proc = subprocess.run([sys.executable, "-m", "fsmm_gym.cli", "leaderboard", "--suite", "quick", "--entries",
                           str(path), "--out", str(tmp_path / "lb"), "--no-progress"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert str(path) in proc.stderr and "'policy'" in proc.stderr
    assert not (tmp_path / "lb").exists()


@pytest.mark.timeout(300)
def test_the_readme_pi_example_runs_on_the_quick_suite_and_is_stable(tmp_path):
    files = readme_files(DOCS_PAGE.read_text())
    assert set(files) == {"pi_force.yaml", "pi_force.py"}
    folder = tmp_path / "mine"
    folder.mkdir()
    for name, text in files.items():
        (folder / name).write_text(text)
    out = tmp_path / "lb"
    proc = subprocess.run([sys.executable, "-m", "fsmm_gym.cli", "leaderboard", "--suite", "quick", "--entries",
                           str(folder / "pi_force.yaml"), "--out", str(out), "--no-progress", "--no-plots"],
                          capture_output=True, text=True, timeout=280, cwd=tmp_path)  # not the entry's folder
    assert proc.returncode == 0, proc.stderr[-2000:]
    row = next(line for line in (out / "leaderboard.md").read_text().splitlines() if "| pi_force |" in line)
    stable = float(row.split("|")[3])
    assert stable >= 0.9, row


def test_the_readme_pi_policy_takes_batches_and_resets_rows(tmp_path):
    (tmp_path / "pi_force.py").write_text(readme_files(DOCS_PAGE.read_text())["pi_force.py"])
    entry = load_entry(_entry(tmp_path, "pi_force.py:make", "policy_kwargs: {kp: 0.1, ki: 0.5}\n"))
    env = entry.make_env("FSMMContact-v0")
    policy = entry.make_policy(env, "single")
    layout = env.unwrapped.rig_spec.observation_layout
    obs = np.zeros((2, 9), np.float32)
    obs[:, 8] = 20.0 / 50.0  # target 20 N, no contact: push harder (+X)
    first, _ = policy.predict(obs, episode_start=np.ones(2, bool))
    later, _ = policy.predict(obs, episode_start=np.array([True, False]))
    assert first.shape == (2, 2) and 0 < first[0, 0] == later[0, 0] < later[1, 0]
    assert layout.decode_batch(obs)[0, 8] == pytest.approx(20.0)


def test_a_policy_files_source_is_in_the_fingerprint(tmp_path):
    from fsmm_gym.evaluation.cache import entry_fingerprint

    source = tmp_path / "constant.py"
    source.write_text(POLICY)
    entry = load_entry(_entry(tmp_path, "constant.py:make"))
    before = entry_fingerprint(entry)
    source.write_text(POLICY + "# edited\n")
    assert entry_fingerprint(entry) != before
