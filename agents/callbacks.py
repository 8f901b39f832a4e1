"""Training callbacks: evaluation on a benchmark suite, atomic checkpoints, episode statistics.

Evaluation uses ``fsmm_gym.evaluation`` exactly as the leaderboard does (the entry's env
kwargs, ``lockstep_rollouts`` of the batch-invariant actor ``MLPActor``, ``episode_metrics``,
``summarize_entry``), and the best model is the first of ``rank_entries``: highest
stability rate, then lowest interquartile mean (IQM) of the relative force error; on a
tie the earlier evaluation is kept.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback

from fsmm_gym.evaluation.aggregate import rank_entries, summarize_entry
from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.metrics import episode_metrics
from fsmm_gym.evaluation.policies import MLPActor
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import Suite
from fsmm_gym.io import atomic_path, atomic_write_json

from .artifacts import checkpoint_files, checkpoint_steps
from .envs import EPISODE_KEYS


@dataclass
class EvalRecord:
    """One evaluation of the policy on the suite, at ``step`` env steps.

    Attributes:
        step: Training env steps when it was evaluated.
        stability_rate: Fraction of stable episodes.
        stability_ci: Wilson 95% interval.
        iqm_force_error_rel: IQM of the episodes' relative force error.
        iqm_force_error_rel_ci: Stratified bootstrap 95% interval.
        n_episodes: Episodes evaluated.
        wall_s: Seconds the evaluation took.
        model_file: The saved model, relative to the run folder, if it was the best so far.
        episodes: Per-episode ``key``, ``stable``, ``force_error_rel`` and reasons.
    """

    step: int
    stability_rate: float
    stability_ci: list[float]
    iqm_force_error_rel: float
    iqm_force_error_rel_ci: list[float]
    n_episodes: int
    wall_s: float
    model_file: str | None = None
    episodes: list[dict[str, Any]] = field(default_factory=list)

    @property
    def name(self) -> str:
        """Sort name for ``rank_entries``: ties go to the earlier step."""
        return f"step{self.step:012d}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def evaluate_on_suite(policy, suite: Suite, baseline: str | None, env_kwargs: dict[str, Any],
                      step: int = 0) -> EvalRecord:
    """Run ``policy`` (SB3 ``predict``) on every episode of ``suite``; aggregate like the leaderboard.

    Args:
        policy: Object with SB3's ``predict``; acts deterministically.
        suite: The evaluation suite (``load_suite("quick")``).
        baseline: Inner controller config, None for none.
        env_kwargs: Env kwargs of the training run (``residual_scale`` ...).
        step: Training step recorded in the result.
    """
    started = time.perf_counter()
    entry = Entry(name="training", kind="sb3", baseline=baseline, env_kwargs=dict(env_kwargs))
    actor = MLPActor.from_sb3(policy) if hasattr(policy, "policy") else policy  # as the leaderboard runs it
    metrics, walls, episodes = [], [], []
    for ep, (params, trace) in zip(suite.episodes, lockstep_rollouts(suite.env_id, entry.env_config(),
                                                                      suite.episodes, actor)):
        m = episode_metrics(trace)
        metrics.append(m)
        walls.append(params["wall_stiffness"])
        episodes.append({"key": ep.key, "stable": bool(m.stable), "force_error_rel": m.force_error_rel,
                         "instability_reasons": list(m.instability_reasons)})
    s = summarize_entry(f"step{step:012d}", metrics, walls).overall
    return EvalRecord(step=step, stability_rate=s.stability_rate, stability_ci=list(s.stability_ci),
                      iqm_force_error_rel=s.iqm_force_error_rel, iqm_force_error_rel_ci=list(s.iqm_force_error_rel_ci),
                      n_episodes=s.n_episodes, wall_s=time.perf_counter() - started, episodes=episodes)


def best_record(history: list[EvalRecord]) -> EvalRecord | None:
    """The best evaluation by the leaderboard's rule (``rank_entries``), or None."""
    return rank_entries(history)[0] if history else None  # type: ignore[arg-type,return-value]


def load_history(path: Path, up_to_step: int | None = None) -> list[EvalRecord]:
    """Evaluation history from ``path`` (empty if absent), keeping steps ``<= up_to_step``."""
    if not path.exists():
        return []
    records = [EvalRecord(**r) for r in json.loads(path.read_text())]
    return [r for r in records if up_to_step is None or r.step <= up_to_step]


