"""Residual SAC/PPO agents (fsmm_gym.agents): configs, residual arithmetic, training, resume, rl-zoo3."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines import load_baseline
from fsmm_gym.config import config_path
from fsmm_gym.errors import ConfigFileError, ModelMismatchError, RunStateError

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO, SAC  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402

from fsmm_gym.agents.artifacts import checkpoint_files, checkpoint_steps, read_monitor  # noqa: E402
from fsmm_gym.agents.callbacks import EvalRecord, best_record  # noqa: E402
from fsmm_gym.agents.config import load_agent_config  # noqa: E402
from fsmm_gym.agents.envs import INFO_KEYWORDS  # noqa: E402
from fsmm_gym.agents.train import train  # noqa: E402
from fsmm_gym.evaluation.entries import Entry, load_sb3_model  # noqa: E402
from fsmm_gym.evaluation.metrics import episode_metrics  # noqa: E402
from fsmm_gym.evaluation.runner import run_episode  # noqa: E402
from fsmm_gym.evaluation.suites import load_suite  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
TINY_SUITE = """name: tiny
env_id: FSMMContact-v0
parts:
  randomized: {episodes: 1, seed: 100}
  stiffness_sweep:
    seed: 200
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+4, stop: 1.0e+4, num: 1}}
"""
TINY = {
    "sac": "hyperparams: {learning_starts: 50, train_freq: 8, gradient_steps: 2, batch_size: 64, buffer_size: 5000}",
    "ppo": "hyperparams: {n_steps: 128, batch_size: 64, n_epochs: 2}",
}


def tiny_config(tmp_path: Path, algo: str, **top: object) -> Path:
    suite = tmp_path / "tiny_suite.yaml"
    suite.write_text(TINY_SUITE)
    lines = [f"algo: {algo}", f"eval_suite: {suite}", "policy_kwargs: {net_arch: [16, 16]}", TINY[algo]]
    lines += [f"{k}: {v}" for k, v in top.items()]
    path = tmp_path / f"{algo}_tiny.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


# -- configs -----------------------------------------------------------------------------

@pytest.mark.parametrize("algo", ["sac", "ppo"])
def test_shipped_configs_load_and_every_key_has_a_rationale(algo):
    cfg = load_agent_config(None, algo)
    assert cfg.policy_kwargs["net_arch"] == [64, 64]
    for line in Path(cfg.path).read_text().splitlines():
        if re.match(r"^\s*[A-Za-z_]+:", line):
            assert "#" in line, f"{cfg.path}: key without a rationale comment: {line!r}"


@pytest.mark.parametrize("text, field", [
    ("algo: sac\nlearning_rat: 0.001\n", "learning_rat"),
    ("algo: sac\nhyperparams: {learning_rat: 0.001}\n", "hyperparams.learning_rat"),
    ("algo: sac\npolicy_kwargs: {net_arc: [8]}\n", "policy_kwargs.net_arc"),
    ("algo: ppo\n", "algo"),
    ("algo: sac\nenv_kwargs: {controller: x}\n", "env_kwargs.controller"),
    ("algo: sac\nn_envs: 8\nenv_threads: 0\n", "env_threads"),
    ("algo: sac\nenv_threads: 2\n", "env_threads"),  # one env: no sub-envs to share among threads
])
def test_bad_config_raises_config_file_error_naming_file_and_key(tmp_path, text, field):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigFileError) as err:
        load_agent_config(path, "sac")
    assert err.value.field == field and str(path) in str(err.value)


# -- the residual ------------------------------------------------------------------------

def _commanded(env, action) -> np.ndarray:
    """The tip force commanded at the last control tick of a step (N)."""
    return np.array(env.step(np.asarray(action, dtype=np.float32))[-1]["commanded_force"])


def test_commanded_tip_force_is_controller_command_plus_scaled_residual():
    """The same law, fed the same measurements, with and without a residual: they differ by a_clip * scale."""
    kw = dict(sensor_noise=False, residual_scale=7.5, agent_frequency_hz=1000.0, max_episode_steps=2000)
    law = load_baseline("robust_force_fig4_7")
    env = gym.make("FSMMContact-v0", controller=law, **kw)
    env.reset(seed=0)
    reference = load_baseline("robust_force_fig4_7")  # the same law from Python, on the env's own measurements
    reference.bind(env.unwrapped.rig_spec)
    core = env.unwrapped.core
    for k in range(60):  # one control tick per step; the reference sees every tick's measurement
        a = ([0.4, -0.2], [1.7, -3.0], [0.0, 0.0])[k % 3]  # the second is clipped to [1, -1]: the residual is bounded
        expected = np.array(reference.command(core.sensors.row.measurement(core.meas[0])))
        expected += np.clip(np.array(a, dtype=np.float32).astype(np.float64), -1, 1) * 7.5
        np.testing.assert_allclose(_commanded(env, a), expected, rtol=0, atol=1e-9)
    env.close()


def test_without_controller_the_action_is_scaled_by_max_command_force():
    env = gym.make("FSMMContact-v0", sensor_noise=False, max_command_force=60.0)
    env.reset(seed=0)
    np.testing.assert_allclose(_commanded(env, [0.5, -0.1]), [30.0, -6.0], atol=1e-6)
    env.close()


# -- selection rule ----------------------------------------------------------------------

def test_best_model_is_ranked_by_stability_then_force_error_then_earlier_step():
    def rec(step, stab, err):
        return EvalRecord(step, stab, [0, 1], err, [0, 1], 10, 0.0)

    history = [rec(1000, 0.9, 0.01), rec(2000, 1.0, 0.2), rec(3000, 1.0, 0.1), rec(4000, 1.0, 0.1)]
    assert best_record(history).step == 3000
    assert best_record([]) is None


# -- training ----------------------------------------------------------------------------

def _evaluate_saved(model_dir: Path, algo: str, baseline: str | None) -> None:
    suite = load_suite("quick")
    ep = suite.episodes[0]
    entry = Entry(name="t", kind="sb3", baseline=baseline, algo=algo, models=(str(model_dir / "model.zip"),))
    env = entry.make_env(suite.env_id, ep.env_kwargs)
    load_sb3_model(algo, model_dir / "model.zip", env)
    env.close()
    _, trace = run_episode(entry, entry.members[0], suite.env_id, ep)
    assert episode_metrics(trace).force_error_rel >= 0.0


@pytest.mark.parametrize("cap", [None, 1])
def test_the_vector_env_trains_on_the_config_s_threads_capped_by_the_caller(tmp_path, cap):
    """``env_threads`` reaches the training env (at most the CPUs numba has), and ``max_env_threads``
    (a sweep's trial: one CPU) caps it; the model is the same bit for bit either way."""
    from stable_baselines3.common.callbacks import BaseCallback

    from fsmm_gym.batch.core import available_threads

    seen = []

    class Threads(BaseCallback):
        def _on_step(self) -> bool:
            seen.append(self.training_env.unwrapped.core.num_threads)
            return True

    cfg = tiny_config(tmp_path, "ppo", n_envs=2, env_threads=2)
    result = train("ppo", "robust_force", timesteps=256, seed=1, config=cfg, out=tmp_path / "model",
                   runs_dir=tmp_path / "run", eval_freq=0, checkpoint_freq=0, progress=False, callbacks=[Threads()],
                   max_env_threads=cap)
    assert set(seen) == {min(2, available_threads()) if cap is None else 1}
    one = train("ppo", "robust_force", timesteps=256, seed=1, config=cfg, out=tmp_path / "one",
                runs_dir=tmp_path / "run_one", eval_freq=0, checkpoint_freq=0, progress=False, max_env_threads=1)
    weights = [[p.detach().numpy().tobytes() for p in PPO.load(r.model_dir / "model.zip", device="cpu").policy.parameters()]
               for r in (result, one)]
    assert weights[0] == weights[1]


@pytest.mark.parametrize("algo, base, eval_freq, baseline", [
    ("sac", "robust_force", 300, "robust_force_fig4_7"),  # residual on Fig 4.7, evaluated on the tiny suite
    ("ppo", "none", 0, None),  # plain agent, no evaluation: the final model is kept
])
def test_tiny_training_writes_a_model_folder_that_evaluates(tmp_path, algo, base, eval_freq, baseline):
    cfg = tiny_config(tmp_path, algo)
    # 320: a multiple of SAC's train_freq (8) and of PPO's n_steps (128 -> 384), so the run stops where asked
    result = train(algo, base, timesteps=320, seed=3, config=cfg, out=tmp_path / "model", runs_dir=tmp_path / "run",
                   eval_freq=eval_freq, checkpoint_freq=160, progress=False)
    steps = {"sac": 320, "ppo": 384}[algo]  # SB3 finishes the rollout (PPO) or train_freq chunk (SAC) it is in
    out = tmp_path / "model"
    assert {p.name for p in out.iterdir()} == {"model.zip", "config.yaml", "meta.json", "eval_history.json",
                                               "learning_curve.png"}
    meta = json.loads((out / "meta.json").read_text())
    assert meta["seed"] == 3 and meta["training_steps"] == steps and meta["baseline"] == baseline
    assert meta["versions"]["stable_baselines3"] and meta["wall_time_s"] > 0
    assert meta["cpu_time_s"] > 0 and meta["cpu_time_s"] == sum(s["cpu_s"] for s in meta["sessions"])
    assert (out / "config.yaml").read_text() == cfg.read_text()
    assert (out / "model.zip").stat().st_size < 200_000
    if eval_freq:
        history = json.loads((out / "eval_history.json").read_text())
        assert [h["step"] for h in history] == [300, 320] and meta["model_selection"]["step"] in (300, 320)
        assert 0.0 <= history[0]["stability_rate"] <= 1.0
    else:
        assert meta["model_selection"]["rule"].startswith("final")
    rows = read_monitor(result.run_dir / "monitor.csv")
    assert len(rows) == 1 and set(INFO_KEYWORDS) <= set(rows[0])
    assert any((result.run_dir / "tb").rglob("events.out.tfevents.*"))
    # at rollout starts past each multiple of 160, and at the end
    assert checkpoint_steps(result.run_dir / "checkpoints") == {"sac": [160, 320], "ppo": [256, 384]}[algo]
    _evaluate_saved(out, algo, baseline)


class _RecordStart(BaseCallback):
    def _on_training_start(self) -> None:
        self.start_steps = self.model.num_timesteps
        self.buffer_size = self.model.replay_buffer.size()

    def _on_step(self) -> bool:
        return True


def test_killed_run_resumes_from_its_last_checkpoint(tmp_path):
    cfg = tiny_config(tmp_path, "sac")
    run, out = tmp_path / "run", tmp_path / "model"
    cmd = [sys.executable, "-m", "fsmm_gym.cli", "train", "--algo", "sac", "--base", "none", "--timesteps", "100000",
           "--seed", "5", "--config", str(cfg), "--runs-dir", str(run), "--out", str(out), "--eval-freq", "0",
           "--checkpoint-freq", "100", "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 90
    try:
        while not checkpoint_steps(run / "checkpoints"):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no checkpoint within 90 s"
            time.sleep(0.2)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    assert not out.exists()
    step = checkpoint_steps(run / "checkpoints")[-1]
    with pytest.raises(RunStateError, match="--resume"):
        train("sac", "none", 700, 5, cfg, out=out, runs_dir=run, eval_freq=0, progress=False)
    with pytest.raises(RunStateError, match="another run"):
        train("sac", "none", 700, 6, cfg, out=out, runs_dir=run, resume=True, eval_freq=0, progress=False)
    probe = _RecordStart()
    result = train("sac", "none", 700, 5, cfg, out=out, runs_dir=run, resume=True, eval_freq=0,
                   checkpoint_freq=100, progress=False, callbacks=[probe])
    assert probe.start_steps == step and probe.buffer_size == step  # model and replay buffer of the checkpoint
    meta = result.meta
    assert 700 <= meta["training_steps"] < 708 and meta["timesteps_requested"] == 700  # train_freq 8
    assert meta["resumed_from"] == [str(checkpoint_files(run / "checkpoints", step)[0])]
    assert meta["sessions"][-1]["from_step"] == step and len(meta["sessions"]) == 2
    assert sum(int(r["l"]) for r in read_monitor(run / "monitor.csv")) <= 700
    assert SAC.load(out / "model.zip").num_timesteps == meta["training_steps"]


def test_model_for_another_env_raises_model_mismatch_naming_the_file(tmp_path):
    path = tmp_path / "sac_1d.zip"
    SAC("MlpPolicy", gym.make("FSMMContact1D-v0"), policy_kwargs={"net_arch": [8]}, learning_starts=10).save(path)
    env = gym.make("FSMMContact-v0")
    with pytest.raises(ModelMismatchError, match=re.escape(str(path))):
        load_sb3_model("sac", path, env)
    ppo = tmp_path / "ppo.zip"
    PPO("MlpPolicy", env, n_steps=64, batch_size=64, policy_kwargs={"net_arch": [8]}).save(ppo)
    with pytest.raises(ModelMismatchError, match=re.escape(str(ppo))):
        load_sb3_model("sac", ppo, env)
    # a checkpoint of the wrong env in a run folder: resuming names the checkpoint file
    cfg = tiny_config(tmp_path, "sac")
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    c = load_agent_config(cfg, "sac")
    (run / "run.json").write_text(json.dumps({"algo": "sac", "base": "none", "baseline": None, "seed": 0,
                                              "env_id": c.env_id, "config_sha256": c.sha256}))
    zip_file, _, state_file = checkpoint_files(run / "checkpoints", 10)
    os.replace(path, zip_file)
    state_file.write_text(json.dumps({"step": 10, "monitor_episodes": 0, "wall_time_s": 0.0, "sessions": []}))
    with pytest.raises(ModelMismatchError, match=re.escape(str(zip_file))):
        train("sac", "none", 100, 0, cfg, out=tmp_path / "m", runs_dir=run, resume=True, eval_freq=0, progress=False)
    env.close()


# -- rl-zoo3 and the CLI ------------------------------------------------------------------

def test_rl_zoo3_trains_with_the_shipped_conf_file(tmp_path):
    pytest.importorskip("rl_zoo3")
    conf = config_path("agents", "rl_zoo3_sac.yaml")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", "FSMMContact-v0", "--gym-packages",
           "fsmm_gym", "--conf-file", str(conf), "-n", "300", "-f", str(tmp_path / "logs"), "--eval-freq", "-1",
           "--num-threads", "1", "--seed", "0"]
    done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    run = tmp_path / "logs" / "sac" / "FSMMContact-v0_1"
    assert (run / "FSMMContact-v0.zip").exists()
    rows = read_monitor(run / "0.monitor.csv")
    assert len(rows) == 1 and {"contact_force", "diverged", "reward_force_tracking"} <= set(rows[0])


def test_train_subcommand_is_registered():
    from fsmm_gym.cli import build_parser

    args = build_parser().parse_args(["train", "--algo", "ppo", "--base", "none", "--timesteps", "10", "--resume"])
    assert args.algo == "ppo" and args.base == "none" and args.timesteps == 10 and args.resume
    with pytest.raises(SystemExit):
        build_parser().parse_args(["train", "--algo", "td3"])


def test_training_skips_torch_argument_checks_and_a_nan_policy_still_stops_with_a_named_error():
    """``apply_torch_settings`` turns torch.distributions' argument checks off (a speed setting: they
    would raise a bare ValueError on a NaN mean); a NaN policy then reaches the env, which refuses it."""
    import torch

    from fsmm_gym.agents.envs import make_vec_env
    from fsmm_gym.batch.core import available_threads
    from fsmm_gym.errors import InvalidActionError

    cfg = load_agent_config(config_path("agents", "ppo_vec.yaml"), "ppo")
    before = torch.distributions.Distribution._validate_args
    try:
        cfg.apply_torch_settings()
        assert torch.distributions.Distribution._validate_args is False and torch.get_num_threads() == cfg.torch_threads
        env = make_vec_env(cfg.env_id, "robust_force_fig4_7", cfg.env_kwargs, 2, num_threads=cfg.env_threads + 99)
        assert env.unwrapped.core.num_threads == min(cfg.env_threads + 99, available_threads())  # at most the CPUs
        model = PPO("MlpPolicy", env, n_steps=8, batch_size=16, seed=0, device="cpu")
        with torch.no_grad():
            model.policy.action_net.bias.fill_(float("nan"))
        with pytest.raises(InvalidActionError):
            model.learn(16)
        env.close()
    finally:
        torch.distributions.Distribution.set_default_validate_args(before)
