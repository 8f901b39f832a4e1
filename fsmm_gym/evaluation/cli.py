"""``fsmm leaderboard``: rank entries on a suite and write tables, per-episode data and plots."""

from __future__ import annotations

import argparse
import sys
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import TYPE_CHECKING

from fsmm_gym.io import output_folder
from fsmm_gym.errors import ConfigFileError, InvalidParameterError

if TYPE_CHECKING:
    from fsmm_gym.evaluation.entries import Entry

# Outputs of a plain `fsmm leaderboard` go beside `fsmm train`'s (runs/ is git-ignored), never into
# the committed results/, which `make leaderboard` names with --out.
DEFAULT_OUT = "runs/leaderboard"


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "leaderboard", help="rank controllers on contact stability and force error",
        description="Run every entry on a suite (resuming from finished episodes in --out), then write "
                    "leaderboard.md/.csv/.json, episodes.csv and plots/ under --out, and print the table. "
                    "With --task, each task's leaderboard into --out/<task>/ and the board across tasks. "
                    "Exit code 0 on success, 2 on bad input (unknown task/suite/entry, malformed YAML, model "
                    "that does not fit the env), 1 when an output file cannot be written.")
    p.add_argument("--suite", default="standard", help="suite name (quick, standard, test, validation, stress; with "
                                                         "--task: each task's suite of that name) or YAML path; "
                                                         "default standard")
    p.add_argument("--task", nargs="+", metavar="TASK",
                   help="run the suite's tasks (slugs such as force_tracking, env ids, or all): each task's "
                        "leaderboard on its suite of that name into --out/<slug>/, then the board across tasks "
                        "(--out/suite.md/.csv/.json, suite_heatmap.png; docs/suite.md); default: FSMMContact-v0 "
                        "alone, its leaderboard in --out")
    p.add_argument("--entries", nargs="+", metavar="ENTRY",
                   help="entry names (configs/entries) or YAML paths; default: every shipped entry that applies "
                        "(a learned one whose saved spaces are not the env's is skipped, with a note)")
    p.add_argument("--out", type=output_folder, default=DEFAULT_OUT,
                   help=f"output folder (default {DEFAULT_OUT}/, beside `fsmm train`'s runs; "
                        "`make leaderboard` names results/ explicitly)")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes, or CPUs of the local Ray (default: number of cores)")
    p.add_argument("--backend", choices=("process", "ray"), default="process",
                   help="run members in local worker processes (default) or as Ray tasks (the ray extra)")
    p.add_argument("--address", default=None, metavar="ADDR",
                   help="with --backend ray: the Ray cluster to join (host:port from `ray start --head`, or auto); "
                        "default: start a local Ray with --workers CPUs")
    p.add_argument("--no-progress", action="store_true",
                   help="hide the progress bar (and, with --task, the line per task)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--videos", action="store_true",
                   help="also write a short video of each entry's best and worst episode to --out/videos/ "
                        "(needs the video extra and offscreen OpenGL: MUJOCO_GL=egl on headless Linux)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fsmm_gym.evaluation.entries import load_actor, load_entry, model_path, shipped_entries
    from fsmm_gym.evaluation.leaderboard import build_leaderboard
    from fsmm_gym.evaluation.runner import default_workers
    from fsmm_gym.evaluation.suites import load_suite
    from fsmm_gym.evaluation.work import process_start
    from fsmm_gym.preflight import SB3_MODULES, check_writable_dir, require_extra

    if args.address is not None and args.backend != "ray":
        raise InvalidParameterError("--address", args.address, "is only used with --backend ray")
    env_ids = _task_ids(args.task) if args.task else None
    suite = load_suite(args.suite) if env_ids is None else None
    entries = [load_entry(e) for e in (args.entries or shipped_entries())]
    sb3 = sorted(e.name for e in entries if e.kind == "sb3")
    if sb3:
        require_extra("train", f"fsmm leaderboard with sb3 entries ({', '.join(sb3)})", SB3_MODULES)
    names = [e.name for e in entries]
    for name in set(names):
        if names.count(name) > 1:
            raise ConfigFileError(name, "name", "two entries share this name")
    if suite is None:
        return _run_tasks(args, entries, env_ids or [])
    entries = [e.for_task(suite.env_id) for e in entries]  # as each runs on the suite's env (per_task overrides)
    if args.entries is None:  # every shipped entry: one trained for another task's spaces sits this env out
        from fsmm_gym.evaluation.suite_run import not_applicable

        skipped = {e.name: why for e in entries if (why := not_applicable(e, suite.env_id)) is not None}
        for name, why in sorted(skipped.items()):
            print(f"fsmm leaderboard: {name} does not apply to {suite.env_id} ({why}); skipped", file=sys.stderr)
        entries = [e for e in entries if e.name not in skipped]
    for entry in entries:  # fail before any episode runs if a model does not fit
        if entry.kind == "sb3":
            env = entry.make_env(suite.env_id)
            for m in entry.models:
                load_actor(entry.algo or "", model_path(m), env)  # loaded once: the preflight reuses it
            env.close()
    check_writable_dir(args.out)
    if args.videos:
        from fsmm_gym.evaluation.videos import check_video_output

        check_video_output(suite.env_id)
    workers = args.workers if args.workers is not None else default_workers()
    with _backend_session(args.backend, args.address, workers):  # joins or starts Ray before any episode runs
        text = build_leaderboard(entries, suite, Path(args.out), workers, progress=not args.no_progress,
                                 plots_on=not args.no_plots, started=process_start(), videos_on=args.videos,
                                 backend=args.backend, address=args.address)
    print(text)
    return 0


def _task_ids(tasks: list[str]) -> list[str]:
    """The env ids of ``--task``'s values (``all``: every task of the suite), in the order given."""
    from fsmm_gym.evaluation.suites import resolve_task, task_ids

    if "all" in tasks:
        if len(tasks) > 1:
            raise InvalidParameterError("--task", " ".join(tasks), "give 'all' alone or task names")
        return list(task_ids())
    return list(dict.fromkeys(resolve_task(t) for t in tasks))


def _run_tasks(args: argparse.Namespace, entries: list[Entry], env_ids: list[str]) -> int:
    """``--task``: each task's leaderboard, then the board across them (``fsmm_gym.evaluation.suite_run``)."""
    from fsmm_gym.evaluation.entries import load_entry
    from fsmm_gym.evaluation.runner import default_workers
    from fsmm_gym.evaluation.suite_board import REFERENCE_ENTRY
    from fsmm_gym.evaluation.suite_run import plan_tasks, run_suite
    from fsmm_gym.preflight import check_writable_dir

    if REFERENCE_ENTRY not in {e.name for e in entries}:
        print(f"fsmm leaderboard: adding {REFERENCE_ENTRY}, the reference of the normalized scores", file=sys.stderr)
        entries = [*entries, load_entry(REFERENCE_ENTRY)]
    plans = plan_tasks(entries, args.suite, env_ids)  # every task's suite and n/a entries, before any episode
    check_writable_dir(args.out)
    if args.videos:
        from fsmm_gym.evaluation.videos import check_video_output

        for env_id in env_ids:
            check_video_output(env_id)
    workers = args.workers if args.workers is not None else default_workers()
    with _backend_session(args.backend, args.address, workers):
        _, text = run_suite(plans, Path(args.out), workers, progress=not args.no_progress, plots_on=not args.no_plots,
                            videos_on=args.videos, backend=args.backend, address=args.address)
    print(text)
    return 0


def _backend_session(backend: str, address: str | None, workers: int) -> AbstractContextManager:
    if backend != "ray":
        return nullcontext()
    from fsmm_gym.evaluation.ray_backend import ray_session

    return ray_session(address, workers)
