"""Batched rendering (issue 20, item 1): Gymnasium's vector env and SB3's ``FSMMVecEnv`` draw a frame
per sub-env with the single env's renderer; Gymnasium's vector ``RecordVideo`` and SB3's
``VecVideoRecorder`` write videos from them.

Offscreen OpenGL runs headless with ``MUJOCO_GL=egl`` (set before MuJoCo is imported); a test
skips, saying why, only where no GL context can be created.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import fsmm_gym  # noqa: E402,F401
from fsmm_gym.errors import InvalidParameterError, RenderingUnavailableError  # noqa: E402

N, SMALL = 2, {"width": 48, "height": 32}


def vector_env(**kwargs):
    return gym.make_vec("FSMMContact-v0", num_envs=N, vectorization_mode="vector_entry_point", **kwargs)


def sb3_env(**kwargs):
    pytest.importorskip("stable_baselines3", reason="the SB3 face needs the train extra")
    from fsmm_gym.envs.sb3 import FSMMVecEnv

    return FSMMVecEnv("FSMMContact-v0", num_envs=N, **kwargs)


def frames_of(call):
    try:
        return call()
    except RenderingUnavailableError as exc:
        pytest.skip(f"no OpenGL context here: {exc}")


def single_frames(steps: int, render_mode: str = "rgb_array") -> list[np.ndarray]:
    """The frames of single envs seeded 0..N-1 after ``steps`` zero actions: what sub-env i must draw."""
    out = []
    for i in range(N):
        env = gym.make("FSMMContact-v0", render_mode=render_mode, **SMALL)
        env.reset(seed=i)
        for _ in range(steps):
            env.step(np.zeros(2, np.float32))
        out.append(frames_of(env.render))
        env.close()
    return out


def test_vector_env_renders_a_tuple_with_each_sub_envs_frame():
    env = vector_env(render_mode="rgb_array", **SMALL)
    assert env.render_mode == "rgb_array" and env.metadata["render_fps"] == 100
    assert set(env.metadata["render_modes"]) == {"rgb_array", "depth_array"}
    env.reset(seed=0)
    for _ in range(30):
        env.step(np.zeros((N, 2), np.float32))
    frames = frames_of(env.render)
    assert isinstance(frames, tuple) and len(frames) == N
    for got, want in zip(frames, single_frames(30)):
        assert got.shape == (32, 48, 3) and got.dtype == np.uint8
        assert np.array_equal(got, want)  # the sub-env's own state, drawn as the single env draws it
    env.close()


def test_vector_env_depth_frames_are_metres():
    env = vector_env(render_mode="depth_array", **SMALL)
    env.reset(seed=0)
    frames = frames_of(env.render)
    assert len(frames) == N and all(f.shape == (32, 48) and f.dtype == np.float32 for f in frames)
    assert all(0.0 < f.min() < f.max() < 100.0 for f in frames)
    env.close()


def test_sb3_get_images_and_render_tile_the_sub_envs_frames():
    from stable_baselines3.common.vec_env.base_vec_env import tile_images

    venv = sb3_env(render_mode="rgb_array", **SMALL)
    assert venv.render_mode == "rgb_array" and venv.metadata["render_fps"] == 100
    venv.seed(0)
    venv.reset()
    for _ in range(30):
        venv.step(np.zeros((N, 2), np.float32))
    images = frames_of(venv.get_images)
    assert isinstance(images, list) and len(images) == N
    for got, want in zip(images, single_frames(30)):
        assert np.array_equal(got, want)
    assert np.array_equal(venv.render(), tile_images(images))
    assert np.array_equal(venv.render(mode="rgb_array"), venv.render())
    assert np.array_equal(venv.env_method("render", indices=1)[0], images[1])
    with pytest.warns(UserWarning):
        assert venv.render(mode="something_else") is None
    venv.close()


@pytest.mark.parametrize("make", [vector_env, sb3_env], ids=["vector", "sb3"])
def test_without_a_render_mode_rendering_warns_and_returns_none(make):
    env = make()
    env.reset()
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
    if not isinstance(env, gym.vector.VectorEnv):
        with pytest.warns(UserWarning, match="rgb_array"):
            assert env.get_images() == [None] * N


@pytest.mark.parametrize("make", [vector_env, sb3_env], ids=["vector", "sb3"])
@pytest.mark.parametrize("kwargs, name, reason", [
    ({"render_mode": "rgb"}, "render_mode", "one of"),
    ({"render_mode": "human"}, "render_mode", r"one of \('rgb_array', 'depth_array'\)"),
    ({"render_mode": "rgb_array", "width": 0}, "width", "pixels"),
    ({"render_mode": "rgb_array", "camera_name": "top"}, "camera_name", "not a camera")])
def test_a_bad_render_kwarg_is_a_named_error(make, kwargs, name, reason):
    with pytest.raises(InvalidParameterError, match=rf"invalid {name}=.*{reason}"):
        make(**kwargs)


def test_gymnasium_vector_record_video_writes_a_video(tmp_path):
    pytest.importorskip("moviepy", reason="RecordVideo writes with moviepy (the video extra)")
    from gymnasium.wrappers.vector import RecordEpisodeStatistics, RecordVideo

    env = RecordVideo(RecordEpisodeStatistics(vector_env(render_mode="rgb_array", max_episode_steps=6, **SMALL)),
                      str(tmp_path / "videos"), episode_trigger=lambda e: e == 0, disable_logger=True)
    env.reset(seed=0)
    frames_of(env.env.render)
    for _ in range(8):  # the episode ends at step 6; the next step autoresets
        _, _, _, _, info = env.step(np.zeros((N, 2), np.float32))
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert [v.name for v in videos] == ["rl-video-episode-0.mp4"] and videos[0].stat().st_size > 0


def test_sb3_vec_video_recorder_writes_an_mp4(tmp_path):
    pytest.importorskip("moviepy", reason="VecVideoRecorder writes with moviepy (the video extra)")
    from stable_baselines3.common.vec_env import VecVideoRecorder

    inner = sb3_env(render_mode="rgb_array", **SMALL)
    frames_of(inner.get_images)
    venv = VecVideoRecorder(inner, str(tmp_path / "videos"), record_video_trigger=lambda step: step == 0,
                            video_length=5, name_prefix="fsmm")
    assert venv.frames_per_sec == 100  # the agent rate, from FSMMVecEnv.metadata
    venv.reset()
    for _ in range(6):
        venv.step(np.zeros((N, 2), np.float32))
    venv.close()
    video = tmp_path / "videos" / "fsmm-step-0-to-step-5.mp4"
    assert video.is_file() and video.stat().st_size > 0