class SuiteEvalCallback(BaseCallback):
    """Evaluate every ``eval_freq`` env steps; save each new best model; log to TensorBoard.

    Args:
        suite: Evaluation suite.
        baseline: Inner controller config of the run (None: none).
        env_kwargs: Env kwargs of the run.
        eval_freq: Env steps between evaluations (counted from step 0, so a resumed run
            evaluates at the same steps).
        run_dir: Run folder; the history goes to ``eval_history.json`` and best models
            to ``evals/best_<step>.zip`` (never deleted, so a resume can fall back).
        history: Evaluations so far (a resumed run's, up to its checkpoint).
    """

    def __init__(self, suite: Suite, baseline: str | None, env_kwargs: dict[str, Any], eval_freq: int,
                 run_dir: Path, history: list[EvalRecord] | None = None, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.suite, self.baseline, self.env_kwargs = suite, baseline, env_kwargs
        self.eval_freq = int(eval_freq)
        self.run_dir = Path(run_dir)
        self.history: list[EvalRecord] = list(history or [])
        self.eval_wall_s = 0.0
        self._next = 0

    @property
    def history_path(self) -> Path:
        return self.run_dir / "eval_history.json"

    def _on_training_start(self) -> None:
        self._next = (self.num_timesteps // self.eval_freq + 1) * self.eval_freq if self.eval_freq else 0

    def _on_step(self) -> bool:
        if self.eval_freq and self.num_timesteps >= self._next:
            self._next = (self.num_timesteps // self.eval_freq + 1) * self.eval_freq
            self.evaluate_now()
        return True

    def evaluate_now(self) -> EvalRecord:
        """Evaluate the current model at its current step; return the record."""
        step = int(self.model.num_timesteps)
        record = evaluate_on_suite(self.model, self.suite, self.baseline, self.env_kwargs, step)
        self.eval_wall_s += record.wall_s
        if best_record(self.history + [record]) is record:
            record.model_file = f"evals/best_{step}.zip"
            with atomic_path(self.run_dir / record.model_file) as tmp:
                self.model.save(tmp)
        self.history.append(record)
        atomic_write_json(self.history_path, [r.to_dict() for r in self.history])
        if self.logger is not None:
            self.logger.record("eval/stability_rate", record.stability_rate)
            self.logger.record("eval/iqm_force_error_rel", record.iqm_force_error_rel)
        if self.verbose:
            print(f"eval at {step} steps: stability {record.stability_rate:.2f}, "
                  f"IQM force error {record.iqm_force_error_rel:.4f}{' (best)' if record.model_file else ''}")
        return record


class AtomicCheckpointCallback(CheckpointCallback):
    """SB3's CheckpointCallback with consistent, atomic checkpoints, a state file, and pruning.

    A checkpoint is written at the first rollout start at or after each multiple of
    ``save_freq`` env steps (counted from step 0; 0: none), at the first rollout start
    ``max_interval_s`` seconds of wall time or more after the previous checkpoint (0:
    none), at the first rollout start after ``request_stop()`` (a signal: training then
    stops, ``interrupted`` is set), and at the end of training. At a rollout start every
    counted step is stored in the replay buffer and trained on (SAC: at most
    ``train_freq`` steps past the multiple; PPO: on a rollout boundary), so a resume loses
    nothing. It writes, each atomically, ``rl_model_replay_buffer_<N>_steps.pkl``
    (off-policy algorithms), ``rl_model_state_<N>_steps.json`` (``state_fn()``: what a
    resume needs besides the model) and, last, ``rl_model_<N>_steps.zip``: a checkpoint is
    complete once its zip exists. Only the newest ``keep`` checkpoints are kept.
    """

    def __init__(self, save_freq: int, save_path: str | Path, state_fn: Callable[[], dict[str, Any]],
                 keep: int = 2, max_interval_s: float = 0.0, verbose: int = 0) -> None:
        super().__init__(save_freq, str(save_path), name_prefix="rl_model", save_replay_buffer=True, verbose=verbose)
        self.state_fn = state_fn
        self.keep = int(keep)
        self.max_interval_s = float(max_interval_s)
        self.interrupted = False
        self._stop_requested = False
        self._next: int | None = None
        self._saved = -1
        self._saved_at = time.monotonic()

    @property
    def saved_step(self) -> int:
        """The step of the newest checkpoint (the start step until one is written)."""
        return self._saved

    def request_stop(self) -> None:
        """Checkpoint at the next rollout start and stop training there (safe in a signal handler)."""
        self._stop_requested = True

    def _on_training_start(self) -> None:
        self._next = (self.num_timesteps // self.save_freq + 1) * self.save_freq if self.save_freq > 0 else None
        self._saved = self.num_timesteps
        self._saved_at = time.monotonic()

    def _on_step(self) -> bool:
        return not self.interrupted

    def _on_rollout_start(self) -> None:
        if self._stop_requested:
            if self.num_timesteps > self._saved:
                self.save_now()
            self.interrupted = True
            return
        due = self._next is not None and self.num_timesteps >= self._next
        if due:
            self._next = (self.num_timesteps // self.save_freq + 1) * self.save_freq
        late = self.max_interval_s > 0 and time.monotonic() - self._saved_at >= self.max_interval_s
        if due or (late and self.num_timesteps > self._saved):
            self.save_now()

    def _on_training_end(self) -> None:
        if self.num_timesteps > self._saved and not self.interrupted:
            self.save_now()

    def save_now(self) -> Path:
        """Write a checkpoint of the current step; return the model zip's path."""
        if getattr(self.model, "replay_buffer", None) is not None:
            with atomic_path(self._checkpoint_path("replay_buffer_", extension="pkl")) as tmp:
                self.model.save_replay_buffer(tmp)  # type: ignore[attr-defined]
        atomic_write_json(self._checkpoint_path("state_", extension="json"), self.state_fn())
        model_path = Path(self._checkpoint_path(extension="zip"))
        with atomic_path(model_path) as tmp:
            self.model.save(tmp)
        self._saved = self.num_timesteps
        self._saved_at = time.monotonic()
        if self.verbose >= 2:
            print(f"checkpoint {model_path}")
        self._prune()
        return model_path

    def _prune(self) -> None:
        for step in checkpoint_steps(Path(self.save_path))[:-self.keep]:
            for path in checkpoint_files(Path(self.save_path), step):
                path.unlink(missing_ok=True)


class EpisodeInfoCallback(BaseCallback):
    """Log ``EPISODE_KEYS`` of finished episodes to TensorBoard as ``episode/<key>`` (means)."""

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", []):
            if "episode" in info:
                for key in EPISODE_KEYS:
                    if key in info:
                        self.logger.record_mean(f"episode/{key}", float(info[key]))
        return True
