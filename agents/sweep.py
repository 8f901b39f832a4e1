"""``fsmm sweep``: a Ray Tune search over training settings x seeds, and promotion of its best trial.

Each trial is one call of ``fsmm_gym.agents.train.train`` (so it writes what ``fsmm train``
writes) with the point's agent config, evaluated during training on the sweep's
``eval_suite``; the trial's score is its selected model's evaluation (``meta.json``'s
``model_selection``: stability rate, then IQM of the relative force error). The best trial
is the first of ``rank_entries`` over the finished trials, the leaderboard's rule.

Experiment folder ``<out>/<name>/``::

    sweep.yaml                   the sweep config, verbatim (a resume must match it)
    experiment_state-*.json ...  Ray Tune's state (what Tuner.restore reads)
    trials/p<point>-seed<S>/
        agent_config.yaml        the point's agent config
        model/                   the model folder (model.zip, config.yaml, meta.json, learning_curve.png, ...)
        run/                     the scratch folder (tb/ TensorBoard, monitor.csv, checkpoints/, evals/)

Running the same command again resumes an interrupted sweep: finished trials are kept,
unfinished ones rerun, each continuing from its last training checkpoint. Trials write
into the experiment folder, so on a multi-node cluster ``--out`` must be a folder every
node sees (as Ray Tune requires of a local ``storage_path``).
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from fsmm_gym.errors import ConfigFileError, FSMMError, RunStateError
from fsmm_gym.io import atomic_write_text

from .config import BASES
from .sweep_config import SweepSpec

# CPUs Ray gives each trial; its vector env is stepped by at most as many threads (train's max_env_threads)
TRIAL_CPUS = 1


@dataclass(frozen=True)
class TrialScore:
    """A finished trial's score, in the fields ``rank_entries`` sorts by."""

    name: str
    stability_rate: float
    iqm_force_error_rel: float
    folder: Path
    meta: dict[str, Any]


def trial_label(point: int, seed: int) -> str:
    return f"p{point:03d}-seed{seed}"


def _trial(config: dict[str, Any], spec: SweepSpec, experiment: str) -> None:
    """Tune's trainable: train the trial's point and seed; report its selected model's scores."""
    from ray import tune

    from .train import train

    point, seed = int(config["point"]), int(config["seed"])
    folder = Path(experiment) / "trials" / trial_label(point, seed)
    folder.mkdir(parents=True, exist_ok=True)
    suite = None
    if spec.suite_text is not None:  # a suite file travels as text: workers share no file system with the driver
        suite = str(folder / "eval_suite.yaml")
        atomic_write_text(suite, spec.suite_text)
    text = spec.trial_config_text(spec.points[point], suite)
    meta = _finished_meta(folder / "model" / "meta.json", text, spec.timesteps)
    if meta is None:
        atomic_write_text(folder / "agent_config.yaml", text)
        meta = train(spec.algo, spec.base, spec.timesteps, seed, folder / "agent_config.yaml", out=folder / "model",
                     runs_dir=folder / "run", resume=True, progress=False, max_env_threads=TRIAL_CPUS).meta
    selection = meta["model_selection"]
    tune.report({"stability_rate": selection["stability_rate"], "iqm_force_error_rel": selection["iqm_force_error_rel"],
                 "selected_step": selection["step"], "model_dir": str(folder / "model")})


def _finished_meta(path: Path, config_text: str, timesteps: int) -> dict[str, Any] | None:
    """The ``meta.json`` of a trial that finished training this config, or None.

    An interruption can come after a trial wrote its model folder but before Tune recorded
    it as finished; Tune then reruns it, and this keeps it from being trained again.
    """
    if not path.exists():
        return None
    meta = json.loads(path.read_text())
    done = meta.get("config_sha256") == hashlib.sha256(config_text.encode()).hexdigest()
    return meta if done and meta.get("timesteps_requested") == timesteps else None


