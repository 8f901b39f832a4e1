"""PPO training throughput of two trees, alternated in pairs of processes (issue 17's before/after figure).

On a noisy 2-core host a single run's steps/s moves by more than a change's effect, so a claim
compares two trees measured in turn: each pair runs ``bench/training_throughput.py``'s ``steps_per_s``
for ``ppo_vec.yaml`` (8 envs in the batched core, the median of ``--repeats`` × ``--steps`` env steps)
in a fresh process of the *before* tree's venv, then of the *after* tree's. It prints each pair and
the ratio of the medians. With ``--bound`` each pair also runs, in the *after* tree, what no env-side
work can pass (``training_throughput.bound_steps_per_s``: SB3 on a free env plus the physics alone,
timed in turn with the training env in one process): its ``headroom`` (the most an env-side change
could still gain) times the pair's after/before ratio is the bound's ratio to *before*. With
``--one-thread`` each pair also times the *after* tree with its sub-envs on one thread
(``env_threads=1``): what the threads add, apart from the rest of the change. Each tree
needs its own ``.venv`` (``make install`` in it; for an older
commit, ``git worktree add /tmp/before <commit> && make -C /tmp/before install``).

Usage: ``python bench/training_pairs.py --before /tmp/before [--after .] [--pairs 5] [--bound]``
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
from pathlib import Path

PROBE = ("import sys; sys.path.insert(0, 'bench'); from training_throughput import steps_per_s; "
         "print(steps_per_s('ppo_vec.yaml', 'ppo', {steps}, {repeats}))")
ONE_THREAD_PROBE = ("import sys; sys.path.insert(0, 'bench'); from training_throughput import steps_per_s; "
                    "print(steps_per_s('ppo_vec.yaml', 'ppo', {steps}, {repeats}, env_threads=1))")
BOUND_PROBE = ("import sys; sys.path.insert(0, 'bench'); from training_throughput import bound_steps_per_s; "
               "print(bound_steps_per_s('ppo_vec.yaml', 'ppo', {steps}, {repeats})['headroom'])")


def tree_python(tree: Path) -> Path:
    """The Python of ``tree``'s own venv (SystemExit if it has none)."""
    python = tree / ".venv" / "bin" / "python"
    if not python.is_file():
        raise SystemExit(f"{python} is missing: run `make install` in {tree}")
    return python


def tree_parser(description: str) -> argparse.ArgumentParser:
    """A parser with ``--before`` and ``--after``, the two trees compared (each with its ``.venv``)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--before", type=Path, required=True, help="the tree before the change (with its .venv)")
    parser.add_argument("--after", type=Path, default=Path(__file__).resolve().parents[1], help="default: this tree")
    return parser


def tree_steps_per_s(tree: Path, steps: int, repeats: int, probe: str = PROBE) -> float:
    """PPO steps/s through the vector env (or ``probe``'s figure, the headroom), measured by ``tree``'s own code in a
    fresh process of its venv."""
    out = subprocess.run([str(tree_python(tree)), "-c", probe.format(steps=steps, repeats=repeats)], cwd=tree,
                         check=True, capture_output=True, text=True).stdout
    return float(out.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = tree_parser(__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=5)
    parser.add_argument("--steps", type=int, default=8192, help="env steps per timed learn call")
    parser.add_argument("--repeats", type=int, default=5, help="timed learn calls per process (their median)")
    parser.add_argument("--bound", action="store_true", help="also measure what no env-side work can pass")
    parser.add_argument("--one-thread", action="store_true", help="also time the after tree with env_threads=1")
    args = parser.parse_args(argv)
    if args.pairs < 1 or args.steps < 1 or args.repeats < 1:
        raise SystemExit("--pairs, --steps and --repeats must be positive")
    before, after, bound, one_thread = [], [], [], []
    for i in range(args.pairs):
        before.append(tree_steps_per_s(args.before.resolve(), args.steps, args.repeats))
        after.append(tree_steps_per_s(args.after.resolve(), args.steps, args.repeats))
        line = f"pair {i + 1}: before {before[-1]:.0f}, after {after[-1]:.0f} steps/s ({after[-1] / before[-1]:.2f}x)"
        if args.one_thread:
            one_thread.append(tree_steps_per_s(args.after.resolve(), args.steps, args.repeats, ONE_THREAD_PROBE))
            line += f"; after on one thread {one_thread[-1]:.0f} ({one_thread[-1] / before[-1]:.2f}x)"
        if args.bound:
            headroom = tree_steps_per_s(args.after.resolve(), args.steps, args.repeats, BOUND_PROBE)
            bound.append(after[-1] * headroom)
            line += f"; headroom {headroom:.2f}x: bound {bound[-1] / before[-1]:.2f}x before"
        print(line, flush=True)
    print(_medians("after", after, before))
    if one_thread:
        print(_medians("after on one thread", one_thread, before))
    if bound:
        print(_medians("bound", bound, before))
    return 0


def _medians(name: str, values: list[float], before: list[float]) -> str:
    ratios = [a / b for a, b in zip(values, before)]
    return (f"medians: before {statistics.median(before):.0f}, {name} {statistics.median(values):.0f} steps/s: "
            f"{statistics.median(values) / statistics.median(before):.2f}x (pairs {min(ratios):.2f}-{max(ratios):.2f}x, "
            f"median {statistics.median(ratios):.2f}x)")


if __name__ == "__main__":
    raise SystemExit(main())
