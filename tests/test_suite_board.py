"""The suite leaderboard of issue 18: per-task suites, `fsmm leaderboard --task`, the board across tasks."""

from __future__ import annotations

import json
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest

from fsmm_gym.cli import main
from fsmm_gym.config import config_path
from fsmm_gym.errors import ConfigFileError, InvalidParameterError, UnknownParameterError
from fsmm_gym.evaluation.entries import Entry, load_entry
from fsmm_gym.evaluation.metrics import EpisodeMetrics
from fsmm_gym.evaluation.report import summarize
from fsmm_gym.evaluation.suite_board import REFERENCE_ENTRY, TaskRun, suite_board
from fsmm_gym.evaluation.suite_run import not_applicable
from fsmm_gym.evaluation.suites import EpisodeSpec, Suite, load_suite, shipped_suites, task_ids, task_slug

TASK_SUITES = ("quick", "standard", "test", "validation", "stress")


# -- the suites ----------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", task_ids())
def test_every_task_has_its_suites_with_a_nominal_stiffness_sweep(env_id):
    assert set(shipped_suites(env_id)) >= set(TASK_SUITES)
    for name in TASK_SUITES:
        suite = load_suite(name, task=env_id)
        assert suite.env_id == env_id and suite.name == name
    sweep = [e for e in load_suite("standard", task=env_id).episodes if e.part == "stiffness_sweep"]
    walls = [e.options["wall_stiffness"] for e in sweep]
    assert len(walls) == 13 and walls[0] == pytest.approx(1e3) and walls[-1] == pytest.approx(1e6)
    assert np.allclose(np.diff(np.log10(walls)), 0.25) and all(e.env_kwargs == {"randomize": False} for e in sweep)


def test_seeds_of_every_shipped_suite_file_are_disjoint_from_every_other():
    files = sorted(config_path("suites").rglob("*.yaml"))
    assert len(files) >= 6 + 5 * (len(task_ids()) - 1)
    seeds = {f: {e.seed for e in load_suite(f).episodes} for f in files}
    for a, b in combinations(files, 2):
        assert not seeds[a] & seeds[b], (a.name, b.parent.name, b.name)
    for f in files:
        if f.stem == "test":  # held out: above every training seed (< 100000)
            assert min(seeds[f]) >= 100_000, f


def test_load_suite_takes_the_task_by_slug_id_or_prefix():
    by_slug = load_suite("standard", task="force_tracking")
    assert by_slug == load_suite("force_tracking/standard") == load_suite("standard", task="FSMMForceTracking-v0")
    assert by_slug.source == "configs/suites/force_tracking/standard.yaml"
    assert load_suite("quick", task="contact") == load_suite("quick")  # FSMMContact-v0 keeps configs/suites/*.yaml
    assert [task_slug(t) for t in task_ids()][:4] == ["contact", "force_tracking", "contact_acquisition", "base_shaker"]
    assert len({task_slug(t) for t in task_ids()}) == len(task_ids())
    with pytest.raises(UnknownParameterError, match="unknown task 'no_such_task'; known names: base_shaker"):
        load_suite("standard", task="no_such_task")
    with pytest.raises(UnknownParameterError, match="unknown suite of task force_tracking 'stress_confirm'"):
        load_suite("force_tracking/stress_confirm")
    with pytest.raises(ConfigFileError, match="env_id.*not the env of task force_tracking"):
        load_suite(config_path("suites", "quick.yaml"), task="force_tracking")


# -- the board, from synthetic records -----------------------------------------------------------
def _records(entry: str, members: int, errors: np.ndarray, stable: np.ndarray, walls: np.ndarray,
             keys: list[str]) -> list[dict]:
    zero = dict(diverged=False, force_error_rms_n=0.0, settled=True, settling_time_s=0.1, overshoot_pct=0.0,
                contact_losses=0, base_acc_rms_m_s2=0.0, peak_force_n=1.0, saturation_fraction=0.0,
                constraint_violation_s=0.0, oscillation_rms_n=0.0, oscillation_ratio=1.0, base_acc_growth_ratio=1.0)
    out = []
    for m in range(members):
        for err, ok, wall, key in zip(errors, stable, walls, keys):
            metrics = EpisodeMetrics(stable=bool(ok), force_error_rel=float(err) * (1 + 0.1 * m),
                                     instability_reasons=() if ok else ("force_oscillation",), **zero)
            out.append({"entry": entry, "member": f"seed{m}", "part": "randomized", "key": key,
                        "params": {"wall_stiffness": float(wall)}, "metrics": metrics.to_dict()})
    return out