def run_sweep(spec: SweepSpec, out: str | Path, progress: bool = True) -> list[TrialScore]:
    """Run (or resume) the sweep in ``<out>/<name>`` on the Ray this process is connected to.

    Returns:
        The finished trials, best first.

    Raises:
        RunStateError: The folder holds another sweep. KeyboardInterrupt: the run was
        interrupted (Tune saved its state; run again to resume). FSMMError: a trial failed.
    """
    import ray
    from ray import tune

    if not ray.is_initialized():  # a Ray of its own: Tune's default would join another process's latest one
        ray.init(address="local", include_dashboard=False, logging_level=logging.WARNING)
    experiment = (Path(out) / spec.name).resolve()
    stored = experiment / "sweep.yaml"
    if stored.exists() and stored.read_text() != spec.text:
        raise RunStateError(f"{experiment}: holds another sweep (its sweep.yaml differs); use another --out or remove it")
    trainable = tune.with_resources(tune.with_parameters(_trial, spec=spec, experiment=str(experiment)),
                                    {"cpu": TRIAL_CPUS})
    if tune.Tuner.can_restore(str(experiment)):
        tuner = tune.Tuner.restore(str(experiment), trainable, resume_errored=True)
    else:
        experiment.mkdir(parents=True, exist_ok=True)
        atomic_write_text(stored, spec.text)
        tuner = tune.Tuner(
            trainable, param_space={"point": tune.grid_search(list(range(len(spec.points)))),
                                    "seed": tune.grid_search(list(spec.seeds))},
            tune_config=tune.TuneConfig(max_concurrent_trials=spec.max_concurrent_trials or None),
            run_config=tune.RunConfig(name=spec.name, storage_path=str(experiment.parent), verbose=1 if progress else 0))
    grid = tuner.fit()
    if grid.errors:  # a trial's named error (a checkpoint that does not fit ...) is raised as itself
        cause = getattr(grid.errors[0], "cause", None)
        raise cause if isinstance(cause, FSMMError) else grid.errors[0]
    scores = trial_scores(experiment)
    if len(scores) < len(spec.points) * len(spec.seeds):
        print(f"{len(scores)} of {len(spec.points) * len(spec.seeds)} trials finished; run the same command to resume")
        raise KeyboardInterrupt
    return scores


def trial_scores(experiment: str | Path) -> list[TrialScore]:
    """The finished trials of an experiment folder (those with a ``model/meta.json``), best first."""
    from fsmm_gym.evaluation.aggregate import rank_entries

    scores = []
    for meta_file in sorted(Path(experiment).glob("trials/*/model/meta.json")):
        meta = json.loads(meta_file.read_text())
        selection = meta["model_selection"]
        if "stability_rate" not in selection:
            continue  # trained without evaluation: no score
        scores.append(TrialScore(meta_file.parents[1].name, selection["stability_rate"],
                                 selection["iqm_force_error_rel"], meta_file.parents[1], meta))
    return rank_entries(scores)  # type: ignore[arg-type,return-value]


def promote(experiment: str | Path, name: str, entry_file: str | Path | None = None) -> Path:
    """Write a leaderboard entry (``kind: sb3``) for the best finished trial of ``experiment``.

    Args:
        experiment: The sweep's experiment folder (``<out>/<name>``).
        name: The entry's name.
        entry_file: Where to write it (default ``<experiment>/<name>.yaml``).

    Returns:
        The entry file, checked by ``load_entry``.

    Raises:
        RunStateError: The folder holds no sweep or no finished trial.
        ConfigFileError: ``name`` is not a plain name.
    """
    from fsmm_gym.config import check_name, load_yaml
    from fsmm_gym.evaluation.entries import load_entry

    folder = Path(experiment).resolve()
    if not (folder / "sweep.yaml").exists():
        raise RunStateError(f"{folder}: not a sweep's experiment folder (no sweep.yaml)")
    check_name(name, "--name", "name")
    scores = trial_scores(folder)
    if not scores:
        raise RunStateError(f"{folder}: no finished trial to promote; run or resume the sweep first")
    best, meta = scores[0], scores[0].meta
    baseline = BASES.get(meta["base"], meta["baseline"])
    sweep = {"eval_suite": "validation", **load_yaml(folder / "sweep.yaml")}
    entry = {"name": name, "kind": "sb3", "algo": meta["algo"], "baseline": baseline,
             "models": [str(best.folder / "model" / "model.zip")], "env_kwargs": meta["env_kwargs"],
             "description": f"Best trial {best.name} of sweep {sweep['name']} ({meta['training_steps']} steps, "
                            f"seed {meta['seed']}): on {sweep['eval_suite']} stability {best.stability_rate:.3f}, "
                            f"IQM rel. force error {best.iqm_force_error_rel:.4f}"}
    if baseline is None:
        entry.pop("baseline")
    path = Path(entry_file) if entry_file is not None else folder / f"{name}.yaml"
    if path.suffix not in (".yaml", ".yml"):
        raise ConfigFileError(str(path), None, "an entry file name ends in .yaml")
    atomic_write_text(path, yaml.safe_dump(entry, sort_keys=False))
    load_entry(path)
    return path
