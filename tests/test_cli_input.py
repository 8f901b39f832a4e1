"""Command-line mistakes end with one error line and exit code 2, before any work is done."""

from __future__ import annotations

import pytest

from fsmm_gym.cli import main


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def test_mistyped_env_id_names_it_and_the_known_ones(capsys):
    assert main(["demo", "--env", "FSMMContact-v1"]) == 2
    err = _one_line(capsys)
    assert "'FSMMContact-v1'" in err and "FSMMContact-v0" in err and "FSMMContact1D-v0" in err


def test_demo_on_the_1d_env_uses_its_own_default_baseline(capsys):
    assert main(["demo", "--env", "FSMMContact1D-v0"]) == 0
    out = capsys.readouterr().out
    assert "FSMMContact1D-v0 with robust_force_1d" in out and "stable: True" in out


@pytest.mark.parametrize("argv", [
    ["analyze", "--out", "{bad}"],
    ["leaderboard", "--suite", "quick", "--entries", "robust_force_fig4_7", "--out", "{bad}", "--no-progress"],
    ["train", "--algo", "sac", "--timesteps", "10", "--out", "{bad}"],
    ["train", "--algo", "sac", "--timesteps", "10", "--runs-dir", "{bad}"],
])
def test_unwritable_output_folder_is_refused_up_front(argv, tmp_path, capsys):
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    bad = a_file / "out"  # below a regular file: no one, root included, can create it
    argv = [str(bad) if a == "{bad}" else a for a in argv]
    assert main(argv) == 2
    err = _one_line(capsys)
    option = argv[argv.index(str(bad)) - 1]
    assert f"{option} '{bad}' is not a writable folder" in err
    assert not list(tmp_path.rglob("episodes"))


def test_output_check_creates_nothing(tmp_path, capsys):
    out, runs = tmp_path / "new" / "model", tmp_path / "new" / "runs"
    argv = ["train", "--algo", "sac", "--config", str(tmp_path / "missing.yaml"), "--out", str(out), "--runs-dir", str(runs)]
    assert main(argv) == 2
    assert "missing.yaml" in _one_line(capsys)
    assert not (tmp_path / "new").exists()
