"""Fault test (issue 9): a leaderboard run and a training run killed with SIGKILL mid-way, then
resumed, give the same output files as uninterrupted runs."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

WALL_TIME = re.compile(rb"\nWall time of this run: [^\n]*\n")  # the only line that differs between runs


def _kill_when(cmd: list[str], cwd: Path, ready, timeout_s: float = 60) -> None:
    """Start ``cmd``, SIGKILL it as soon as ``ready()`` holds; fail if it ends first."""
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + timeout_s
    try:
        while not ready():
            assert proc.poll() is None, f"ended before it could be killed: {proc.stderr.read().decode()}"
            assert time.monotonic() < deadline, "nothing to kill it after"
            time.sleep(0.005)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_killed_and_resumed_leaderboard_matches_an_uninterrupted_run(tmp_path, dead_pid):
    """Every file byte for byte: episode caches, tables, episodes.csv, plots (leaderboard.md without its wall-time line)."""
    pytest.importorskip("stable_baselines3")
    suite = tmp_path / "faults.yaml"
    suite.write_text("name: faults\nenv_id: FSMMContact-v0\nparts:\n  randomized: {episodes: 2, seed: 40}\n"
                     "  stiffness_sweep: {seed: 50, env_kwargs: {randomize: false}, "
                     "sweep: {wall_stiffness: {start: 3.0e+5, stop: 3.0e+5, num: 1}}}\n")

    def cmd(out: Path) -> list[str]:
        return [sys.executable, "-m", "fsmm_gym.cli", "leaderboard", "--suite", str(suite), "--entries",
                "robust_force_fig4_7", "residual_sac_robust_force", "--out", str(out), "--workers", "1", "--no-progress"]

    killed, clean = tmp_path / "killed", tmp_path / "clean"
    _kill_when(cmd(killed), tmp_path, lambda: any((killed / "episodes").rglob("*.json")))
    partial = len(list((killed / "episodes").rglob("*.json")))
    assert 0 < partial < 12 and not (killed / "leaderboard.json").exists()  # killed mid-way
    # as if the kill had also landed inside an atomic write (it sometimes does): the writer's temporary file
    cached = next((killed / "episodes").rglob("*.json"))
    (cached.parent / f".{cached.name}.pid{dead_pid}.x1y2z3.tmp").write_text('{"half": ')
    subprocess.run(cmd(killed), cwd=tmp_path, check=True, capture_output=True)
    subprocess.run(cmd(clean), cwd=tmp_path, check=True, capture_output=True)
    resumed, fresh = _files(killed), _files(clean)
    assert sorted(resumed) == sorted(fresh) and len([k for k in fresh if k.startswith("episodes/")]) == 12
    for name in ("leaderboard.md",):
        resumed[name], fresh[name] = WALL_TIME.sub(b"\n", resumed[name]), WALL_TIME.sub(b"\n", fresh[name])
    assert [k for k in fresh if resumed[k] != fresh[k]] == []


PPO_TINY = ("algo: ppo\nkeep_checkpoints: 10\npolicy_kwargs: {net_arch: [16, 16]}\n"
            "hyperparams: {n_steps: 128, batch_size: 64, n_epochs: 2}\n")
# fields of SB3's saved "data" that name the run's folder or the wall clock
VOLATILE_DATA = {"start_time", "tensorboard_log"}


def _sb3_parts(path: Path) -> dict[str, object]:
    """A saved SB3 model: every archive member's bytes, with ``data`` as JSON less its volatile fields.

    Left out of ``data``: ``VOLATILE_DATA`` and the cloudpickled objects (classes, spaces, the last
    observation), whose pickles differ between processes; the weights and optimizer state are compared.
    """
    import json

    with zipfile.ZipFile(path) as z:
        parts: dict[str, object] = {n: z.read(n) for n in z.namelist() if n != "data"}
        data = json.loads(z.read("data"))
    parts["data"] = {k: v for k, v in data.items()
                     if k not in VOLATILE_DATA and not (isinstance(v, dict) and ":serialized:" in v)}
    return parts


def test_killed_and_resumed_training_matches_a_run_stopped_at_the_same_checkpoint(tmp_path):
    """SIGKILL loses nothing but the work after the last checkpoint.

    A resume resets the env and reseeds it with ``seed + step`` (``fsmm_gym.agents.train``), so a
    resumed run cannot equal a run that never stopped; it must equal, byte for byte, a run that
    stopped cleanly at the same checkpoint and was resumed: the checkpoint, and the final model's
    weights, optimizer state and saved data (less ``start_time``, the TensorBoard folder, pickled objects, and
    the first checkpoint's ``_total_timesteps`` and ``_current_progress_remaining``, from the budget
    of the session that wrote it),
    ``config.yaml`` and ``eval_history.json``. ``meta.json`` differs in wall and CPU times and paths only.
    """
    pytest.importorskip("stable_baselines3")
    from fsmm_gym.agents.artifacts import checkpoint_problem, checkpoint_steps

    cfg = tmp_path / "ppo_tiny.yaml"
    cfg.write_text(PPO_TINY)

    def cmd(name: str, steps: int, *extra: str) -> list[str]:
        return [sys.executable, "-m", "fsmm_gym.cli", "train", "--algo", "ppo", "--base", "robust_force",
                "--timesteps", str(steps), "--seed", "3", "--config", str(cfg), "--runs-dir", f"{name}_run",
                "--out", f"{name}_model", "--checkpoint-freq", "128", "--eval-freq", "0", "--no-progress", *extra]

    killed, stopped = tmp_path / "killed_run", tmp_path / "stopped_run"
    _kill_when(cmd("killed", 512), tmp_path, (killed / "checkpoints" / "rl_model_128_steps.zip").exists)
    assert not (tmp_path / "killed_model").exists()
    # on a fast CPU the kill can land after a later checkpoint: the resume starts from the last whole one, and the
    # clean stop is made there
    resumed_from = max(s for s in checkpoint_steps(killed / "checkpoints")
                       if checkpoint_problem(killed / "checkpoints", s) is None)
    assert resumed_from < 512
    subprocess.run(cmd("killed", 512, "--resume"), cwd=tmp_path, check=True, capture_output=True)
    subprocess.run(cmd("stopped", resumed_from), cwd=tmp_path, check=True, capture_output=True)
    subprocess.run(cmd("stopped", 512, "--resume"), cwd=tmp_path, check=True, capture_output=True)
    for step in (128, 256, 384, 512):
        name = f"checkpoints/rl_model_{step}_steps.zip"
        a, b = _sb3_parts(killed / name), _sb3_parts(stopped / name)
        if step <= resumed_from:  # written by sessions asked for 512 and resumed_from steps: their budgets differ
            assert (a["data"].pop("_total_timesteps"), b["data"].pop("_total_timesteps")) == (512, resumed_from)
            assert (a["data"].pop("_current_progress_remaining"), b["data"].pop("_current_progress_remaining")) == (
                1.0 - step / 512, 1.0 - step / resumed_from)
        assert a == b, name
    assert _sb3_parts(tmp_path / "killed_model" / "model.zip") == _sb3_parts(tmp_path / "stopped_model" / "model.zip")
    for name in ("config.yaml", "eval_history.json"):
        assert (tmp_path / "killed_model" / name).read_bytes() == (tmp_path / "stopped_model" / name).read_bytes()
