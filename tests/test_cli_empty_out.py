"""``--out ""`` (or a blank folder) is refused by argparse (exit 2, one message) on every command that
takes an output folder, instead of writing into the current directory (issue 16, item 16)."""

from __future__ import annotations

import pytest

from fsmm_gym.cli import main

COMMANDS = {
    "analyze": ["analyze", "--out", "{out}"],
    "leaderboard": ["leaderboard", "--suite", "quick", "--entries", "robust_force_fig4_7", "--out", "{out}"],
    "train --out": ["train", "--algo", "sac", "--timesteps", "10", "--out", "{out}"],
    "train --runs-dir": ["train", "--algo", "sac", "--timesteps", "10", "--runs-dir", "{out}"],
    "sweep": ["sweep", "--config", "configs/sweeps/none.yaml", "--out", "{out}"],
}


@pytest.mark.parametrize("out", ["", "  "], ids=["empty", "blank"])
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_an_empty_output_folder_is_refused_before_anything_is_written(command, out, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = [out if a == "{out}" else a for a in COMMANDS[command]]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    option = argv[argv.index(out) - 1]
    assert f"argument {option}: {out!r} names no folder" in err and "current directory" in err
    assert list(tmp_path.iterdir()) == []


def test_a_dot_still_means_the_current_directory(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["analyze", "--out", ".", "--k-min", "1", "--k-max", "10", "--no-figures"]) == 0
    assert "unstable wall-stiffness ranges" in capsys.readouterr().out
