"""``fsmm demo``: one short rollout that prints the contact force and whether contact is stable.

With ``--video out.mp4`` it also writes a video of the episode (``fsmm_gym.video``): the default
camera of the env's MJCF, the wall reddening and an arrow growing with the contact force.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

# the robust force-based law of report Fig 4.7, parameterized for each env's task dimension
DEFAULT_BASELINES = {"FSMMContact-v0": "robust_force_fig4_7", "FSMMContact1D-v0": "robust_force_1d"}


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("demo", help="run one short rollout and print contact force and stability",
                              description=__doc__)
    p.add_argument("--env", default="FSMMContact-v0", help="env id (default FSMMContact-v0)")
    p.add_argument("--baseline", default=None,
                   help="inner controller config name from configs/baselines (default: the env's robust "
                        "force-based law, " + ", ".join(f"{b} for {e}" for e, b in DEFAULT_BASELINES.items()) + ")")
    p.add_argument("--wall-stiffness", type=float, default=1e5, help="wall stiffness, N/m (default 1e5)")
    p.add_argument("--seed", type=int, default=0, help="reset seed (default 0)")
    p.add_argument("--video", default=None, metavar="FILE.mp4",
                   help="also write a video of the episode to this mp4 file (needs the video extra; "
                        "offscreen OpenGL: MUJOCO_GL=egl on headless Linux)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import fsmm_gym  # noqa: F401  (registers the envs)
    from fsmm_gym.baselines import load_baseline
    from fsmm_gym.evaluation.metrics import episode_metrics
    from fsmm_gym.evaluation.trace import EpisodeTrace
    from fsmm_gym.preflight import check_env_id, check_writable_dir
    from fsmm_gym.video import VIDEO_FPS, frame_interval, require_video_writer, write_video

    env_id = check_env_id(args.env)
    if args.video is not None:
        require_video_writer("fsmm demo --video")
        check_writable_dir(Path(args.video).parent, "--video")
    baseline = args.baseline or DEFAULT_BASELINES[env_id]
    render_mode = "rgb_array" if args.video is not None else None
    env = gym.make(env_id, controller=load_baseline(baseline), record_trace=True, render_mode=render_mode)
    obs, info = env.reset(seed=args.seed, options={"wall_stiffness": args.wall_stiffness})
    infos, frames = [], [env.render()] if render_mode else []
    every = frame_interval(env.metadata["render_fps"])
    print(f"{env_id} with {baseline}, wall {args.wall_stiffness:.3g} N/m, "
          f"target {info['params']['preload_force']:.1f} N then {info['params']['target_force']:.1f} N")
    done = False
    while not done:
        obs, reward, terminated, truncated, step_info = env.step(np.zeros(env.action_space.shape, np.float32))
        infos.append(step_info)
        if render_mode and len(infos) % every == 0:
            frames.append(env.render())
        if len(infos) % 25 == 0:
            print(f"  t = {step_info['time_s']:4.2f} s   contact force {step_info['contact_force']:7.2f} N   "
                  f"target {step_info['target_force']:5.1f} N")
        done = terminated or truncated
    unwrapped = env.unwrapped
    metrics = episode_metrics(EpisodeTrace.from_step_infos(infos, unwrapped.control_dt, unwrapped.force_step_time_s))
    print(f"stable: {metrics.stable}   RMS force error after the step: {metrics.force_error_rms_n:.2f} N")
    if render_mode:
        print(f"video: {write_video(frames, args.video, VIDEO_FPS)} ({len(frames)} frames at {VIDEO_FPS} frames/s)")
    env.close()
    return 0
