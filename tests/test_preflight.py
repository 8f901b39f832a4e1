"""A leaderboard run checks every input before its first episode; out-of-distribution walls work (issue 9, items 2, 9)."""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import pytest

from fsmm_gym.cli import main
from fsmm_gym.errors import ConfigFileError, RunInputError
from fsmm_gym.evaluation import leaderboard
from fsmm_gym.evaluation.aggregate import STIFFNESS_DECADES, stiffness_decades
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.preflight import check_run
from fsmm_gym.evaluation.suites import load_suite

ENTRY = "robust_force_fig4_7"
HEAD = "name: {name}\nenv_id: FSMMContact-v0\nparts:\n  randomized: {{episodes: 2, seed: 3}}\n"


def _suite(tmp_path: Path, name: str, parts: str) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(HEAD.format(name=name) + parts)
    return path


@pytest.fixture
def last_episode_bad(tmp_path) -> Path:
    """A suite whose last episode (a sweep point at 1e10 N/m, above the 1e9 domain) is invalid."""
    return _suite(tmp_path, "late_bad", "  sweep: {seed: 9, env_kwargs: {randomize: false}, "
                                        "sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+10, num: 3}}}\n")


def test_a_bad_option_in_the_last_episode_is_refused_before_anything_runs(last_episode_bad, tmp_path, monkeypatch):
    def must_not_run(*args, **kwargs):
        raise AssertionError("evaluate ran despite an invalid episode")

    monkeypatch.setattr(leaderboard, "evaluate", must_not_run)
    with pytest.raises(RunInputError, match=r"part 'sweep', episode 2 .*wall_stiffness") as exc:
        leaderboard.build_leaderboard([load_entry(ENTRY)], load_suite(last_episode_bad), tmp_path / "out", 1,
                                      progress=False, plots_on=False)
    assert "must lie in" in exc.value.reason
    assert not (tmp_path / "out").exists()


def test_cli_exits_2_at_once_with_two_workers_and_writes_nothing(last_episode_bad, tmp_path, capsys):
    out = tmp_path / "out"
    started = time.perf_counter()
    code = main(["leaderboard", "--suite", str(last_episode_bad), "--entries", ENTRY, "force_fig4_5",
                 "--out", str(out), "--workers", "2", "--no-progress"])
    assert code == 2 and time.perf_counter() - started < 20
    err = capsys.readouterr().err
    assert "episode 2" in err and "wall_stiffness" in err and "Traceback" not in err
    assert not out.exists() or not any(out.rglob("*"))


@pytest.mark.parametrize("where, kwargs, culprit", [
    ("part", "sensor_noise: 'False'", "sensor_noise"),
    ("part", "randomization: {base_mass: {low: -1.0}}", "base_mass"),
    ("part", "wall_stiffnes: 1.0e+4", "wall_stiffnes"),
    ("entry", "residual_scale: -3.0", "residual_scale"),
])
def test_bad_env_kwargs_of_any_part_or_entry_are_refused(tmp_path, where, kwargs, culprit):
    parts = f"  other: {{episodes: 1, seed: 50, env_kwargs: {{{kwargs}}}}}\n" if where == "part" else ""
    suite = load_suite(_suite(tmp_path, "kw", parts))
    entry_yaml = tmp_path / "e.yaml"
    entry_yaml.write_text(f"name: e\nkind: baseline\nbaseline: {ENTRY}\n"
                          + (f"env_kwargs: {{{kwargs}}}\n" if where == "entry" else ""))
    with pytest.raises(RunInputError, match=culprit) as exc:
        check_run([load_entry(entry_yaml)], suite)
    assert ("'other'" in str(exc.value)) == (where == "part") and "e.yaml" in str(exc.value)


def test_one_env_per_distinct_kwargs_combination(tmp_path):
    suite = load_suite(_suite(tmp_path, "combos", "  nominal: {episodes: 3, seed: 60, env_kwargs: {randomize: false}}\n"))
    assert check_run([load_entry(ENTRY), load_entry("force_fig4_5")], suite) == 4


