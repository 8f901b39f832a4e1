"""Training checkpoints: on SIGTERM, by wall time, a corrupt newest one skipped, temporaries cleaned."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from fsmm_gym.agents.artifacts import checkpoint_files, checkpoint_steps, read_monitor  # noqa: E402
from fsmm_gym.agents.train import train  # noqa: E402

SAC_TINY = ("algo: sac\npolicy_kwargs: {net_arch: [16, 16]}\n"
            "hyperparams: {learning_starts: 50, train_freq: 8, gradient_steps: 1, batch_size: 32, buffer_size: 5000}\n")


@pytest.fixture
def cfg(tmp_path) -> Path:
    path = tmp_path / "sac_tiny.yaml"
    path.write_text(SAC_TINY)
    return path


def _train(cfg: Path, run: Path, steps: int, **kwargs):
    return train("sac", "none", steps, 5, cfg, out=run.parent / "model", runs_dir=run, eval_freq=0,
                 progress=False, **kwargs)


def test_checkpoints_by_wall_time_without_checkpoint_freq(cfg, tmp_path):
    run = tmp_path / "run"
    _train(cfg, run, 96, checkpoint_freq=0, checkpoint_interval_s=1e-6)  # due at every rollout start
    steps = checkpoint_steps(run / "checkpoints")
    assert len(steps) == 2 and steps[-1] == 96  # the newest 2 kept
    _train(cfg, tmp_path / "none", 96, checkpoint_freq=0, checkpoint_interval_s=0)
    assert not checkpoint_steps(tmp_path / "none" / "checkpoints")


def test_a_corrupt_newest_checkpoint_falls_back_to_the_previous_one(cfg, tmp_path, dead_pid):
    run = tmp_path / "run"
    _train(cfg, run, 320, checkpoint_freq=100, checkpoint_interval_s=0)
    older, newest = checkpoint_steps(run / "checkpoints")
    newest_zip = checkpoint_files(run / "checkpoints", newest)[0]
    newest_zip.write_bytes(newest_zip.read_bytes()[:1000])  # truncated, as by a full disk
    leftover = run / "checkpoints" / f".rl_model_400_steps.zip.pid{dead_pid}.abc123.tmp"  # its writer killed
    leftover.write_bytes(b"half a checkpoint")
    with pytest.warns(RuntimeWarning, match=re.escape(str(newest_zip))):
        result = _train(cfg, run, 400, resume=True, checkpoint_freq=100, checkpoint_interval_s=0)
    assert result.meta["resumed_from"] == [str(checkpoint_files(run / "checkpoints", older)[0])]
    assert result.meta["training_steps"] == 400
    assert not leftover.exists()


def test_sigterm_checkpoints_and_resume_continues(cfg, tmp_path):
    run, out = tmp_path / "run", tmp_path / "model"
    cmd = [sys.executable, "-m", "fsmm_gym.cli", "train", "--algo", "sac", "--base", "none", "--timesteps", "100000",
           "--seed", "5", "--config", str(cfg), "--runs-dir", str(run), "--out", str(out), "--eval-freq", "0",
           "--checkpoint-freq", "0", "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    try:
        while not read_monitor(run / "monitor.csv"):  # a first episode (300 steps) is done
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no training episode within 120 s"
            time.sleep(0.2)
        assert not checkpoint_steps(run / "checkpoints")  # no step- or time-based one yet
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, stderr.decode()
    assert "interrupted" in stderr.decode() and "--resume" in stdout.decode()
    step, = checkpoint_steps(run / "checkpoints")
    assert step >= 300 and not out.exists()
    result = train("sac", "none", step + 40, 5, cfg, out=out, runs_dir=run, resume=True, eval_freq=0,
                   checkpoint_freq=0, progress=False)
    assert result.meta["sessions"][-1]["from_step"] == step and result.meta["training_steps"] >= step + 40
    assert (out / "model.zip").exists()
