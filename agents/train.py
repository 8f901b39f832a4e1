"""Train a SAC or PPO agent, alone or as a residual on an analytical inner controller.

``train(algo, base, timesteps, seed, config)`` builds the env (``envs.make_env``), the SB3
model (``configs/agents/<algo>.yaml``), and learns with a progress bar, TensorBoard logs, a
Monitor CSV, periodic evaluation on the config's suite (best model kept by the
leaderboard's rule), and atomic checkpoints (model, replay buffer, state). With
``resume=True`` an interrupted run restarts from its newest complete checkpoint: it loads
the model (and the replay buffer), drops the Monitor rows and evaluations logged after
that checkpoint, and learns the remaining ``timesteps - model.num_timesteps`` steps with
``reset_num_timesteps=False``. The episode that was running at the checkpoint is lost
(the env is reset) and the env's random stream is reseeded with ``seed + step``.
"""

from __future__ import annotations

import signal
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from fsmm_gym.errors import InvalidParameterError, RunStateError
from fsmm_gym.evaluation.model_files import load_sb3_zip
from fsmm_gym.io import atomic_path, atomic_write_json, remove_orphaned_temporaries

from .artifacts import (
    RunPaths,
    checkpoint_files,
    checkpoint_problem,
    checkpoint_steps,
    default_model_dir,
    is_shipped_model,
    read_json,
    read_run_json,
    truncate_monitor,
    versions,
    write_model_dir,
)
from .config import CHECKPOINT_INTERVAL_S, AgentConfig, load_agent_config, resolve_base, sb3_class

MAX_TRAINING_SEED = 100_000  # training seeds stay below the held-out suite's (configs/suites/test.yaml)


@dataclass(frozen=True)
class TrainResult:
    """Where a run wrote its model folder, and its ``meta.json`` content."""

    model_dir: Path
    run_dir: Path
    meta: dict[str, Any]


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _identity(cfg: AgentConfig, label: str, baseline: str | None, seed: int) -> dict[str, Any]:
    return {"algo": cfg.algo, "base": label, "baseline": baseline, "seed": seed, "env_id": cfg.env_id,
            "config_sha256": cfg.sha256}


def _check_run_dir(paths: RunPaths, identity: dict[str, Any], resume: bool) -> None:
    if paths.run_json.exists():
        old = read_run_json(paths.run_json)
        if resume and any(old.get(k) != v for k, v in identity.items()):
            diff = {k: (old.get(k), v) for k, v in identity.items() if old.get(k) != v}
            raise RunStateError(f"{paths.root}: holds another run than the one to resume "
                                f"(saved vs asked: {diff}); use another --runs-dir or remove it")
    if not resume and (checkpoint_steps(paths.checkpoints) or paths.history.exists()):
        raise RunStateError(f"{paths.root}: holds a previous run; pass --resume to continue it or remove the folder")


def _resume_step(paths: RunPaths) -> int | None:
    """The newest checkpoint that is readable; each newer unreadable one is skipped with a warning."""
    steps = checkpoint_steps(paths.checkpoints)
    for step in reversed(steps):
        problem = checkpoint_problem(paths.checkpoints, step)
        if problem is None:
            return step
        warnings.warn(f"{checkpoint_files(paths.checkpoints, step)[0]}: unreadable checkpoint ({problem}); "
                      "falling back to the previous one", RuntimeWarning, stacklevel=3)
    if steps:
        raise RunStateError(f"{paths.checkpoints}: no readable checkpoint to resume from; remove the folder")
    return None


@contextmanager
def _stop_on_signals(stop: Callable[[], None] | None) -> Iterator[None]:
    """While in the block, SIGINT and SIGTERM call ``stop`` (a second one interrupts at once)."""
    if stop is None or threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def handler(signum, frame):
        if received:
            raise KeyboardInterrupt
        received.append(signum)
        stop()

    old = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, previous in old.items():
            signal.signal(sig, previous)


def _load_checkpoint(cls: type, paths: RunPaths, step: int, env, seed: int):
    model_file, buffer_file, _ = checkpoint_files(paths.checkpoints, step)
    # without unpickling code from the zip; ModelMismatchError naming it for other spaces or foreign files
    model = load_sb3_zip(cls, model_file, env, attach_env=True, tensorboard_log=str(paths.tensorboard))
    if hasattr(model, "replay_buffer"):
        if not buffer_file.exists():
            raise RunStateError(f"{buffer_file}: replay buffer of the checkpoint is missing")
        try:
            model.load_replay_buffer(buffer_file)
        except Exception as exc:  # whole (checkpoint_problem) but not a buffer: pickle or SB3 errors of any kind
            raise RunStateError(f"{buffer_file}: cannot load the checkpoint's replay buffer "
                                f"({exc.__class__.__name__}: {exc})") from None
    model.set_random_seed(seed + step)
    return model