def _task(slug: str, entries: dict[str, tuple[int, float, float]], seed: int, n: int = 40) -> TaskRun:
    """A task where each entry (members, error scale, stability rate) ran ``n`` episodes."""
    rng = np.random.default_rng(seed)
    walls, base = 10.0 ** rng.uniform(3, 6, n), rng.uniform(0.05, 0.3, n)
    episodes = tuple(EpisodeSpec("s", "randomized", i, i) for i in range(n))
    results, records = [], []
    for name, (members, scale, rate) in entries.items():
        recs = _records(name, members, base * scale, np.arange(n) < round(rate * n), walls, [e.key for e in episodes])
        results.append(summarize(Entry(name, "baseline", baseline=name), recs))
        records += recs
    return TaskRun(f"FSMM{slug}-v0", slug, Suite("s", f"FSMM{slug}-v0", "", episodes, ""), results, records, {}, 0.0)


def test_board_normalizes_by_the_reference_and_ranks_stability_first():
    runs = [_task("a", {REFERENCE_ENTRY: (1, 1.0, 1.0), "better": (3, 0.5, 1.0), "shaky": (1, 0.1, 0.9)}, 0),
            _task("b", {REFERENCE_ENTRY: (1, 1.0, 0.8), "better": (3, 0.25, 1.0), "shaky": (1, 0.1, 0.95)}, 1)]
    board = suite_board("s", runs, n_resamples=500)
    rows = {r.entry: r for r in board.rows}
    ref = rows[REFERENCE_ENTRY]
    assert ref.score == 1.0 and ref.score_ci == (1.0, 1.0)
    assert all(board.cells[REFERENCE_ENTRY, s].score == 1.0 for s in ("a", "b"))
    # better: members at 1.0, 1.1, 1.2 x its scale pooled; its score is the geometric mean of the two ratios
    ratios = [board.cells["better", s].score for s in ("a", "b")]
    assert rows["better"].score == pytest.approx(np.sqrt(ratios[0] * ratios[1]))
    assert rows["better"].score_ci[0] < rows["better"].score < rows["better"].score_ci[1]
    # stability first: the lowest rate over tasks, then the mean; the error only after
    assert [r.entry for r in board.rows] == ["better", "shaky", REFERENCE_ENTRY]
    assert (rows["shaky"].min_stability, rows[REFERENCE_ENTRY].min_stability) == (0.9, 0.8)
    assert board.cells["shaky", "a"].rank == 3 and board.cells["better", "b"].rank == 1  # each task's own order
    with pytest.raises(InvalidParameterError, match=REFERENCE_ENTRY):
        suite_board("s", [_task("a", {"better": (1, 0.5, 1.0)}, 0)])


def test_learned_entries_apply_where_their_spaces_match():
    sac, law = load_entry("residual_sac_robust_force"), load_entry(REFERENCE_ENTRY)
    assert not_applicable(sac, "FSMMContact-v0") is None and not_applicable(sac, "FSMMContactAcquisition-v0") is None
    reason = not_applicable(sac, "FSMMForceTracking-v0")
    assert "observation_space of shape (9,)" in reason and "(10,)" in reason
    assert not_applicable(law, "FSMMForceTracking-v0") is None


# -- the command ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def one_seed_sac(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("entry") / "sac_one_seed.yaml"
    path.write_text("name: sac_one_seed\nkind: sb3\nalgo: sac\nbaseline: robust_force_fig4_7\n"
                    "models: [models/sac_robust_force/seed0/model.zip]\nenv_kwargs: {residual_scale: 20.0}\n")
    return path


