"""``fsmm leaderboard --videos``: a short video of each entry's best and worst episode.

An entry's best episode is its stable episode with the lowest relative force error and its
worst the one that ranks last by the leaderboard's rule (unstable first, then the highest error),
over all its members. Each is re-simulated in a single env made with
``entry.make_env(env_id, episode.env_kwargs, render_mode="rgb_array")``, reset with the episode's
seed and options and stepped by the member's policy (``fsmm_gym.video.record_episode``), and
written to ``<out>/videos/<entry>-best.mp4`` and ``-worst.mp4``, next to ``plots/``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym

from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.suites import Suite
from fsmm_gym.video import record_episode, require_video_writer, write_video


def _rank_key(record: dict[str, Any]) -> tuple:
    m = record["metrics"]
    return (not m["stable"], m["force_error_rel"], record["key"], record["member"])


def best_and_worst(records: list[dict[str, Any]]) -> tuple[dict[str, Any], dict[str, Any]]:
    """The best and the worst episode record of one entry (module docstring)."""
    ordered = sorted(records, key=_rank_key)
    return ordered[0], ordered[-1]


def check_video_output(env_id: str) -> None:
    """Fail before any episode runs if no mp4 writer or no OpenGL context is available.

    Raises:
        MissingExtraError: Without the ``video`` extra.
        RenderingUnavailableError: Without an OpenGL context (headless: ``MUJOCO_GL=egl``).
    """
    require_video_writer("fsmm leaderboard --videos")
    env = gym.make(env_id, render_mode="rgb_array", width=16, height=16)
    try:
        env.reset(seed=0)
        env.render()
    finally:
        env.close()


def write_entry_videos(entry: Entry, records: list[dict[str, Any]], suite: Suite, folder: Path) -> list[Path]:
    """Write the best and worst episode videos of ``entry`` into ``folder``; return their paths."""
    episodes = {ep.key: ep for ep in suite.episodes}
    paths = []
    for label, record in zip(("best", "worst"), best_and_worst(records)):
        episode = episodes[record["key"]]
        env = entry.make_env(suite.env_id, episode.env_kwargs, render_mode="rgb_array")
        try:
            policy = entry.make_policy(env, record["member"])
            frames = record_episode(env, policy, episode.seed, episode.options)
        finally:
            env.close()
        paths.append(write_video(frames, folder / f"{entry.name}-{label}.mp4"))
    return paths
