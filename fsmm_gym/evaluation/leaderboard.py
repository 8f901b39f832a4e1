"""The leaderboard job: evaluate entries on a suite, aggregate, write files and figures."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fsmm_gym.envs.base import env_class
from fsmm_gym.evaluation import plots
from fsmm_gym.evaluation.aggregate import stiffness_decades
from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.preflight import check_run
from fsmm_gym.evaluation.prediction import predicted_unstable_ranges
from fsmm_gym.evaluation.report import EntryResult, markdown, ranked, summarize, write_reports
from fsmm_gym.evaluation.runner import evaluate, run_episode
from fsmm_gym.evaluation.suites import Suite
from fsmm_gym.evaluation.videos import write_entry_videos
from fsmm_gym.evaluation.work import PARALLEL_TIMING_MIN_STEPS, RunWork, parallel_compiled_mj_step_s, raw_mj_step_times
from fsmm_gym.io import remove_orphaned_temporaries


def _example_episode(results: list[EntryResult], suite: Suite):
    """The sweep episode where the worst entry is least stable, else the suite's first episode."""
    worst = ranked(results)[-1]
    unstable = [k for k, ok in worst.sweep if not ok]
    for ep in suite.episodes:
        if unstable and ep.part == "stiffness_sweep" and ep.options.get("wall_stiffness") == unstable[0]:
            return ep
    return suite.episodes[0]


@dataclass(frozen=True)
class Leaderboard:
    """What a leaderboard run wrote: its Markdown table, each entry's result and every episode record."""

    text: str
    results: list[EntryResult]
    records: list[dict[str, Any]]


def build_leaderboard(entries: list[Entry], suite: Suite, out: Path, workers: int, progress: bool = True,
                      plots_on: bool = True, started: float | None = None, videos_on: bool = False,
                      backend: str = "process", address: str | None = None) -> str:
    """``run_leaderboard``'s Markdown table."""
    return run_leaderboard(entries, suite, out, workers, progress, plots_on, started, videos_on, backend, address).text


def run_leaderboard(entries: list[Entry], suite: Suite, out: Path, workers: int, progress: bool = True,
                    plots_on: bool = True, started: float | None = None, videos_on: bool = False,
                    backend: str = "process", address: str | None = None) -> Leaderboard:
    """Check every input (``fsmm_gym.evaluation.preflight``), run and write everything; return what it wrote.

    The wall-stiffness decades of the tables span every wall of the suite's episodes (of all
    entries), so every entry has the same columns. With ``videos_on``, also write each entry's
    best and worst episode as a video under ``out/videos/`` (``fsmm_gym.evaluation.videos``).
    ``backend``, ``address``: how the episodes run (see ``fsmm_gym.evaluation.runner.evaluate``).

    Raises:
        RunInputError: An env kwarg or episode option is invalid; nothing has run or been written.
    """
    started = time.perf_counter() if started is None else started
    check_run(entries, suite)
    remove_orphaned_temporaries(out)  # a killed run's half-written files: the resumed run rewrites them
    work = RunWork()
    env = env_class(suite.env_id)(randomize=False)  # its MjModel, for the raw mj_step timings
    raw_times = raw_mj_step_times(env.unwrapped.model)
    substeps, xml = env.unwrapped.substeps, env.unwrapped.physics.model_xml()
    parallel: list[float] = []

    def time_in_workers(pool) -> None:  # the second ideal, in the run's own idle workers: for runs of real length
        if work.control_ticks * substeps >= PARALLEL_TIMING_MIN_STEPS:
            parallel.append(parallel_compiled_mj_step_s(xml, workers, pool))

    records = evaluate(entries, suite, out, workers, progress, backend, address, work, after_jobs=time_in_workers)
    raw_times += raw_mj_step_times(env.unwrapped.model)
    parallel_raw = parallel[0] if parallel else None
    env.close()
    decades = stiffness_decades(float(r["params"]["wall_stiffness"]) for r in records)
    by_entry = {e.name: [r for r in records if r["entry"] == e.name] for e in entries}
    # the bootstrap intervals take most of this; NumPy's partition releases the GIL, so threads share it out
    with ThreadPoolExecutor(max(workers, 1)) as threads:
        results = list(threads.map(lambda e: summarize(e, by_entry[e.name], predicted_unstable_ranges(e, suite.env_id),
                                                       decades), entries))
    if plots_on:
        _write_plots(results, by_entry, suite, out)
    if videos_on:
        for entry in entries:
            write_entry_videos(entry, by_entry[entry.name], suite, out / "videos")
    timing = work.summary(substeps, raw_times, workers, time.perf_counter() - started, parallel_raw)
    write_reports(results, records, suite, out, timing)
    return Leaderboard(markdown(results, suite, timing), results, records)


def _write_plots(results: list[EntryResult], by_entry: dict[str, list[dict]], suite: Suite, out: Path) -> None:
    folder = out / "plots"
    plots.stability_vs_stiffness(results, by_entry, folder / "stability_vs_stiffness.png")
    plots.force_error_distributions(results, by_entry, folder / "force_error_distributions.png")
    order = ranked(results)
    episode = _example_episode(results, suite)
    traces = {}
    for r in (order[0], order[-1]) if len(order) > 1 else (order[0],):
        _, trace = run_episode(r.entry, r.entry.members[0], suite.env_id, episode)
        traces[f"{r.entry.name} ({'best' if r is order[0] else 'worst'})"] = trace
    k = episode.options.get("wall_stiffness")
    where = f"wall {k:.3g} N/m" if k else f"episode {episode.key}"
    plots.example_traces(traces, f"Best and worst entries, {suite.name} suite, {where}",
                         folder / "traces_best_worst.png")
