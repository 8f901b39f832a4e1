"""rl-zoo3 headless: ``fsmm_gym.agents.record_video`` writes an mp4, ``rl_zoo3.enjoy --no-render`` runs.

The mp4 is rendered offscreen (``fsmm_gym`` sets ``MUJOCO_GL=egl`` unless it is set).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fsmm_gym.config import config_path

pytest.importorskip("rl_zoo3")
pytest.importorskip("moviepy")

ENV_ID = "FSMMContact-v0"


@pytest.fixture(scope="module")
def zoo_logs(tmp_path_factory) -> Path:
    """A tiny SAC run trained by rl-zoo3 with the shipped conf file (its log folder)."""
    root = tmp_path_factory.mktemp("zoo")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", ENV_ID, "--gym-packages", "fsmm_gym",
           "--conf-file", str(config_path("agents", "rl_zoo3_sac.yaml")), "-n", "100", "-f", str(root / "logs"),
           "--eval-freq", "-1", "--num-threads", "1", "--seed", "0"]
    done = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    return root / "logs"


def test_record_video_writes_an_mp4_headless(zoo_logs, tmp_path, monkeypatch):
    from fsmm_gym.agents.record_video import main

    monkeypatch.setattr(sys, "argv", list(sys.argv))  # main() sets it for rl-zoo3's script
    videos = tmp_path / "videos"
    main(["--algo", "sac", "--env", ENV_ID, "-f", str(zoo_logs), "--exp-id", "1", "-n", "15", "--no-render",
          "-o", str(videos), "--gym-packages", "fsmm_gym"])
    mp4s = list(videos.glob("*.mp4"))
    assert len(mp4s) == 1 and mp4s[0].stat().st_size > 1000, mp4s


def test_gym_packages_are_imported_and_removed_from_the_arguments():
    from fsmm_gym.agents.record_video import import_gym_packages

    sys.modules.pop("colorsys", None)
    rest = import_gym_packages(["--env", ENV_ID, "--gym-packages", "colorsys", "-n", "5"])
    assert rest == ["--env", ENV_ID, "-n", "5"] and "colorsys" in sys.modules
    with pytest.raises(ModuleNotFoundError):
        import_gym_packages(["--gym-packages", "no_such_env_package"])


def test_plain_rl_zoo3_record_video_does_not_know_the_env(zoo_logs, tmp_path):
    """Why the module exists: rl-zoo3's own script has no --gym-packages (if this fails, it has gained one)."""
    cmd = [sys.executable, "-m", "rl_zoo3.record_video", "--algo", "sac", "--env", ENV_ID, "-f", str(zoo_logs),
           "--exp-id", "1", "-n", "5", "--no-render", "-o", str(tmp_path / "videos")]
    done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode != 0 and f"KeyError: '{ENV_ID}'" in done.stderr


def test_enjoy_runs_headless_with_no_render(zoo_logs, tmp_path, monkeypatch, capsys):
    from rl_zoo3.enjoy import enjoy

    monkeypatch.setattr(sys, "argv", ["enjoy", "--algo", "sac", "--env", ENV_ID, "--gym-packages", "fsmm_gym",
                                      "-f", str(zoo_logs), "--exp-id", "1", "-n", "20", "--no-render"])
    enjoy()
    assert f"Loading {zoo_logs}" in capsys.readouterr().out
