"""``fsmm train``: train a residual SAC or PPO agent (stable-baselines3).

Examples::

    fsmm train --algo sac --base robust_force --timesteps 300000 --seed 0 --config configs/agents/sac.yaml
    fsmm train --algo sac --base robust_force --timesteps 300000 --seed 0 --config configs/agents/sac.yaml --resume
    fsmm train --algo ppo --base none --timesteps 1000000 --seed 1 --config configs/agents/ppo.yaml

``--base`` names the inner controller the agent's action is added to (``robust_force``:
configs/baselines/robust_force_fig4_7.yaml, ``robust_position``: robust_position_fig4_9,
``none``: the agent commands the tip force alone), or gives any configs/baselines name
(``--base robust_force_fig4_6``) or baseline YAML path, as ``controller=`` takes them. The residual is bounded by the env
kwarg ``residual_scale`` (N per axis at the end effector, 20 N unless the config's
``env_kwargs`` set it). Scratch files go to ``runs/<algo>_<base>/seed<S>/``; the model
folder (model.zip, config.yaml, meta.json, eval_history.json, learning_curve.png) to
``--out`` (default ``runs/models/<algo>_<base>/seed<S>/``). A shipped model (under the
package's ``agents/models/``) is overwritten only with ``--force``.
"""

from __future__ import annotations

import argparse
import json

from fsmm_gym.io import output_folder

from .config import ALGOS, BASES, CHECKPOINT_INTERVAL_S


def base_name(text: str) -> str:
    """A ``--base`` value: a short name (``BASES``), a ``configs/baselines`` name or a YAML path.

    Raises:
        argparse.ArgumentTypeError: For anything else, listing the names.
    """
    from fsmm_gym.baselines import BASELINE_CONFIGS

    if text in BASES or text in BASELINE_CONFIGS or text.endswith((".yaml", ".yml")):
        return text
    raise argparse.ArgumentTypeError(f"{text!r} is no base: use one of {', '.join((*BASES, *BASELINE_CONFIGS))}, "
                                     "or a baseline YAML path")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("train", help="train a residual SAC/PPO agent with stable-baselines3",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", choices=ALGOS, required=True, help="algorithm")
    p.add_argument("--base", type=base_name, default="robust_force", metavar="BASE",
                   help=f"inner controller under the residual: {', '.join(BASES)} (default robust_force; none = "
                        "plain RL), any configs/baselines name (robust_force_fig4_7, ...) or a baseline YAML path")
    p.add_argument("--timesteps", type=int, default=None, help="total env steps (default: the config's n_timesteps)")
    p.add_argument("--seed", type=int, default=0, help="training seed, 0 <= S < 100000 (default 0)")
    p.add_argument("--config", default=None, help="agent config YAML (default configs/agents/<algo>.yaml)")
    p.add_argument("--out", type=output_folder, default=None,
                   help="model folder (default runs/models/<algo>_<base>/seed<S>)")
    p.add_argument("--force", action="store_true", help="allow --out to overwrite a shipped model (agents/models)")
    p.add_argument("--runs-dir", type=output_folder, default=None,
                   help="scratch folder (default runs/<algo>_<base>/seed<S>)")
    p.add_argument("--resume", action="store_true", help="continue the run from its newest checkpoint")
    p.add_argument("--eval-freq", type=int, default=None,
                   help="env steps between evaluations on the config's suite (default: config; 0 = none)")
    p.add_argument("--checkpoint-freq", type=int, default=None,
                   help="env steps between checkpoints (default: config; 0 = none)")
    p.add_argument("--checkpoint-interval", type=float, default=CHECKPOINT_INTERVAL_S, metavar="SECONDS",
                   help=f"also checkpoint after this much wall time (default {CHECKPOINT_INTERVAL_S:g}; 0 = by steps "
                        "only); SIGINT/SIGTERM checkpoint at the next rollout and stop")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--verbose", type=int, default=0, help="SB3 verbosity (default 0)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fsmm_gym.preflight import TRAIN_MODULES, check_writable_dir, require_extra

    from .train import train

    require_extra("train", "fsmm train", TRAIN_MODULES)
    for option, folder in (("--out", args.out), ("--runs-dir", args.runs_dir)):
        if folder is not None:
            check_writable_dir(folder, option)

    result = train(args.algo, args.base, args.timesteps, args.seed, args.config, out=args.out,
                   runs_dir=args.runs_dir, resume=args.resume, force=args.force, eval_freq=args.eval_freq,
                   checkpoint_freq=args.checkpoint_freq, checkpoint_interval_s=args.checkpoint_interval,
                   progress=not args.no_progress, verbose=args.verbose)
    meta = result.meta
    print(f"trained {meta['training_steps']} steps in {meta['wall_time_s']:.0f} s; model folder {result.model_dir}")
    print("selection: " + json.dumps(meta["model_selection"]))
    return 0
