"""Output files: identical after a resume, and no MuJoCo log file dropped in the working directory."""

from __future__ import annotations

import logging
from importlib import resources
from pathlib import Path

import mujoco

import fsmm_gym  # noqa: F401  (installs the MuJoCo warning handler)
from fsmm_gym.cli import main
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.report import episode_rows
from fsmm_gym.evaluation.runner import run_episode
from fsmm_gym.evaluation.suites import load_suite

ENTRY = "robust_force_fig4_7"


def test_episodes_csv_is_byte_identical_after_a_resume(tmp_path):
    suite = tmp_path / "two.yaml"
    suite.write_text("name: two\nenv_id: FSMMContact-v0\nparts:\n  randomized: {episodes: 2, seed: 100}\n")
    out = tmp_path / "lb"
    args = ["leaderboard", "--suite", str(suite), "--entries", ENTRY, "--out", str(out), "--workers", "1",
            "--no-progress", "--no-plots"]
    assert main(args) == 0
    fresh = (out / "episodes.csv").read_bytes()
    cached = sorted((out / "episodes").rglob("*.json"))
    cached[-1].unlink()  # as if the run had been killed before its last episode
    assert main(args) == 0  # first record from the cache, second recomputed
    assert (out / "episodes.csv").read_bytes() == fresh
    assert main(args) == 0  # every record from the cache
    assert (out / "episodes.csv").read_bytes() == fresh


def test_episode_columns_do_not_depend_on_the_key_order_of_a_record(tmp_path):
    suite = tmp_path / "one.yaml"
    suite.write_text("name: one\nenv_id: FSMMContact-v0\nparts:\n  randomized: {episodes: 1, seed: 100}\n")
    s = load_suite(suite)
    record, _ = run_episode(load_entry(ENTRY), "single", s.env_id, s.episodes[0])
    as_read_back = {**record, "metrics": dict(sorted(record["metrics"].items())),
                    "params": dict(reversed(record["params"].items()))}
    fresh_row, read_row = episode_rows([record, as_read_back])
    assert list(fresh_row.items()) == list(read_row.items())


def test_a_mujoco_warning_is_logged_and_writes_no_log_file(tmp_path, monkeypatch, caplog):
    monkeypatch.chdir(tmp_path)
    xml = resources.files("fsmm_gym").joinpath("assets", "fsmm_2dof.xml").read_text()
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[0] = float("nan")
    with caplog.at_level(logging.WARNING, logger="fsmm_gym.mujoco"):
        mujoco.mj_step(model, data)
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQPOS].number == 1  # MuJoCo did warn
    assert any("QPOS" in r.getMessage() for r in caplog.records if r.name == "fsmm_gym.mujoco")
    assert not Path("MUJOCO_LOG.TXT").exists()
