"""Where outputs go: names cannot leave --out, training never writes into the package, and
unwritable paths give one line naming them."""

from __future__ import annotations

import errno
import os
import re
from pathlib import Path

import pytest

from fsmm_gym.cli import main
from fsmm_gym.errors import ConfigFileError, OutputWriteError, RunStateError
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.suites import load_suite
from fsmm_gym.io import atomic_path, atomic_write_text, remove_orphaned_temporaries

pytest.importorskip("stable_baselines3")

from fsmm_gym.agents import artifacts  # noqa: E402
from fsmm_gym.agents.train import train  # noqa: E402

ENTRY = "robust_force_fig4_7"
SUITE = "name: one\nenv_id: FSMMContact-v0\nparts:\n  randomized: {episodes: 1, seed: 100}\n"
PPO_TINY = "algo: ppo\npolicy_kwargs: {net_arch: [8]}\nhyperparams: {n_steps: 64, batch_size: 64, n_epochs: 1}\n"


@pytest.fixture
def suite_file(tmp_path) -> Path:
    path = tmp_path / "one.yaml"
    path.write_text(SUITE)
    return path


@pytest.mark.parametrize("name", ["../../x", "a/b", "..", ".hidden", "", "x y", 7])
def test_entry_and_suite_names_must_be_plain(tmp_path, name):
    entry = tmp_path / "entry.yaml"
    entry.write_text(f"name: {name!r}\nkind: baseline\nbaseline: {ENTRY}\n")
    with pytest.raises(ConfigFileError, match=r"entry\.yaml, field 'name'"):
        load_entry(entry)
    suite = tmp_path / "suite.yaml"
    suite.write_text(SUITE.replace("name: one", f"name: {name!r}"))
    with pytest.raises(ConfigFileError, match=r"suite\.yaml, field 'name'"):
        load_suite(suite)


def test_suite_part_names_must_be_plain(tmp_path):
    suite = tmp_path / "suite.yaml"
    suite.write_text(SUITE.replace("randomized:", "'../../p':"))
    with pytest.raises(ConfigFileError, match=r"suite\.yaml, field 'parts\.\.\./\.\./p'"):
        load_suite(suite)


def test_a_leaderboard_with_an_escaping_entry_name_writes_nothing(tmp_path, suite_file, capsys):
    entry = tmp_path / "entry.yaml"
    entry.write_text(f"name: ../../escaped\nkind: baseline\nbaseline: {ENTRY}\n")
    out = tmp_path / "a" / "b" / "out"
    assert main(["leaderboard", "--suite", str(suite_file), "--entries", str(entry), "--out", str(out),
                 "--workers", "1", "--no-progress", "--no-plots"]) == 2
    assert "entry.yaml" in capsys.readouterr().err
    assert not list(tmp_path.rglob("*.json"))


def test_training_without_out_writes_under_runs_in_the_working_directory(tmp_path, monkeypatch):
    cfg = tmp_path / "ppo.yaml"
    cfg.write_text(PPO_TINY)
    shipped = sorted(p for p in artifacts.shipped_models_dir().rglob("*") if p.is_file())
    stamps = [p.stat().st_mtime_ns for p in shipped]
    monkeypatch.chdir(tmp_path)
    result = train("ppo", "none", 64, 3, cfg, eval_freq=0, checkpoint_freq=0, progress=False)
    assert result.model_dir == Path("runs/models/ppo_none/seed3")
    assert (tmp_path / "runs/models/ppo_none/seed3/model.zip").exists()
    assert [p.stat().st_mtime_ns for p in shipped] == stamps


def test_a_shipped_model_is_overwritten_only_with_force(tmp_path, monkeypatch, capsys):
    cfg = tmp_path / "ppo.yaml"
    cfg.write_text(PPO_TINY)
    package_models = tmp_path / "package" / "models"
    monkeypatch.setattr(artifacts, "shipped_models_dir", lambda: package_models)
    model_dir = package_models / "ppo_none" / "seed3"
    model_dir.mkdir(parents=True)
    (model_dir / "model.zip").write_bytes(b"shipped")
    with pytest.raises(RunStateError, match=re.escape(str(model_dir)) + ".*--force"):
        train("ppo", "none", 64, 3, cfg, out=model_dir, runs_dir=tmp_path / "run", eval_freq=0, progress=False)
    args = ["train", "--algo", "ppo", "--base", "none", "--timesteps", "64", "--seed", "3", "--config", str(cfg),
            "--out", str(model_dir), "--runs-dir", str(tmp_path / "run"), "--eval-freq", "0", "--no-progress"]
    assert main(args) == 2
    assert "--force" in capsys.readouterr().err
    assert (model_dir / "model.zip").read_bytes() == b"shipped"
    assert main(args + ["--force"]) == 0
    assert (model_dir / "model.zip").read_bytes() != b"shipped"


def test_an_unwritable_output_folder_gives_one_line_naming_it(tmp_path, suite_file, capsys):
    """Found before any work: bad input, exit 2 (a write failing mid-run exits 1, next test)."""
    not_a_folder = tmp_path / "file"
    not_a_folder.write_text("x")
    assert main(["leaderboard", "--suite", str(suite_file), "--entries", ENTRY, "--out", str(not_a_folder),
                 "--workers", "1", "--no-progress", "--no-plots"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("fsmm leaderboard: error: ") and str(not_a_folder) in err[0]
    assert main(["train", "--algo", "ppo", "--base", "none", "--runs-dir", str(not_a_folder / "run"),
                 "--out", str(tmp_path / "m"), "--eval-freq", "0", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("fsmm train: error: ") and str(not_a_folder) in err[0]


def test_a_full_disk_leaves_the_previous_outputs_whole(tmp_path, suite_file, monkeypatch, capsys):
    out = tmp_path / "lb"
    args = ["leaderboard", "--suite", str(suite_file), "--entries", ENTRY, "--out", str(out), "--workers", "1",
            "--no-progress", "--no-plots"]
    assert main(args) == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    capsys.readouterr()

    def full(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device", src)

    monkeypatch.setattr("fsmm_gym.io.os.replace", full)
    assert main(args) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.fullmatch(r"fsmm leaderboard: error: cannot write .*lb/\S+: No space left on device",
                                          err[0]), err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # nothing half-written, no .tmp


def test_atomic_write_raises_output_write_error_naming_the_target(tmp_path):
    target = tmp_path / "file" / "x.json"
    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(OutputWriteError, match=re.escape(str(target))) as info:
        atomic_write_text(target, "{}")
    assert isinstance(info.value, OSError)


def test_a_killed_writers_temporary_file_is_removed_and_a_live_writers_kept(tmp_path, dead_pid):
    """What a writer SIGKILLed between creating and renaming its temporary leaves is cleaned up by the
    next run (``remove_orphaned_temporaries``); a file another process is writing now is left alone."""
    target = tmp_path / "deep" / "record.json"
    with atomic_path(target) as tmp:  # the name atomic_path gives, with this (live) process's pid
        tmp.write_text("being written")
        assert remove_orphaned_temporaries(tmp_path) == [] and tmp.exists()
        orphan = tmp.with_name(tmp.name.replace(f".pid{os.getpid()}.", f".pid{dead_pid}."))
        orphan.write_text("half a record")
        assert remove_orphaned_temporaries(tmp_path) == [orphan] and tmp.exists()
    assert target.read_text() == "being written" and sorted(p.name for p in tmp_path.rglob("*")) == ["deep",
                                                                                                 "record.json"]
