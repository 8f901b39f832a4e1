"""The leaderboard job: suites, entries, determinism across workers, resume, outputs, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fsmm_gym.cli import main
from fsmm_gym.errors import ConfigFileError, ModelMismatchError, UnknownParameterError
from fsmm_gym.evaluation.entries import load_entry, load_sb3_model, shipped_entries
from fsmm_gym.evaluation.prediction import predicted_unstable_ranges
from fsmm_gym.evaluation.runner import evaluate
from fsmm_gym.evaluation.suites import load_suite

ENTRY = "robust_force_fig4_7"


@pytest.fixture(scope="module")
def tiny_suite(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("suite") / "tiny.yaml"
    path.write_text(
        "name: tiny\nenv_id: FSMMContact-v0\ndescription: two randomized episodes and a 2-point sweep\n"
        "parts:\n  randomized: {episodes: 2, seed: 7}\n"
        "  stiffness_sweep: {seed: 9, env_kwargs: {randomize: false}, sweep: {wall_stiffness: {start: 2.0e+3, stop: 5.0e+5, num: 2}}}\n")
    return path


def test_shipped_suites_have_fixed_seeds_and_the_documented_sizes():
    quick, standard, test, validation = (load_suite(n) for n in ("quick", "standard", "test", "validation"))
    assert len(standard.episodes) == 213 and len(quick.episodes) == 10
    sweep = [e.options["wall_stiffness"] for e in standard.episodes if e.part == "stiffness_sweep"]
    assert sweep[0] == pytest.approx(1e3) and sweep[-1] == pytest.approx(1e6) and len(sweep) == 13
    seeds = {name: {e.seed for e in s.episodes} for name, s in (("q", quick), ("s", standard), ("t", test))}
    seeds["v"] = {e.seed for e in validation.episodes}
    assert not seeds["t"] & (seeds["q"] | seeds["s"] | seeds["v"])  # the held-out suite shares no seed
    assert not seeds["v"] & seeds["s"]  # model selection never sees a leaderboard episode
    assert min(seeds["t"]) >= 100_000  # training seeds are below 100000


def test_results_do_not_depend_on_worker_count(tiny_suite, tmp_path):
    suite, entry = load_suite(tiny_suite), load_entry(ENTRY)
    one = evaluate([entry], suite, tmp_path / "w1", workers=1, progress=False)
    two = evaluate([entry], suite, tmp_path / "w2", workers=2, progress=False)
    assert one == two


def test_leaderboard_cli_writes_outputs_and_resumes(tiny_suite, tmp_path, capsys):
    out = tmp_path / "lb"
    args = ["leaderboard", "--suite", str(tiny_suite), "--entries", ENTRY, "force_fig4_5", "--out", str(out),
            "--workers", "1", "--no-progress"]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert "robust_force_fig4_7" in printed and "| # | entry |" in printed
    for name in ("leaderboard.md", "leaderboard.csv", "leaderboard.json", "episodes.csv",
                 "plots/stability_vs_stiffness.png", "plots/force_error_distributions.png",
                 "plots/traces_best_worst.png"):
        assert (out / name).stat().st_size > 0, name
    doc = json.loads((out / "leaderboard.json").read_text())
    assert {"suite", "entries", "packages", "git_commit", "config_hash", "rows"} <= set(doc)
    assert [r["entry"] for r in doc["rows"]][0] == ENTRY  # the robust law ranks first
    cached = sorted((out / "episodes").rglob("*.json"))
    assert len(cached) == 8
    stamps = [p.stat().st_mtime_ns for p in cached]
    assert main(args) == 0  # resumed: nothing recomputed
    assert [p.stat().st_mtime_ns for p in cached] == stamps
    assert not list(out.rglob("*.tmp"))  # atomic writes leave no temporaries


def test_predicted_ranges_come_from_the_analysis():
    sampled, one_dof = predicted_unstable_ranges(load_entry("robust_force_fig4_7"), "FSMMContact-v0")
    assert one_dof == [] and all(low > 1e6 for low, _ in sampled)  # only beyond the suites' walls
    sampled, one_dof = predicted_unstable_ranges(load_entry("force_fig4_5"), "FSMMContact-v0")
    (low, high), = one_dof
    assert 1e4 < low < 5e4 and high >= 1e6
    # the rig model puts the critical stiffness where the simulation does (17.9 kN/m, results/theory/)
    assert 1.5e4 < sampled[0][0] < 2.2e4 and sampled[0][1] < 2e5


def test_unknown_entry_and_suite_fail_with_clear_errors(tmp_path, capsys):
    with pytest.raises(UnknownParameterError, match="no_such_entry"):
        load_entry("no_such_entry")
    with pytest.raises(UnknownParameterError, match="no_such_suite"):
        load_suite("no_such_suite")
    assert main(["leaderboard", "--suite", "no_such_suite", "--out", str(tmp_path)]) == 2
    assert "no_such_suite" in capsys.readouterr().err
    assert set(shipped_entries()) >= {"force_fig4_5", "robust_force_fig4_7", "position_fig4_8",
                                       "robust_position_fig4_9", "accel_feedback_fig4_5"}


def test_malformed_entry_yaml_names_file_and_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nkind: baseline\nbaseline: robust_force_fig4_7\ncolour: red\n")
    with pytest.raises(ConfigFileError, match=r"bad\.yaml.*colour"):
        load_entry(bad)
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: [unclosed\n")
    with pytest.raises(ConfigFileError, match="broken.yaml"):
        load_entry(broken)
    bad_suite = tmp_path / "s.yaml"
    bad_suite.write_text("name: s\nenv_id: FSMMContact-v0\nparts:\n  a: {episodes: -3, seed: 1}\n")
    with pytest.raises(ConfigFileError, match=r"parts\.a\.episodes"):
        load_suite(bad_suite)


def test_bad_input_loses_nothing_already_written(tiny_suite, tmp_path):
    out = tmp_path / "keep"
    assert main(["leaderboard", "--suite", str(tiny_suite), "--entries", ENTRY, "--out", str(out),
                 "--workers", "1", "--no-progress", "--no-plots"]) == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    bad = tmp_path / "bad_entry.yaml"
    bad.write_text("name: x\nkind: sb3\nalgo: sac\nmodels: [does/not/exist.zip]\n")
    assert main(["leaderboard", "--suite", str(tiny_suite), "--entries", str(bad), "--out", str(out)]) == 2
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_model_file_that_is_not_a_model_is_refused(tmp_path):
    import gymnasium as gym

    junk = tmp_path / "model.zip"
    junk.write_bytes(b"not a zip")
    env = gym.make("FSMMContact-v0")
    with pytest.raises(ModelMismatchError, match="model.zip"):
        load_sb3_model("sac", junk, env)
