"""A policy's run-time errors are one-line ConfigFileErrors before any episode (issue 20, item 2).

The leaderboard builds each member's policy and calls one batched ``predict`` before the first
episode (``fsmm_gym.evaluation.preflight``): a policy that raises, returns no ``(action, state)``,
actions of another shape, dtype or non-finite ones, or whose factory refuses ``policy_kwargs``,
makes ``fsmm leaderboard`` exit 2 with one line naming the entry file and the problem.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fsmm_gym.cli import main
from fsmm_gym.errors import ConfigFileError, InvalidActionError
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.preflight import check_run
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import EpisodeSpec, load_suite

POLICIES = """
import numpy as np

class Policy:
    def __init__(self, env, output):
        self.output, self.act_dim = output, env.action_space.shape[0]

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        n = len(obs)
        if self.output == "flat":
            return np.zeros(n * self.act_dim, np.float32), state
        if self.output == "bare":
            return np.zeros((n, self.act_dim), np.float32)
        if self.output == "reshape":
            return np.zeros(n * 9).reshape(6, 2), state
        if self.output == "nan":
            return np.full((n, self.act_dim), np.nan), state
        if self.output == "text":
            return np.full((n, self.act_dim), "push"), state
        if self.output == "triple":
            return np.zeros((n, self.act_dim)), state, None
        return np.zeros((n, self.act_dim), np.float32), state

def make(env, output="good"):
    return Policy(env, output)

def broken(env):
    raise RuntimeError("no weights\\nin this folder")

def no_predict(env):
    return object()
"""


@pytest.fixture
def entry_file(tmp_path):
    (tmp_path / "policies.py").write_text(POLICIES)

    def write(factory: str = "make", kwargs: str = "") -> Path:
        path = tmp_path / "entry.yaml"
        path.write_text(f"name: mine\nkind: policy\nbaseline: robust_force_fig4_7\npolicy: policies.py:{factory}\n"
                        + (f"policy_kwargs: {kwargs}\n" if kwargs else ""))
        return path

    return write


CASES = [
    ("make", "{output: flat}", "policy", "action has shape (4,), expected (2, 2)"),
    ("make", "{output: bare}", "policy", "predict returned ndarray, not a tuple (action, state)"),
    ("make", "{output: triple}", "policy", "predict returned a tuple of 3, not a tuple (action, state)"),
    ("make", "{output: reshape}", "policy", "raised ValueError: cannot reshape array of size 18 into shape (6,2)"),
    ("make", "{output: nan}", "policy", "non-finite actions"),
    ("make", "{output: text}", "policy", "is not an array of real numbers"),
    ("make", "{gain: 2.0}", "policy_kwargs", "cannot be called as factory(env, **{'gain': 2.0})"),
    ("broken", "", "policy", "building the policy raised RuntimeError: no weights in this folder"),
    ("no_predict", "", "policy", "returned object, which has no predict"),
]


@pytest.mark.parametrize("factory, kwargs, field, message", CASES, ids=[c[1] or c[0] for c in CASES])
def test_each_failure_is_one_line_exit_2_naming_the_entry(entry_file, tmp_path, capsys, factory, kwargs, field,
                                                          message):
    path = entry_file(factory, kwargs)
    out = tmp_path / "lb"
    code = main(["leaderboard", "--suite", "quick", "--entries", str(path), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{path}, field {field!r}: entry 'mine'" in err and message in err, err
    assert not out.exists()


def test_the_preflight_raises_a_config_file_error_with_the_field(entry_file):
    path = entry_file("make", "{output: flat}")
    with pytest.raises(ConfigFileError) as exc:
        check_run([load_entry(path)], load_suite("quick"))
    assert exc.value.path == str(path) and exc.value.field == "policy"


def test_a_good_policy_passes_the_preflight(entry_file):
    assert check_run([load_entry(entry_file())], load_suite("quick")) >= 1


def test_the_cli_prints_no_traceback_in_a_fresh_process(entry_file, tmp_path):
    path = entry_file("make", "{output: reshape}")
    proc = subprocess.run([sys.executable, "-m", "fsmm_gym.cli", "leaderboard", "--suite", "quick", "--entries",
                           str(path), "--out", str(tmp_path / "lb"), "--no-progress", "--workers", "2"],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and str(path) in proc.stderr and "cannot reshape" in proc.stderr


class _Flat:
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(2 * len(obs)), state


def test_the_rollout_refuses_actions_of_another_shape_instead_of_reshaping_them():
    episodes = [EpisodeSpec("t", "p", i, i, {}) for i in range(2)]
    with pytest.raises(InvalidActionError, match=r"predict on 2 observations: action has shape \(4,\), expected"):
        lockstep_rollouts("FSMMContact-v0", {"controller": "robust_force_fig4_7"}, episodes, _Flat())
