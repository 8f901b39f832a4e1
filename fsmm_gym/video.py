"""Videos of episodes: a single env's rendered frames under a policy, written as an mp4.

Used by ``fsmm demo --video`` and ``fsmm leaderboard --videos``. Frames are taken every
``render_fps / fps`` agent steps (25 frames/s of simulated time by default, so a 3 s episode is
a 3 s video of 76 frames) and written with ``imageio-ffmpeg`` (the ``video`` extra).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from fsmm_gym.io import atomic_path
from fsmm_gym.preflight import require_extra

VIDEO_FPS = 25  # frames per second of simulated time
VIDEO_MODULES = ("imageio_ffmpeg",)


def require_video_writer(feature: str) -> None:
    """Raise MissingExtraError naming the ``video`` extra unless the mp4 writer imports."""
    require_extra("video", feature, VIDEO_MODULES)


def frame_interval(render_fps: int, fps: int = VIDEO_FPS) -> int:
    """Agent steps per video frame for ``fps`` frames per second of simulated time (at least 1)."""
    return max(1, int(round(render_fps / fps)))


def record_episode(env: gym.Env, policy: Any, seed: int | None = None, options: dict[str, Any] | None = None,
                   fps: int = VIDEO_FPS) -> list[np.ndarray]:
    """Run one episode of ``env`` (made with ``render_mode="rgb_array"``) and return its frames.

    Args:
        env: A single env; its time limit (or a divergence) ends the episode.
        policy: Object with SB3's ``predict``, called with a batch of one observation
            (shape (1, obs_dim), ``episode_start`` shape (1,)) as the leaderboard calls it.
        seed: Reset seed.
        options: Reset options.
        fps: Frames per second of simulated time (at most the env's ``render_fps``).
    """
    every = frame_interval(env.metadata["render_fps"], fps)
    obs, _ = env.reset(seed=seed, options=options)
    frames, state, start, step, done = [env.render()], None, np.ones(1, np.bool_), 0, False
    while not done:
        action, state = policy.predict(obs[None, :], state=state, episode_start=start, deterministic=True)
        start = np.zeros(1, np.bool_)
        obs, _, terminated, truncated, _ = env.step(np.asarray(action, np.float32).reshape(env.action_space.shape))
        step += 1
        done = terminated or truncated
        if step % every == 0 or done:
            frames.append(env.render())
    return frames


def write_video(frames: list[np.ndarray], path: str | Path, fps: int = VIDEO_FPS) -> Path:
    """Write RGB frames (H, W, 3) uint8 as an H.264 mp4 at ``fps``, atomically; return the path.

    Raises:
        MissingExtraError: Without imageio-ffmpeg (the ``video`` extra).
        OutputWriteError: If the file cannot be written.
    """
    require_video_writer(f"writing the video {path}")
    import imageio_ffmpeg

    path = Path(path)
    height, width = frames[0].shape[:2]
    with atomic_path(path) as tmp:
        writer = imageio_ffmpeg.write_frames(str(tmp), (width, height), fps=fps, codec="libx264",
                                             pix_fmt_out="yuv420p", macro_block_size=2, output_params=["-f", "mp4"])
        writer.send(None)  # start the ffmpeg process
        for frame in frames:
            writer.send(np.ascontiguousarray(frame))
        writer.close()
    return path
