"""A leaderboard run's timing against its ideal (``fsmm_gym.evaluation.work``; issue 17's target)."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from fsmm_gym.evaluation.work import RunWork, process_start


def test_the_summary_sets_the_wall_time_against_the_physics_of_the_computed_episodes():
    work = RunWork(episodes_wall_s=30.0)
    work.add([{"control_ticks": 3000}, {"control_ticks": 1000}])
    text = work.summary(substeps=20, raw_step_times=[4e-6, 5e-6, 6e-6], workers=2, wall_s=45.0)
    # ideal = 4000 ticks x 20 physics steps x 5 us (the median) / 2 workers = 0.2 s
    assert "their ideal 0 s = 80,000 physics steps x 5.00 us" in text
    assert re.search(r"episodes 150\.00x ideal, whole run 225\.00x\.", text)
    assert RunWork().summary(20, [5e-6], 2, 12.4) == "Wall time of this run: 12 s (every episode read from the cache)."


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the process's start is read from /proc")
def test_a_run_timed_from_its_process_start_includes_what_ran_before_it():
    code = ("import time; t = time.perf_counter(); time.sleep(0.5)\n"
            "from fsmm_gym.evaluation.work import process_start\n"
            "print(t - process_start(), time.perf_counter() - process_start())")
    before_first_line, age = map(float, subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                                       check=True).stdout.split())
    assert before_first_line >= -0.02  # the interpreter started before the script's first line (10 ms ticks)
    assert age >= 0.5 - 0.02 and age < 60.0  # the sleep and the import are inside it
    assert process_start() <= __import__("time").perf_counter()


def test_the_second_ideal_is_timed_in_the_run_s_own_idle_workers(tmp_path, monkeypatch):
    """The compiled ``mj_step`` in ``workers`` processes at once is timed by the pool that ran the
    episodes, once they are done (no second pool to start), and reported beside the first ideal."""
    from concurrent.futures import ProcessPoolExecutor

    from fsmm_gym.evaluation import leaderboard
    from fsmm_gym.evaluation.entries import load_entry
    from fsmm_gym.evaluation.suites import load_suite
    from fsmm_gym.evaluation.work import parallel_compiled_mj_step_s

    suite_file = tmp_path / "two.yaml"
    suite_file.write_text("name: two\nenv_id: FSMMContact-v0\ndescription: two episodes\n"
                          "parts:\n  randomized: {episodes: 2, seed: 7}\n")
    pools = []

    def spy(xml, workers, pool=None):
        pools.append(pool)
        return parallel_compiled_mj_step_s(xml, workers, pool)

    monkeypatch.setattr(leaderboard, "parallel_compiled_mj_step_s", spy)
    monkeypatch.setattr(leaderboard, "PARALLEL_TIMING_MIN_STEPS", 0)  # a run of any length times it
    entries = [load_entry("robust_force_fig4_7"), load_entry("force_fig4_5")]  # two members: two pool jobs
    text = leaderboard.build_leaderboard(entries, load_suite(suite_file), tmp_path / "out", 2, progress=False,
                                         plots_on=False)
    assert len(pools) == 1 and isinstance(pools[0], ProcessPoolExecutor)
    assert re.search(r"With mj_step called from compiled code in 2 processes at once \([0-9.]+ us a step\)", text)
