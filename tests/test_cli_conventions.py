"""CLI conventions of ``fsmm`` and ``fsmm train``: --version, the rollout rounding said, the stop step, TensorBoard."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

import fsmm_gym
from fsmm_gym.cli import main

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402

from fsmm_gym.agents.artifacts import checkpoint_steps  # noqa: E402
from fsmm_gym.agents.train import planned_steps, train  # noqa: E402

PPO_TINY = "algo: ppo\npolicy_kwargs: {net_arch: [8, 8]}\nhyperparams: {n_steps: 64, batch_size: 32, n_epochs: 1}\n"
SAC_TINY = ("algo: sac\npolicy_kwargs: {net_arch: [16, 16]}\n"
            "hyperparams: {learning_starts: 50, train_freq: 8, gradient_steps: 1, batch_size: 32, buffer_size: 5000}\n")
ONE_EPISODE_SUITE = "name: one\nenv_id: FSMMContact-v0\nparts:\n  randomized: {episodes: 1, seed: 100}\n"


def _config(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "agent.yaml"
    path.write_text(text)
    return path


def test_version_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"fsmm {fsmm_gym.__version__}"


@pytest.mark.parametrize("done, total, rollout, planned", [
    (0, 3000, 2048, 4096), (0, 4096, 2048, 4096), (2048, 3000, 2048, 4096), (0, 100, None, 100), (500, 400, 64, 500)])
def test_planned_steps_are_whole_rollouts(done, total, rollout, planned):
    assert planned_steps(done, total, rollout) == planned


def test_ppo_says_that_it_rounds_the_budget_up_to_whole_rollouts(tmp_path, capsys):
    result = train("ppo", "none", 100, 0, _config(tmp_path, PPO_TINY), out=tmp_path / "m", runs_dir=tmp_path / "r",
                   eval_freq=0, checkpoint_freq=0, checkpoint_interval_s=0, progress=False)
    out = capsys.readouterr().out
    assert "timesteps 100 is not a whole number of ppo rollouts (64 env steps each)" in out
    assert "the run takes 128 steps" in out and result.meta["training_steps"] == 128


def test_a_whole_number_of_rollouts_is_not_mentioned(tmp_path, capsys):
    train("ppo", "none", 128, 0, _config(tmp_path, PPO_TINY), out=tmp_path / "m", runs_dir=tmp_path / "r",
          eval_freq=0, checkpoint_freq=0, checkpoint_interval_s=0, progress=False)
    assert "whole number" not in capsys.readouterr().out


class SignalAt(BaseCallback):
    """Send this process SIGTERM once, at ``step`` env steps (as ``kill`` would during a run)."""

    def __init__(self, step: int) -> None:
        super().__init__()
        self.step, self.sent = step, False

    def _on_step(self) -> bool:
        if not self.sent and self.num_timesteps >= self.step:
            self.sent = True
            os.kill(os.getpid(), signal.SIGTERM)
        return True


def test_the_stop_message_names_the_checkpoints_step(tmp_path, capsys):
    run = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        train("sac", "none", 10_000, 5, _config(tmp_path, SAC_TINY), out=tmp_path / "m", runs_dir=run, eval_freq=0,
              checkpoint_freq=0, checkpoint_interval_s=1e9, progress=False, callbacks=[SignalAt(61)])
    step, = checkpoint_steps(run / "checkpoints")
    assert step == 64  # the first rollout start (train_freq 8) after the signal
    assert f"stopped at {step} steps; checkpoint in {run / 'checkpoints'}" in capsys.readouterr().out


def test_the_final_evaluation_is_in_tensorboard(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    suite = tmp_path / "suite.yaml"
    suite.write_text(ONE_EPISODE_SUITE)
    cfg = _config(tmp_path, PPO_TINY + f"eval_suite: {suite}\n")
    run = tmp_path / "run"
    result = train("ppo", "none", 64, 0, cfg, out=tmp_path / "m", runs_dir=run, eval_freq=10**6, checkpoint_freq=0,
                   checkpoint_interval_s=0, progress=False)
    assert result.meta["model_selection"]["step"] == 64  # only the final evaluation ran
    events, = (run / "tb").glob("*/events.out.tfevents.*")
    acc = EventAccumulator(str(events.parent))
    acc.Reload()
    for tag in ("eval/stability_rate", "eval/iqm_force_error_rel"):
        assert [e.step for e in acc.Scalars(tag)] == [64], tag
    rate = result.meta["model_selection"]["stability_rate"]
    assert acc.Scalars("eval/stability_rate")[0].value == pytest.approx(rate)