def rollout_steps(model) -> int | None:
    """Env steps that one call of the model's rollout collection takes, or None if not fixed.

    ``learn`` stops only between rollouts: PPO collects ``n_steps`` per env, SAC
    ``train_freq`` steps per env (None when ``train_freq`` counts episodes).
    """
    if hasattr(model, "n_steps"):
        return int(model.n_steps) * int(model.n_envs)
    train_freq = getattr(model, "train_freq", None)
    if train_freq is not None and train_freq.unit.value == "step":
        return int(train_freq.frequency) * int(model.n_envs)
    return None


def planned_steps(done: int, total: int, rollout: int | None) -> int:
    """The step count a run from ``done`` steps ends at when asked for ``total``: whole rollouts."""
    if total <= done:
        return done
    if rollout is None:
        return total
    return done + -(-(total - done) // rollout) * rollout


def train(algo: str, base: str = "robust_force", timesteps: int | None = None, seed: int = 0,
          config: str | Path | None = None, *, out: str | Path | None = None, runs_dir: str | Path | None = None,
          resume: bool = False, force: bool = False, eval_freq: int | None = None, checkpoint_freq: int | None = None,
          checkpoint_interval_s: float = CHECKPOINT_INTERVAL_S, progress: bool = True, callbacks: list | None = None, verbose: int = 0,
          max_env_threads: int | None = None) -> TrainResult:
    """Train one agent and write its model folder.

    Args:
        algo: ``"sac"`` or ``"ppo"``.
        base: ``"robust_force"``, ``"robust_position"``, ``"none"`` (``config.BASES``), or a
            ``configs/baselines`` name or YAML path.
        timesteps: Total env steps of the run (default: the config's ``n_timesteps``).
        seed: Training seed, ``0 <= seed < 100000`` (evaluation suites use larger ones).
        config: Agent config YAML (default ``configs/agents/<algo>.yaml``).
        out: Model folder (default ``runs/models/<algo>_<base>/seed<seed>``).
        runs_dir: Scratch folder (default ``runs/<algo>_<base>/seed<seed>``).
        resume: Continue the run in ``runs_dir`` from its newest checkpoint (a fresh start
            if it has none).
        force: Allow ``out`` to be a shipped model's folder (under the package's
            ``agents/models``), which the run then overwrites.
        eval_freq: Override the config's ``eval_freq`` (0: no evaluation).
        checkpoint_freq: Override the config's ``checkpoint_freq`` (0: none).
        checkpoint_interval_s: Also checkpoint at the first rollout start this many
            seconds of wall time after the previous checkpoint (0: only by steps). With
            either on, SIGINT and SIGTERM checkpoint at the next rollout start and stop
            the run with ``KeyboardInterrupt``.
        progress: Show SB3's progress bar.
        callbacks: Extra SB3 callbacks, run after the built-in ones.
        verbose: SB3 verbosity.
        max_env_threads: At most this many threads step the vector env (a cap on the config's
            ``env_threads``, for a process given fewer CPUs, such as a sweep's trial); None: no cap.
            The numbers do not depend on it.

    Raises:
        ConfigFileError: A bad config. RunStateError: ``runs_dir`` holds another or a
        finished-but-not-resumed run, or ``out`` is a shipped model and ``force`` is False.
        ModelMismatchError: A checkpoint does not fit the env.
    """
    from stable_baselines3.common.callbacks import CallbackList

    from fsmm_gym.errors import ConfigFileError
    from fsmm_gym.evaluation.suites import load_suite, task_ids

    from .callbacks import AtomicCheckpointCallback, EpisodeInfoCallback, SuiteEvalCallback, best_record, load_history
    from .envs import make_env, make_vec_env
    from .shaping import shape_env

    cfg = load_agent_config(config, algo)
    cls = sb3_class(algo)
    label, baseline = resolve_base(base)
    if not isinstance(seed, int) or not 0 <= seed < MAX_TRAINING_SEED:
        raise InvalidParameterError("seed", seed, f"must be an integer in [0, {MAX_TRAINING_SEED})")
    total = int(timesteps if timesteps is not None else cfg.n_timesteps)
    if total < 1:
        raise InvalidParameterError("timesteps", timesteps, "must be >= 1")
    eval_freq = cfg.eval_freq if eval_freq is None else int(eval_freq)
    ckpt_freq = cfg.checkpoint_freq if checkpoint_freq is None else int(checkpoint_freq)
    paths = RunPaths(Path(runs_dir) if runs_dir is not None else Path("runs") / f"{algo}_{label}" / f"seed{seed}")
    out_dir = Path(out) if out is not None else default_model_dir(algo, label, seed)
    if not force and is_shipped_model(out_dir):
        raise RunStateError(f"{out_dir}: holds a shipped model; pass --force to overwrite it or choose another --out")
    identity = _identity(cfg, label, baseline, seed)
    _check_run_dir(paths, identity, resume)
    # a shipped suite name means the agent's task's suite of that name (configs/suites/<task>/), on every task
    task = cfg.env_id if cfg.env_id in task_ids() else None
    suite = load_suite(cfg.eval_suite, task=task) if eval_freq > 0 else None
    if suite is not None and suite.env_id != cfg.env_id:
        raise ConfigFileError(cfg.path, "eval_suite",
                              f"suite {suite.name!r} runs {suite.env_id}, the agent {cfg.env_id}")
    cfg.apply_torch_settings()

    remove_orphaned_temporaries(paths.root)
    start = _resume_step(paths) if resume else None

    lagrange = None

    def make(monitor: Path, append_monitor: bool = False, lam: float | None = None):
        nonlocal lagrange
        if cfg.n_envs == 1:
            return make_env(cfg.env_id, baseline, cfg.env_kwargs, monitor, append_monitor=append_monitor)
        threads = cfg.env_threads if max_env_threads is None else max(1, min(cfg.env_threads, max_env_threads))
        venv = make_vec_env(cfg.env_id, baseline, cfg.env_kwargs, cfg.n_envs, monitor, append_monitor=append_monitor,
                            num_threads=threads)
        venv, lagrange = shape_env(venv, cfg.lagrangian, cfg.action_rate_weight, lam)
        return venv

    def episodes_logged() -> int:
        return len(env.get_episode_lengths()) if cfg.n_envs == 1 else int(env.episode_count)

    state: dict[str, Any] = {"wall_time_s": 0.0, "cpu_time_s": 0.0, "sessions": [], "resumed_from": [],
                             "monitor_episodes": 0}
    if start is not None:
        model_file, _, state_file = checkpoint_files(paths.checkpoints, start)
        state = read_json(state_file)
        truncate_monitor(paths.monitor, int(state["monitor_episodes"]))
        env = make(paths.monitor, append_monitor=True, lam=state.get("lagrange_lambda"))
        model = _load_checkpoint(cls, paths, start, env, seed)
        state["resumed_from"] = list(state.get("resumed_from", [])) + [str(model_file)]
        history = load_history(paths.history, up_to_step=start)
        print(f"resuming from {model_file} ({start} of {total} steps)")
    else:
        if resume:
            print(f"no checkpoint in {paths.checkpoints}: starting a fresh run")
        paths.root.mkdir(parents=True, exist_ok=True)
        atomic_write_json(paths.run_json, {**identity, "config_file": cfg.source, "created_utc": _now()})
        env = make(paths.monitor)
        model = cls(cfg.policy, env, seed=seed, device="cpu", verbose=verbose,
                    tensorboard_log=str(paths.tensorboard), **cfg.sb3_kwargs())
        history = []
    session = {"started_utc": _now(), "from_step": int(model.num_timesteps)}
    t0, cpu0 = time.perf_counter(), time.process_time()  # wall and this process's CPU seconds (all its threads)
    evaluator = SuiteEvalCallback(suite, baseline, cfg.env_kwargs, eval_freq, paths.root, history,
                                  verbose=verbose) if suite is not None else None

    def checkpoint_state() -> dict[str, Any]:
        return {"step": int(model.num_timesteps), "wall_time_s": state["wall_time_s"] + time.perf_counter() - t0,
                "cpu_time_s": state.get("cpu_time_s", 0.0) + time.process_time() - cpu0,
                "monitor_episodes": int(state["monitor_episodes"]) + episodes_logged(),
                "sessions": state["sessions"] + [{**session, "to_step": int(model.num_timesteps)}],
                "resumed_from": state["resumed_from"],
                "lagrange_lambda": lagrange.penalty.lam if lagrange is not None else None}

    cbs: list = [EpisodeInfoCallback()]
    if lagrange is not None:
        cbs.append(lagrange)
    if evaluator is not None:
        cbs.append(evaluator)
    checkpointer = None
    if ckpt_freq > 0 or checkpoint_interval_s > 0:
        checkpointer = AtomicCheckpointCallback(max(ckpt_freq, 0), paths.checkpoints, checkpoint_state,
                                                cfg.keep_checkpoints, checkpoint_interval_s, verbose=verbose)
        cbs.append(checkpointer)
    cbs += list(callbacks or [])
    remaining = total - int(model.num_timesteps)
    rollout = rollout_steps(model)
    planned = planned_steps(int(model.num_timesteps), total, rollout)
    if planned > total:
        print(f"timesteps {total} is not a whole number of {algo} rollouts ({rollout} env steps each) "
              f"from step {model.num_timesteps}: the run takes {planned} steps")
    if remaining > 0:
        with _stop_on_signals(checkpointer.request_stop if checkpointer is not None else None):
            model.learn(remaining, callback=CallbackList(cbs), tb_log_name=f"{algo}_{label}_seed{seed}",
                        reset_num_timesteps=start is None, progress_bar=progress)
    if checkpointer is not None and checkpointer.interrupted:
        env.close()
        # learn() counts the step whose callback stopped it; the checkpoint holds the steps before it
        print(f"stopped at {checkpointer.saved_step} steps; checkpoint in {paths.checkpoints}; continue with --resume")
        raise KeyboardInterrupt
    with atomic_path(paths.final_model) as tmp:
        model.save(tmp)
    if evaluator is not None and (not evaluator.history or evaluator.history[-1].step != model.num_timesteps):
        if remaining <= 0:  # learn() did not run: the model has no logger (the run's TensorBoard one), the callback no model
            from stable_baselines3.common.utils import configure_logger

            model.set_logger(configure_logger(verbose, str(paths.tensorboard), f"{algo}_{label}_seed{seed}",
                                              reset_num_timesteps=False))
            evaluator.init_callback(model)
        evaluator.evaluate_now()
        model.logger.dump(int(model.num_timesteps))  # learn() has returned: nothing else writes the final evaluation
    learn_wall, learn_cpu = time.perf_counter() - t0, time.process_time() - cpu0
    scale = env.unwrapped.residual_scale if cfg.n_envs == 1 else env.get_attr("residual_scale")[0]
    residual = (cfg.env_kwargs or {}).get("action_mode", "residual") == "residual"
    residual_scale = float(scale) if baseline and residual else None  # no force residual in the variable-impedance mode
    eval_wall = evaluator.eval_wall_s if evaluator is not None else 0.0
    env.close()

    history_dicts = [r.to_dict() for r in evaluator.history] if evaluator is not None else []
    best = best_record(evaluator.history) if evaluator is not None else None
    if best is not None and best.model_file is not None:
        chosen = paths.root / best.model_file
        selection = {"rule": "best evaluation by rank_entries: stability rate, then IQM relative force error",
                     "suite": suite.name if suite else None, "step": best.step,
                     "stability_rate": best.stability_rate, "iqm_force_error_rel": best.iqm_force_error_rel}
    else:
        chosen = paths.final_model
        selection = {"rule": "final model (no evaluation)", "step": int(model.num_timesteps)}
    session_steps = int(model.num_timesteps) - session["from_step"]
    meta = {
        **identity, "env_kwargs": cfg.env_kwargs, "config_file": cfg.source, "timesteps_requested": total,
        "training_steps": int(model.num_timesteps), "wall_time_s": state["wall_time_s"] + learn_wall,
        "cpu_time_s": state.get("cpu_time_s", 0.0) + learn_cpu,
        "session_env_steps_per_s": session_steps / max(learn_wall - eval_wall, 1e-9) if session_steps else None,
        "sessions": state["sessions"] + [{**session, "to_step": int(model.num_timesteps), "wall_s": learn_wall,
                                          "cpu_s": learn_cpu, "eval_wall_s": eval_wall}],
        "resumed_from": state["resumed_from"], "model_selection": selection, "eval_suite": cfg.eval_suite,
        "eval_freq": eval_freq, "residual_scale_n": residual_scale,
        "observation_normalization": "none: the env scales observations (fsmm_gym.control.observation)",
        "versions": versions(), "finished_utc": _now(), "run_dir": str(paths.root),
        "reward_shaping": {"lagrangian": cfg.lagrangian, "action_rate_weight": cfg.action_rate_weight,
                           "final_lambda": lagrange.penalty.lam if lagrange is not None else None},
    }
    write_model_dir(out_dir, chosen, cfg.text, history_dicts, paths.monitor, meta)
    return TrainResult(model_dir=out_dir, run_dir=paths.root, meta=meta)