@pytest.mark.parametrize("part, field", [
    ("{episodes: 1, seed: true}", "seed"),
    ("{episodes: 1, seed: -1}", "seed"),
    ("{episodes: 1, seed: 1.5}", "seed"),
    ("{episodes: true, seed: 1}", "episodes"),
    ("{episodes: 1, seed: 1, options: [1, 2]}", "options"),
    ("{episodes: 1, seed: 1, env_kwargs: x}", "env_kwargs"),
    ("{seed: 1, sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+4, num: 2.5}}}", "num"),
    ("{seed: 1, sweep: {wall_stiffness: {start: -1.0, stop: 1.0e+4, num: 2}}}", "start"),
    ("{seed: 1, sweep: {wall_stiffness: {start: 1.0e+3, stop: true, num: 2}}}", "stop"),
    ("{seed: 1, sweep: {wall_stiffness: 3}}", "sweep"),
])
def test_suite_fields_of_the_wrong_type_are_refused(tmp_path, part, field):
    path = tmp_path / "s.yaml"
    path.write_text(f"name: s\nenv_id: FSMMContact-v0\nparts:\n  a: {part}\n")
    with pytest.raises(ConfigFileError, match=rf"s\.yaml.*parts\.a.*{field}"):
        load_suite(path)


@pytest.mark.parametrize("fields, field", [
    ("kind: baseline\nbaseline: 3\n", "baseline"),
    ("kind: sb3\nalgo: sac\nmodels: [1]\n", "models"),
    ("kind: policy\npolicy: 3\n", "policy"),
    ("kind: baseline\nbaseline: force_fig4_5\nenv_kwargs: {1: 2}\n", "env_kwargs"),
])
def test_entry_fields_of_the_wrong_type_are_refused(tmp_path, fields, field):
    path = tmp_path / "e.yaml"
    path.write_text("name: e\n" + fields)
    with pytest.raises(ConfigFileError, match=rf"e\.yaml.*{field}"):
        load_entry(path)


def test_stiffness_decades_span_the_walls():
    assert stiffness_decades([2e3, 1e6, 999.9999999999998, 1e6 * (1 + 1e-12)]) == STIFFNESS_DECADES
    assert [d[0] for d in stiffness_decades([5e4, 3e6])] == ["1e3-1e4", "1e4-1e5", "1e5-1e6", "1e6-1e7"]
    assert stiffness_decades([500.0])[0] == ("1e2-1e3", 100.0, 1000.0)


def test_an_out_of_distribution_suite_runs_with_its_own_decades(tmp_path):
    """Walls up to 3e6 N/m: drawn (a randomization override) and pinned (a sweep)."""
    path = tmp_path / "ood.yaml"
    path.write_text("name: ood\nenv_id: FSMMContact-v0\nparts:\n"
                    "  randomized: {episodes: 2, seed: 3, env_kwargs: {randomization: {wall_stiffness: {high: 3.0e+6}}}}\n"
                    "  stiffness_sweep: {seed: 9, env_kwargs: {randomize: false}, "
                    "sweep: {wall_stiffness: {start: 3.0e+4, stop: 3.0e+6, num: 2}}}\n")
    out = tmp_path / "out"
    assert main(["leaderboard", "--suite", str(path), "--entries", ENTRY, "--out", str(out), "--workers", "1",
                 "--no-progress", "--no-plots"]) == 0
    walls = [float(r["param_wall_stiffness"]) for r in csv.DictReader((out / "episodes.csv").open())]
    assert max(walls) == pytest.approx(3e6) and sum(k > 1e6 for k in walls) == 2  # one drawn, one pinned
    row, = csv.DictReader((out / "leaderboard.csv").open())
    assert float(row["stable_1e6-1e7"]) == 1.0 and row["iqm_1e5-1e6"] == "nan"  # no wall there: an empty band
    doc = json.loads((out / "leaderboard.json").read_text())
    assert doc["summaries"][0]["by_decade"]["1e6-1e7"]["n_episodes"] == 2
    assert "IQM 1e6-1e7 N/m" in (out / "leaderboard.md").read_text()
