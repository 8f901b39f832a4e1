"""What a variable-impedance entry learned: its damping and stiffness schedules over an episode.

Runs every member of an entry in ``action_mode="variable_impedance"`` on the nominal rig
(``randomize=False``, no sensor noise) against a few walls, records per agent step the applied
``b_d``, ``k_d``, the contact force and the target, and writes ``<out>/schedules.json`` and
``<out>/schedules.png`` (one column per wall; force, b_d, k_d against time, one line per member).

Usage::

    python scripts/impedance_schedules.py --entry sac_variable_impedance_robust_force \\
        --out results/variable_impedance
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.evaluation.entries import Entry, load_entry
from fsmm_gym.io import atomic_write_json

WALLS_N_PER_M = (1e3, 1e4, 1e5, 1e6)
SIGNALS = ("contact_force", "target_force", "desired_damping", "desired_stiffness")


def schedules(entry: Entry, env_id: str = "FSMMContact-v0", walls: tuple[float, ...] = WALLS_N_PER_M,
              seed: int = 0) -> dict[str, Any]:
    """``{member: {wall: {signal: [per agent step]}}}`` plus the time axis (s) of each step's end."""
    kwargs = {**entry.env_config(), "randomize": False, "sensor_noise": False}
    if kwargs.get("action_mode") != "variable_impedance":
        raise ValueError(f"entry {entry.name} does not run in action_mode='variable_impedance'")
    out: dict[str, Any] = {"entry": entry.name, "env_id": env_id, "walls_n_per_m": list(walls), "members": {}}
    for member in entry.members:
        env = gym.make(env_id, **kwargs)
        policy = entry.make_policy(env, member)
        per_wall = {}
        for wall in walls:
            obs, _ = env.reset(seed=seed, options={"wall_stiffness": wall})
            rows: dict[str, list[float]] = {name: [] for name in SIGNALS}
            times, done = [], False
            while not done:
                action, _ = policy.predict(obs[None, :], deterministic=True)
                obs, _, terminated, truncated, info = env.step(action[0])
                for name in SIGNALS:
                    rows[name].append(float(info[name]))
                times.append(float(info["time_s"]))
                done = terminated or truncated
            per_wall[f"{wall:g}"] = rows
        out["members"][member] = per_wall
        out["time_s"] = times
        env.close()
    return out


def plot_schedules(data: dict[str, Any], path: Path) -> Path:
    """Force, b_d and k_d against time, one column per wall and one line per member."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    walls = [f"{w:g}" for w in data["walls_n_per_m"]]
    t = np.asarray(data["time_s"])
    fig, axes = plt.subplots(3, len(walls), figsize=(3.2 * len(walls), 7.5), sharex=True, sharey="row",
                             squeeze=False)
    for j, wall in enumerate(walls):
        for member, per_wall in data["members"].items():
            rows = per_wall[wall]
            line, = axes[0, j].plot(t, rows["contact_force"], lw=1, label=member)
            axes[1, j].plot(t, rows["desired_damping"], lw=1, color=line.get_color())
            axes[2, j].plot(t, rows["desired_stiffness"], lw=1, color=line.get_color())
        first = next(iter(data["members"].values()))[wall]
        axes[0, j].plot(t, first["target_force"], "k--", lw=1, label="target")
        axes[0, j].set_title(f"wall {float(wall):.0e} N/m")
        axes[2, j].set_yscale("log")
        axes[2, j].set_xlabel("time (s)")
    axes[0, 0].set_ylabel("contact force (N)")
    axes[1, 0].set_ylabel("b_d (N·s/m)")
    axes[2, 0].set_ylabel("k_d (N/m)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{data['entry']}: applied impedance on the nominal rig")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--entry", default="sac_variable_impedance_robust_force", help="entry name or YAML path")
    parser.add_argument("--env-id", default="FSMMContact-v0", help="the env the entry runs on")
    parser.add_argument("--out", type=Path, default=Path("results/variable_impedance"), help="output folder")
    parser.add_argument("--walls", type=float, nargs="+", default=list(WALLS_N_PER_M), metavar="N_PER_M",
                        help="wall stiffnesses, N/m, one episode each (default: %(default)s)")
    args = parser.parse_args(argv)
    data = schedules(load_entry(args.entry), args.env_id, tuple(args.walls))
    atomic_write_json(args.out / "schedules.json", data)
    plot_schedules(data, args.out / "schedules.png")
    print(f"wrote {args.out}/schedules.json and schedules.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
