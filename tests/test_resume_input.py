"""Resuming a run whose newest replay buffer is truncated, or whose ``run.json`` is bad (issue 16,
item 15): a fallback to the previous checkpoint, or a ``RunStateError`` naming the file and why."""

from __future__ import annotations

import pickle
import re
import shutil
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from test_checkpoints import SAC_TINY, _train  # noqa: E402  (the tiny SAC run of the checkpoint tests)

from fsmm_gym.agents.artifacts import checkpoint_files, checkpoint_steps, incomplete_pickle  # noqa: E402
from fsmm_gym.errors import RunStateError  # noqa: E402


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> tuple[Path, Path]:
    """A tiny SAC run with checkpoints at 200 and 300 steps (its folder, its config)."""
    root = tmp_path_factory.mktemp("resume")
    config = root / "sac_tiny.yaml"
    config.write_text(SAC_TINY)
    _train(config, root / "run", 320, checkpoint_freq=100, checkpoint_interval_s=0)
    return root / "run", config


@pytest.fixture
def run(finished, tmp_path) -> Path:
    """A copy of the finished run, to damage."""
    return Path(shutil.copytree(finished[0], tmp_path / "run"))


def test_a_truncated_newest_replay_buffer_falls_back_to_the_previous_checkpoint(finished, run):
    older, newest = checkpoint_steps(run / "checkpoints")
    buffer = checkpoint_files(run / "checkpoints", newest)[1]
    buffer.write_bytes(buffer.read_bytes()[:-100])  # cut short, as by a full disk
    with pytest.warns(RuntimeWarning, match=re.escape(buffer.name) + ".*not a complete pickle"):
        result = _train(finished[1], run, 400, resume=True, checkpoint_freq=100, checkpoint_interval_s=0)
    assert result.meta["resumed_from"] == [str(checkpoint_files(run / "checkpoints", older)[0])]
    assert result.meta["training_steps"] == 400


def test_only_truncated_replay_buffers_leave_no_checkpoint_to_resume_from(finished, run):
    for step in checkpoint_steps(run / "checkpoints"):
        buffer = checkpoint_files(run / "checkpoints", step)[1]
        buffer.write_bytes(buffer.read_bytes()[:1000])
    with pytest.warns(RuntimeWarning), pytest.raises(RunStateError, match="no readable checkpoint"):
        _train(finished[1], run, 400, resume=True, checkpoint_freq=100, checkpoint_interval_s=0)


def test_a_whole_pickle_that_is_no_replay_buffer_is_a_named_error(finished, run):
    newest = checkpoint_steps(run / "checkpoints")[-1]
    buffer = checkpoint_files(run / "checkpoints", newest)[1]
    buffer.write_bytes(pickle.dumps({"not": "a buffer"}))
    assert incomplete_pickle(buffer) is None  # whole: no fallback, but SB3 cannot use it
    with pytest.raises(RunStateError, match=re.escape(str(buffer)) + ": cannot load the checkpoint's replay buffer"):
        _train(finished[1], run, 400, resume=True, checkpoint_freq=100, checkpoint_interval_s=0)


@pytest.mark.parametrize("content, why", [('{"algo": "sac", ', "JSONDecodeError"), ("[1, 2]", "holds list"),
                                          (b"\xff\xfe", "UnicodeDecodeError")], ids=["truncated", "list", "binary"])
@pytest.mark.parametrize("resume", [True, False])
def test_a_bad_run_json_is_a_run_state_error_naming_it(finished, run, content, why, resume):
    path = run / "run.json"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(RunStateError, match=re.escape(str(path)) + f": .*{why}"):
        _train(finished[1], run, 400, resume=resume, checkpoint_freq=100, checkpoint_interval_s=0)
