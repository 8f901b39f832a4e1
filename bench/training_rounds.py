"""PPO training throughput of two trees, timed in turn within rounds of seconds (issue 17's before/after figure
on a noisy host).

``bench/training_pairs.py`` starts a fresh process per measurement, so the host's load moves between
a pair's two processes (on the 2-core znver5 of 2026-12-25 the pre-issue tree alone ranged from
3,603 to 6,629 steps/s across pairs). Here every tree keeps one process alive, built and warmed up
once, and the processes take turns: in each round every one of them times one ``learn(--steps)``
of ``ppo_vec.yaml`` (8 envs in the batched core) while the others wait on their input, the order
rotated from round to round. Each tree is set up by its own code (``bench/training_throughput.py``'s
``_training_env`` and ``_timed_model`` where the tree has them, else its ``steps_per_s``'s steps).
It prints each round, then the median of each tree and of the per-round ratios to *before*.
``--one-thread`` adds the *after* tree with its sub-envs on one thread (``env_threads=1``). Each tree
needs its own ``.venv`` (``git worktree add /tmp/before <commit> && make -C /tmp/before install``).

Usage: ``python bench/training_rounds.py --before /tmp/before [--after .] [--rounds 15] [--one-thread]``
"""

from __future__ import annotations

import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the bench folder, when run as a script or imported
from training_pairs import tree_parser, tree_python  # noqa: E402

# a tree's worker: set up, say "ready", then time one learn() per input line and print its steps/s
WORKER = """
import sys, time
sys.path.insert(0, 'bench')
import training_throughput as tt
from fsmm_gym.agents.config import load_agent_config, sb3_class
from fsmm_gym.config import config_path
cfg = load_agent_config(config_path('agents', 'ppo_vec.yaml'), 'ppo')
if {threads} is not None:
    import dataclasses
    cfg = dataclasses.replace(cfg, env_threads={threads})
if hasattr(tt, '_timed_model'):
    cfg.apply_torch_settings()
    env = tt._training_env(cfg)
    rate = tt._timed_model(sb3_class('ppo')(cfg.policy, env, seed=0, device='cpu', **cfg.sb3_kwargs()), {steps})
else:  # the steps of an older tree's steps_per_s
    import torch
    torch.set_num_threads(cfg.torch_threads)
    env = tt.make_vec_env(cfg.env_id, tt.BASELINE, cfg.env_kwargs, cfg.n_envs)
    model = sb3_class('ppo')(cfg.policy, env, seed=0, device='cpu', **cfg.sb3_kwargs())
    model.learn(min({steps}, 2048))

    def rate():
        t0 = time.perf_counter()
        model.learn({steps}, reset_num_timesteps=False)
        return {steps} / (time.perf_counter() - t0)
print('ready', flush=True)
for _ in sys.stdin:
    print(rate(), flush=True)
"""


class TreeWorker:
    """A live process of ``tree``'s venv that times one ``learn`` per ``rate()`` call."""

    def __init__(self, label: str, tree: Path, steps: int, threads: int | None = None) -> None:
        self.label = label
        self._process = subprocess.Popen([str(tree_python(tree)), "-c", WORKER.format(steps=steps, threads=threads)], cwd=tree,
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def _line(self) -> str:
        line = self._process.stdout.readline()
        if not line:
            raise SystemExit(f"the {self.label} worker stopped (exit status {self._process.wait()})")
        return line.strip()

    def wait_ready(self) -> None:
        """Read the worker's output up to its "ready" (what its imports print before it is dropped)."""
        line = self._line()
        while line != "ready":
            line = self._line()

    def rate(self) -> float:
        self._process.stdin.write("go\n")
        self._process.stdin.flush()
        return float(self._line())

    def close(self) -> None:
        self._process.stdin.close()
        self._process.wait()


def main(argv: list[str] | None = None) -> int:
    parser = tree_parser(__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--steps", type=int, default=4096, help="env steps per timed learn call")
    parser.add_argument("--one-thread", action="store_true", help="also time the after tree with env_threads=1")
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.steps < 1:
        raise SystemExit("--rounds and --steps must be positive")
    workers = [TreeWorker("before", args.before.resolve(), args.steps),
               TreeWorker("after", args.after.resolve(), args.steps)]
    if args.one_thread:
        workers.append(TreeWorker("after on one thread", args.after.resolve(), args.steps, threads=1))
    for w in workers:  # their set-ups and warm-ups overlap; they are not timed
        w.wait_ready()
    rates: dict[str, list[float]] = {w.label: [] for w in workers}
    try:
        for i in range(args.rounds):
            for w in workers[i % len(workers):] + workers[:i % len(workers)]:
                rates[w.label].append(w.rate())
            print(f"round {i + 1}: " + ", ".join(f"{k} {v[-1]:.0f}" for k, v in rates.items()), flush=True)
    finally:
        for w in workers:
            w.close()
    before = rates["before"]
    for label, values in rates.items():
        ratios = [v / b for v, b in zip(values, before)]
        print(f"{label}: median {statistics.median(values):.0f} steps/s"
              + ("" if label == "before" else f", {statistics.median(values) / statistics.median(before):.2f}x before "
                 f"(rounds {min(ratios):.2f}-{max(ratios):.2f}x, median {statistics.median(ratios):.2f}x)"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
