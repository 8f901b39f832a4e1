"""``fsmm gap``: the adaptation-gap gate of issue 18 on every task (docs/gap.md)."""

from __future__ import annotations

import argparse
import time

from fsmm_gym.errors import InvalidParameterError, UnknownParameterError
from fsmm_gym.io import output_folder

# Outputs of a plain `fsmm gap` go beside the leaderboard's (runs/ is git-ignored); the committed
# results/gap/ is named with --out.
DEFAULT_OUT = "runs/gap"
BASE_TASK = "FSMMContact-v0"


def default_tasks() -> tuple[str, ...]:
    """``FSMMContact-v0`` and the suite's tasks (``fsmm_gym.identity.TASK_ENV_IDS``, read now)."""
    from fsmm_gym import identity

    return (BASE_TASK, *(t for t in identity.TASK_ENV_IDS if t != BASE_TASK))


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "gap", help="the adaptation-gap gate: does per-episode tuning of the report's law pay, per task",
        description="For each task, run the candidate tunings of the robust force-based law (configs/gap/grid.yaml) "
                    "on training episodes, pick the best fixed one, and compare it on held-out episodes with an "
                    "oracle that tunes per episode knowing the true parameters; also run the reference entries "
                    "(soft set-point, PI residual). Writes gap.md/.json/.csv/.png under --out (finished jobs are "
                    "cached in --out/episodes/, so a rerun resumes) and prints the table. Exit 0 on success, 2 on "
                    "bad input, 1 when an output file cannot be written.")
    p.add_argument("--tasks", nargs="+", metavar="ENV_ID",
                   help="task env ids (default: FSMMContact-v0 and every id of fsmm_gym.identity.TASK_ENV_IDS)")
    p.add_argument("--episodes", metavar="N", default=None,
                   help="evaluation episodes per task (default: the config's protocol.eval_episodes)")
    p.add_argument("--train-episodes", metavar="M", default=None,
                   help="training episodes per task (default: the config's protocol.train_episodes)")
    p.add_argument("--config", default="grid", help="gap config name (configs/gap) or YAML path; default grid")
    p.add_argument("--out", type=output_folder, default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT}/)")
    p.add_argument("--workers", metavar="W", default=None,
                   help="worker processes (default: number of cores, at most 8)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    p.add_argument("--no-plots", action="store_true", help="skip gap.png")
    p.set_defaults(func=run)


def _count(option: str, text: str | None) -> int | None:
    """A positive integer option (parsed here, so that a mistake is one line and exit 2)."""
    if text is None:
        return None
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise InvalidParameterError(option, text, "must be an integer >= 1")
    return value


def check_tasks(tasks: list[str] | None) -> list[str]:
    """The task ids to run (default ``default_tasks()``), each once and each one of those.

    Raises:
        UnknownParameterError: An id that is not a task of the gate.
        InvalidParameterError: An id given twice.
    """
    known = default_tasks()
    chosen = list(tasks or known)
    for task in chosen:
        if task not in known:
            raise UnknownParameterError(task, list(known), where="task")
    if len(set(chosen)) != len(chosen):
        raise InvalidParameterError("--tasks", " ".join(chosen), "names a task twice")
    return chosen


def run(args: argparse.Namespace) -> int:
    from fsmm_gym.evaluation.gap import compute_gap
    from fsmm_gym.evaluation.gap_config import load_gap_config
    from fsmm_gym.evaluation.report import provenance
    from fsmm_gym.evaluation.runner import default_workers
    from fsmm_gym.preflight import check_writable_dir

    episodes, train = _count("--episodes", args.episodes), _count("--train-episodes", args.train_episodes)
    workers = _count("--workers", args.workers) or default_workers()
    tasks = check_tasks(args.tasks)
    config = load_gap_config(args.config)
    check_writable_dir(args.out)
    progress = not args.no_progress
    if progress:
        print(f"fsmm gap: {len(tasks)} task(s) x {len(config.candidates)} candidates, {workers} worker(s): "
              f"{', '.join(tasks)}", flush=True)
    t0 = time.perf_counter()
    table = compute_gap(config, tasks, args.out, workers=workers, progress=progress, train_episodes=train,
                        eval_episodes=episodes, provenance=provenance())
    paths = table.write(args.out, plots=not args.no_plots)
    print(table.to_markdown())
    if progress:
        print(f"fsmm gap: wrote {', '.join(str(p) for p in paths.values())} in {time.perf_counter() - t0:.0f} s")
    return 0