def test_task_run_writes_the_board_marks_na_and_resumes(one_seed_sac, tmp_path, capsys):
    out = tmp_path / "suite"
    args = ["leaderboard", "--task", "contact", "force_tracking", "--suite", "quick", "--entries", REFERENCE_ENTRY,
            "force_fig4_5", str(one_seed_sac), "--out", str(out), "--workers", "1", "--no-progress"]
    assert main(args) == 0
    assert "| # | entry | tasks |" in capsys.readouterr().out
    for name in ("suite.md", "suite.csv", "suite.json", "suite_heatmap.png", "contact/leaderboard.md",
                 "force_tracking/leaderboard.json", "force_tracking/plots/stability_vs_stiffness.png"):
        assert (out / name).stat().st_size > 0, name
    doc = json.loads((out / "suite.json").read_text())
    rows = {r["entry"]: r for r in doc["rows"]}
    assert doc["ranked_on"] == ["force_tracking"]  # the gated one of the two
    assert rows[REFERENCE_ENTRY]["score"] == 1.0 and rows[REFERENCE_ENTRY]["tasks"] == ["force_tracking"]
    assert rows["sac_one_seed"]["tasks"] == [] and rows["sac_one_seed"]["score"] is None  # ran on no ranked task
    assert doc["rows"][-1]["entry"] == "sac_one_seed"
    keys = [(-len(r["tasks"]), -r["min_stability"], -r["mean_stability"], r["score"], r["entry"])
            for r in doc["rows"][:-1]]
    assert keys == sorted(keys)
    assert "observation_space of shape (9,)" in doc["tasks"][1]["not_applicable"]["sac_one_seed"]
    text = (out / "suite.md").read_text()
    assert "| force_tracking | sac_one_seed | models/sac_robust_force/seed0/model.zip: model observation_space" in text
    assert "| n/a |" in text
    csv_row = next(line for line in (out / "suite.csv").read_text().splitlines() if ",sac_one_seed," in line)
    assert csv_row.endswith("n/a,n/a,n/a,n/a")
    cached = sorted(out.glob("*/episodes/**/*.json"))
    assert len(cached) == 3 * 10 + 2 * 10
    stamps = [p.stat().st_mtime_ns for p in cached]
    assert main([*args, "--no-plots"]) == 0  # resumed: nothing recomputed
    assert [p.stat().st_mtime_ns for p in cached] == stamps
    assert "every episode read from the cache" in (out / "force_tracking" / "leaderboard.md").read_text()
    assert json.loads((out / "suite.json").read_text())["rows"] == doc["rows"]


@pytest.mark.parametrize("task", [["no_such_task"], ["all", "contact"]])
def test_bad_task_exits_2_with_one_line(task, tmp_path, capsys):
    assert main(["leaderboard", "--task", *task, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("fsmm leaderboard: error:") and "task" in err
    assert not (tmp_path / "x").exists()


def test_the_board_ranks_on_the_gated_tasks_only_and_shows_the_others():
    gated = _task("a", {REFERENCE_ENTRY: (1, 1.0, 1.0), "better": (1, 0.5, 1.0)}, 0)
    other = _task("b", {REFERENCE_ENTRY: (1, 1.0, 1.0), "better": (1, 0.5, 0.5)}, 1)  # unstable off the gate
    board = suite_board("s", [gated, other], n_resamples=200, gated=(gated.env_id,))
    rows = {r.entry: r for r in board.rows}
    assert board.ranked_on == ("a",) and rows["better"].tasks == ("a",)
    assert rows["better"].min_stability == 1.0 and [r.entry for r in board.rows][0] == "better"
    assert board.cells["better", "b"].stability_rate == 0.5  # shown
    alone = suite_board("s", [gated], n_resamples=200, gated=(gated.env_id,))
    assert rows["better"].score == {r.entry: r for r in alone.rows}["better"].score
    # a run without gated tasks ranks on all of them
    assert suite_board("s", [gated, other], n_resamples=200, gated=()).ranked_on == ("a", "b")
    # an entry that ran fewer of the ranked tasks ranks after those that ran more, however stable
    partial = _task("b", {REFERENCE_ENTRY: (1, 1.0, 0.5), "only_a": (1, 0.1, 1.0)}, 2)
    full = _task("a", {REFERENCE_ENTRY: (1, 1.0, 1.0), "only_a": (1, 0.1, 1.0)}, 3)
    board = suite_board("s", [full, _task("b", {REFERENCE_ENTRY: (1, 1.0, 0.5)}, 2)], n_resamples=200,
                        gated=(full.env_id, partial.env_id))
    assert [r.entry for r in board.rows] == [REFERENCE_ENTRY, "only_a"]


def test_the_gated_tasks_are_those_the_committed_gate_admits():
    from fsmm_gym.evaluation.suites import GATED_TASKS

    rows = json.loads((Path(__file__).resolve().parents[1] / "results" / "gap" / "gap.json").read_text())["rows"]
    assert tuple(r["env_id"] for r in rows if r["verdict"] == "admit") == GATED_TASKS


def test_a_model_whose_spaces_fit_but_whose_extra_observations_mean_other_things_is_na():
    # trained on FSMMForceTracking-v0 (10th entry: the target preview); FSMMSurfaceFollow-v0's 10th is the
    # set-point offset: the spaces fit, the entry does not apply
    entry = load_entry("residual_ppo_integral_force_tracking")
    why = not_applicable(entry.for_task("FSMMSurfaceFollow-v0"), "FSMMSurfaceFollow-v0")
    assert why is not None and "['target_preview']" in why and "['setpoint_offset']" in why
    assert not_applicable(entry.for_task("FSMMForceTracking-v0"), "FSMMForceTracking-v0") is None
    layered = load_entry("residual_ppo_integral_layered_wall")  # no extra entries: a transfer to the step task
    assert not_applicable(layered.for_task("FSMMContact-v0"), "FSMMContact-v0") is None
