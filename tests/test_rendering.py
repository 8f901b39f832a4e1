"""Rendering: rgb and depth frames, the contact force made visible, RecordVideo and ``fsmm demo --video``.

Offscreen OpenGL runs headless with ``MUJOCO_GL=egl`` (set here before MuJoCo is imported, and by
``import fsmm_gym`` on a Linux machine without a display); a test skips, saying why, only where no
GL context can be created.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import fsmm_gym  # noqa: E402,F401
from fsmm_gym.baselines import load_baseline  # noqa: E402
from fsmm_gym.cli import main  # noqa: E402
from fsmm_gym.envs.contact_v0 import FSMMContactRigEnv  # noqa: E402
from fsmm_gym.errors import InvalidParameterError, RenderingUnavailableError  # noqa: E402

SMALL = {"width": 96, "height": 64}


def _render(env: gym.Env):
    try:
        return env.render()
    except RenderingUnavailableError as exc:
        pytest.skip(f"no OpenGL context here: {exc}")


def _pressing_env(**kwargs) -> gym.Env:
    return gym.make("FSMMContact-v0", controller=load_baseline("robust_force_fig4_7"), **kwargs)


def _steps(env: gym.Env, n: int) -> dict:
    for _ in range(n):
        _, _, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    return info


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_rgb_frame_has_the_requested_shape_and_dtype(env_id):
    env = gym.make(env_id, render_mode="rgb_array", **SMALL)
    env.reset(seed=0)
    frame = _render(env)
    assert frame.shape == (64, 96, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image
    env.close()


def test_default_frame_is_480_square_and_render_fps_is_the_agent_rate():
    env = gym.make("FSMMContact-v0", render_mode="rgb_array")
    assert env.metadata["render_fps"] == 100 and "rgb_array" in env.metadata["render_modes"]
    env.reset(seed=0)
    assert _render(env).shape == (480, 480, 3)
    assert gym.make("FSMMContact-v0", agent_frequency_hz=50.0).metadata["render_fps"] == 50


def test_frames_differ_when_the_tip_presses_on_the_wall():
    env = _pressing_env(render_mode="rgb_array", **SMALL)
    env.reset(seed=0, options={"wall_stiffness": 1e5})
    free = _render(env).astype(np.int16)
    assert env.unwrapped.physics.contact_force == 0.0
    info = _steps(env, 150)
    assert info["contact_force"] > 10.0
    pressed = _render(env).astype(np.int16)
    changed = np.abs(pressed - free).max(axis=2) > 40
    assert changed.mean() > 0.01  # the wall turns red and the force arrow appears
    redder = (pressed[..., 0] - pressed[..., 1:].max(axis=2)) - (free[..., 0] - free[..., 1:].max(axis=2))
    assert (redder > 40).sum() > 50


def test_depth_array_is_a_float_depth_map_in_metres():
    env = gym.make("FSMMContact-v0", render_mode="depth_array", **SMALL)
    env.reset(seed=0)
    depth = _render(env)
    assert depth.shape == (64, 96) and depth.dtype == np.float32
    assert np.isfinite(depth).all() and 0.1 < depth.min() < depth.max() < 5.0


@pytest.mark.parametrize("kwargs, name", [({"render_mode": "rgb"}, "render_mode"),
                                          ({"render_mode": "rgb_array", "camera_name": "top"}, "camera_name"),
                                          ({"render_mode": "rgb_array", "width": 0}, "width"),
                                          ({"render_mode": "rgb_array", "height": 2.5}, "height")])
def test_bad_render_kwargs_are_named(kwargs, name):
    with pytest.raises(InvalidParameterError, match=name):
        gym.make("FSMMContact-v0", **kwargs)


def test_human_mode_without_a_display_is_a_named_error(monkeypatch):
    from fsmm_gym.sim.rendering import available_render_modes

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert available_render_modes() == ("rgb_array", "depth_array")  # what the envs declare here
    # (gym.make would wrap an env without "human" in Gymnasium's HumanRendering of its rgb frames)
    env = FSMMContactRigEnv(render_mode="human")  # opens nothing yet
    env.reset(seed=0)
    with pytest.raises(RenderingUnavailableError, match="display"):
        env.render()


def test_render_without_a_render_mode_warns_and_returns_none():
    env = gym.make("FSMMContact-v0").unwrapped
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_record_video_wrapper_writes_an_mp4(tmp_path):
    pytest.importorskip("moviepy", reason="RecordVideo writes with moviepy (the video extra)")
    env = gym.wrappers.RecordVideo(_pressing_env(render_mode="rgb_array", **SMALL), str(tmp_path / "videos"),
                                   episode_trigger=lambda episode: True, video_length=30, disable_logger=True)
    env.reset(seed=0)
    _render(env.unwrapped)
    _steps(env, 40)
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


def test_demo_video_writes_an_mp4(tmp_path, capsys):
    out = tmp_path / "clip" / "out.mp4"
    env = gym.make("FSMMContact-v0", render_mode="rgb_array", **SMALL)
    env.reset(seed=0)
    _render(env)
    assert main(["demo", "--video", str(out)]) == 0
    assert out.stat().st_size > 1000 and "video:" in capsys.readouterr().out
    import imageio_ffmpeg

    meta = next(imageio_ffmpeg.read_frames(str(out)))
    assert meta["size"] == (480, 480) and meta["fps"] == 25.0 and 2.9 < meta["duration"] < 3.2


def test_best_and_worst_follow_the_ranking_rule():
    from fsmm_gym.evaluation.videos import best_and_worst

    def record(key, stable, error):
        return {"key": key, "member": "single", "metrics": {"stable": stable, "force_error_rel": error}}

    records = [record("a", True, 0.2), record("b", False, 0.05), record("c", True, 0.1), record("d", True, 0.9)]
    best, worst = best_and_worst(records)
    assert best["key"] == "c" and worst["key"] == "b"  # unstable ranks below any stable episode


@pytest.mark.timeout(300)
def test_leaderboard_videos_writes_best_and_worst_episode_of_each_entry(tmp_path):
    env = gym.make("FSMMContact-v0", render_mode="rgb_array", **SMALL)
    env.reset(seed=0)
    _render(env)
    out = tmp_path / "lb"
    assert main(["leaderboard", "--suite", "quick", "--entries", "robust_force_fig4_7", "--out", str(out),
                 "--videos", "--no-progress", "--no-plots", "--workers", "1"]) == 0
    for label in ("best", "worst"):
        assert (out / "videos" / f"robust_force_fig4_7-{label}.mp4").stat().st_size > 1000
