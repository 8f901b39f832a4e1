"""The adaptation-gap gate (issue 18, docs/gap.md): selections, the paired bootstrap, the grid config, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fsmm_gym.cli import main
from fsmm_gym.config import config_path
from fsmm_gym.errors import ConfigFileError
from fsmm_gym.evaluation.aggregate import iqm
from fsmm_gym.evaluation.gap_config import check_stability, load_gap_config
from fsmm_gym.evaluation.gap_run import Arm, Job, episode_parameters, episode_specs, pinning_options, run_jobs
from fsmm_gym.evaluation.gap_stats import ArmScore, gate_verdict, paired_gap, select_fixed, select_oracle

PI_ENTRY = Path(__file__).resolve().parents[1] / "configs" / "gap" / "pi_soft_setpoint.yaml"
TINY = f"""name: tiny
base: robust_force_fig4_7
grid: {{k_d: [10.0, 1974.0], bandwidth_scale: [1.0], q_corner_scale: [1.0]}}
stability_check: {{env_id: FSMMContact-v0, walls_n_per_m: [1.0e+3, 1.0e+6]}}
protocol: {{train_episodes: 3, eval_episodes: 3, train_seed: 300000, eval_seed: 400000, twin_seed: 500000}}
gate: {{rel_gap_ci_low_min: 0.25, near_perfect_iqm: 0.05, solved_iqm: 0.05, oracle_stability_min: 0.9}}
reference_entries: [robust_force_soft_setpoint, {PI_ENTRY}]
"""


def _records(errors, stable) -> list[dict]:
    return [{"force_error_rel": float(e), "stable": bool(s), "params": {"wall_stiffness": 1e4}}
            for e, s in zip(errors, stable)]


def _dominates(oracle: list[dict], other: list[dict]) -> bool:
    """The leaderboard rule: a higher stability rate, or the same rate and an IQM no larger."""
    so, sc = np.mean([r["stable"] for r in oracle]), np.mean([r["stable"] for r in other])
    eo, ec = iqm(np.array([r["force_error_rel"] for r in oracle])), iqm(np.array([r["force_error_rel"] for r in other]))
    return so > sc or (so == sc and eo <= ec + 1e-15)


@pytest.mark.parametrize("seed", range(20))
def test_the_oracle_chosen_on_the_same_episodes_is_never_worse_than_any_fixed_candidate(seed):
    rng = np.random.default_rng(seed)
    n_cand, n_ep = int(rng.integers(2, 6)), int(rng.integers(3, 30))
    records = {f"c{c}": _records(rng.uniform(0, 1, n_ep) ** 2, rng.uniform(size=n_ep) > 0.3) for c in range(n_cand)}
    picks = select_oracle(records)
    oracle = [records[p][i] for i, p in enumerate(picks)]
    assert all(_dominates(oracle, recs) for recs in records.values())
    assert _dominates(oracle, records[select_fixed(records)])


def test_same_noise_twins_reproduce_the_episode_and_the_oracle_beats_the_fixed_law(tmp_path):
    env_id = "FSMMContact-v0"
    episodes = episode_specs("eval", 400000, 3)
    twins = episode_specs("twin", 400000, 3, pinning_options(env_id, episode_parameters(env_id, episodes)))
    arms = [Arm("soft", law={"m_d": 50.0, "b_d": 439.8, "k_d": 10.0, "task_dim": 2}),
            Arm("stiff", law={"m_d": 50.0, "b_d": 439.8, "k_d": 1974.0, "task_dim": 2})]
    jobs = [Job(env_id, a, s) for a in arms for s in (episodes, twins)]
    real_soft, twin_soft, real_stiff, twin_stiff = run_jobs(jobs, tmp_path, workers=1, progress=False)
    for real, twin in ((real_soft, twin_soft), (real_stiff, twin_stiff)):  # pinning every parameter, same seed
        assert [r["force_error_rel"] for r in real] == [r["force_error_rel"] for r in twin]
        assert [r["params"] for r in real] == [r["params"] for r in twin]
    real = {"soft": real_soft, "stiff": real_stiff}
    picks = select_oracle({"soft": twin_soft, "stiff": twin_stiff})
    oracle = [real[p][i] for i, p in enumerate(picks)]
    assert _dominates(oracle, real[select_fixed({"soft": twin_soft, "stiff": twin_stiff})])
    assert len(list((tmp_path / "episodes" / env_id).glob("*.json"))) == 4


def test_the_paired_gap_of_synthetic_numbers():
    rng = np.random.default_rng(1)
    fixed = rng.uniform(0.1, 0.5, 60)
    labels = ["a"] * 30 + ["b"] * 30
    half = paired_gap(fixed, fixed / 2, [True] * 60, [True] * 60, labels)  # every resample halves the IQM
    assert half.rel_gap == pytest.approx(0.5) and half.rel_gap_ci == pytest.approx((0.5, 0.5))
    assert half.gap == pytest.approx(iqm(fixed) / 2) and half.gap_ci[0] < half.gap < half.gap_ci[1]
    same = paired_gap(fixed, fixed, [False] * 60, [True] * 60)
    assert same.gap == 0 and same.gap_ci == (0.0, 0.0) and same.stability_gap == 1.0
    noisy = paired_gap(fixed, fixed - 0.05 + rng.normal(0, 0.02, 60), [True] * 60, [True] * 60, labels)
    assert noisy.gap_ci[0] < noisy.gap < noisy.gap_ci[1] and 0.02 < noisy.gap_ci[0] and noisy.gap_ci[1] < 0.08
    unpaired = paired_gap(fixed, rng.permutation(fixed - 0.05), [True] * 60, [True] * 60, labels)
    assert (unpaired.gap_ci[1] - unpaired.gap_ci[0]) > (noisy.gap_ci[1] - noisy.gap_ci[0])  # pairing narrows it
    assert paired_gap(fixed, fixed / 2, [True] * 60, [True] * 60, labels, seed=0) == half  # fixed seed


def test_the_gate_admits_only_a_paying_unsolved_task():
    from fsmm_gym.evaluation.gap_config import Gate

    gate = Gate(0.25, 0.05, 0.05, 0.9)
    fixed = ArmScore("f", 60, 60, 1.0, (0.94, 1.0), 0.2, (0.18, 0.22))
    oracle = ArmScore("oracle", 60, 60, 1.0, (0.94, 1.0), 0.1, (0.09, 0.11))
    gap = paired_gap(np.full(8, 0.2), np.full(8, 0.1), [True] * 8, [True] * 8)
    solver = ArmScore("pi", 60, 60, 1.0, (0.94, 1.0), 0.01, (0.009, 0.011))
    unstable = ArmScore("pi", 60, 59, 59 / 60, (0.9, 1.0), 0.01, (0.009, 0.011))
    assert gate_verdict(fixed, oracle, gap, [unstable], gate)[0] == "admit"
    verdict, reasons = gate_verdict(fixed, oracle, gap, [solver], gate)
    assert verdict == "redesign" and "solved by pi" in reasons[0]
    failing = ArmScore("oracle", 60, 20, 1 / 3, (0.2, 0.5), 0.1, (0.09, 0.11))
    verdict, reasons = gate_verdict(fixed, failing, gap, [unstable], gate)
    assert verdict == "redesign" and "even the oracle is stable on only 0.33" in reasons[0]
    perfect = ArmScore("f", 60, 60, 1.0, (0.94, 1.0), 0.01, (0.009, 0.011))
    none = paired_gap(np.full(8, 0.01), np.full(8, 0.01), [True] * 8, [True] * 8)
    assert gate_verdict(perfect, perfect, none, [], gate)[0] == "drop"


def test_the_shipped_grid_is_valid_and_predicted_stable():
    config = load_gap_config("grid")
    assert 12 <= len(config.candidates) <= 24 and {"robust_force_fig4_7", "robust_force_soft_setpoint"} <= {
        c.name for c in config.candidates}
    assert set(check_stability(config)) == {c.name for c in config.candidates}


def test_the_gates_record_names_a_shipped_reference_config_the_same_in_every_checkout(tmp_path):
    """The grid's reference file beside it is loaded from this checkout's absolute path and recorded by its path under
    configs/ (results/gap/gap.json is committed); a file outside the shipped configs is recorded as loaded."""
    config = load_gap_config("grid")
    shipped = str(config_path("gap", "pi_soft_setpoint.yaml").resolve())
    assert shipped in config.reference_entries
    assert config.to_dict()["reference_entries"] == ["robust_force_soft_setpoint", "configs/gap/pi_soft_setpoint.yaml"]
    (tmp_path / "pi_soft_setpoint.yaml").write_text(config_path("gap", "pi_soft_setpoint.yaml").read_text())
    (tmp_path / "grid.yaml").write_text(config_path("gap", "grid.yaml").read_text())
    elsewhere = load_gap_config(tmp_path / "grid.yaml")
    assert elsewhere.to_dict()["reference_entries"][1] == str((tmp_path / "pi_soft_setpoint.yaml").resolve())


@pytest.mark.parametrize("edit, field, message", [
    (("grid: {", "grid: {extra: [1.0], "), "grid.extra", "unknown key"),
    (("base: robust_force_fig4_7", "base: force_fig4_5"), "base", "law family"),
    (("base: robust_force_fig4_7", "base: no_such_law"), "base", "no_such_law"),
    (("k_d: [10.0, 1974.0]", "k_d: []"), "grid.k_d", "non-empty list"),
    (("k_d: [10.0, 1974.0]", "k_d: [10.0, -1.0]"), "grid.k_d", "> 0"),
    (("k_d: [10.0, 1974.0]", "k_d: [10.0, 10.0]"), "grid.k_d", "repeat"),
    (("stability_check", "include: [robust_force_soft_setpoint]\nstability_check"), "include", "repeats"),
    (("twin_seed: 500000", "twin_seed: 400001"), "protocol", "overlap"),
    (("train_episodes: 3", "train_episodes: 0"), "protocol.train_episodes", "integer >= 1"),
    (("solved_iqm: 0.05", "solved: 0.05"), "gate.solved", "unknown key"),
    (("oracle_stability_min: 0.9", "oracle_stability_min: 1.5"), "gate.oracle_stability_min", "at most 1"),
    ((", oracle_stability_min: 0.9", ""), "gate.oracle_stability_min", "required"),
    (("[1.0e+3, 1.0e+6]", "[1.0e+6, 1.0e+3]"), "stability_check.walls_n_per_m", "below"),
    (("[robust_force_soft_setpoint,", "[no_such_entry,"), "reference_entries", "no_such_entry"),
    (("[robust_force_soft_setpoint,", "[robust_force_soft_setpoint, robust_force_soft_setpoint,"),
     "reference_entries", "taken"),
])
def test_a_bad_grid_config_is_a_named_error(tmp_path, edit, field, message):
    path = tmp_path / "grid.yaml"
    path.write_text(TINY.replace(*edit))
    with pytest.raises(ConfigFileError, match=message) as exc:
        load_gap_config(path)
    assert exc.value.path == str(path) and exc.value.field == field


def test_a_candidate_outside_the_stable_region_is_refused(tmp_path):
    path = tmp_path / "grid.yaml"  # s = 3, c = 2: predicted unstable from about 9.5e5 N/m
    path.write_text(TINY.replace("bandwidth_scale: [1.0], q_corner_scale: [1.0]",
                                 "bandwidth_scale: [3.0], q_corner_scale: [2.0]"))
    with pytest.raises(ConfigFileError, match="predicted unstable") as exc:
        check_stability(load_gap_config(path))
    assert exc.value.field == "grid"


def test_a_tiny_run_writes_the_files_and_resumes(tmp_path, capsys):
    (tmp_path / "grid.yaml").write_text(TINY)
    out = tmp_path / "gap"
    argv = ["gap", "--config", str(tmp_path / "grid.yaml"), "--tasks", "FSMMContact-v0", "--out", str(out),
            "--workers", "1", "--no-progress"]
    assert main(argv) == 0
    assert {p.name for p in out.iterdir()} == {"gap.md", "gap.json", "gap.csv", "gap.png", "episodes"}
    doc = json.loads((out / "gap.json").read_text())
    (row,) = doc["rows"]
    assert row["env_id"] == "FSMMContact-v0" and row["fixed"]["n_episodes"] == 3 and row["verdict"] in (
        "admit", "redesign", "drop")
    assert [r["name"] for r in row["references"]] == ["robust_force_soft_setpoint", "pi_soft_setpoint"]
    assert "| FSMMContact-v0 |" in capsys.readouterr().out
    cached = sorted(p.stat().st_mtime_ns for p in (out / "episodes").rglob("*.json"))
    assert main(argv) == 0  # everything read back from the job cache
    assert sorted(p.stat().st_mtime_ns for p in (out / "episodes").rglob("*.json")) == cached


@pytest.mark.parametrize("extra, message", [
    (["--tasks", "FSMMNoSuchTask-v0"], "FSMMNoSuchTask-v0"),
    (["--episodes", "0"], "--episodes"),
    (["--train-episodes", "many"], "--train-episodes"),
    (["--config", "no_such_grid"], "no_such_grid"),
    (["--tasks", "FSMMContact-v0", "FSMMContact-v0"], "twice"),
    (["--tasks", "FSMMContactResidual-v0"], "unknown task"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, extra, message):
    assert main(["gap", "--out", str(tmp_path / "gap"), "--no-progress", *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "gap").exists()


def test_the_pi_residual_takes_batches_and_resets_rows():
    import gymnasium as gym

    from fsmm_gym.evaluation.pi_residual import make

    env = gym.make("FSMMContact-v0", controller="robust_force_soft_setpoint")
    policy = make(env, kp=0.1, ki=0.5)
    obs = np.zeros((2, 9), np.float32)
    obs[:, 8] = 20.0 / 50.0  # target 20 N, no contact: push harder (+X)
    first, _ = policy.predict(obs, episode_start=np.ones(2, bool))
    later, _ = policy.predict(obs, episode_start=np.array([True, False]))
    assert first.shape == (2, 2) and 0 < first[0, 0] == later[0, 0] < later[1, 0] and not first[:, 1].any()
    single, _ = policy.predict(obs[0], episode_start=np.array([True]))
    assert single.shape == (2,)
