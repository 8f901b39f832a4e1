"""``fsmm sweep``: search training settings x seeds with Ray Tune; promote the best trial to an entry.

Examples::

    fsmm sweep --config configs/sweeps/sac_residual_lr.yaml --out runs/sweeps
    fsmm sweep --config configs/sweeps/sac_residual_lr.yaml --out runs/sweeps       # again: resumes
    fsmm sweep --promote runs/sweeps/sac_residual_lr --name residual_sac_lr_best

Each trial trains with ``fsmm train``'s code and is scored on the config's ``eval_suite``
(the ``validation`` suite by default) by the leaderboard's rule: stability rate, then IQM
of the relative force error. Without ``--address`` a local Ray starts with ``--workers``
CPUs (one trial per CPU). ``--promote`` writes a ``kind: sb3`` entry YAML for the best
finished trial (default ``<experiment>/<name>.yaml``), to use with ``fsmm leaderboard
--entries FILE``. Exit code 2 on bad input (malformed sweep config, unreachable address,
Ray missing), 130 when interrupted (run the same command again to resume).
"""

from __future__ import annotations

import argparse

from fsmm_gym.io import output_folder


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("sweep", help="search training settings x seeds with Ray Tune (the ray extra)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--config", help="sweep config YAML (configs/sweeps/)")
    what.add_argument("--promote", metavar="EXPERIMENT", help="experiment folder whose best trial becomes an entry")
    p.add_argument("--name", help="with --promote: the entry's name")
    p.add_argument("--entry-out", default=None, help="with --promote: entry file (default <experiment>/<name>.yaml)")
    p.add_argument("--out", type=output_folder, default="runs/sweeps",
                   help="folder of the experiment folders (default runs/sweeps)")
    p.add_argument("--workers", type=int, default=None, help="CPUs of the local Ray (default: number of cores)")
    p.add_argument("--address", default=None, metavar="ADDR", help="Ray cluster to join (default: a local Ray)")
    p.add_argument("--no-progress", action="store_true", help="no Tune progress tables")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fsmm_gym.errors import InvalidParameterError
    from fsmm_gym.preflight import TRAIN_MODULES, check_writable_dir, require_extra

    require_extra("train", "fsmm sweep", TRAIN_MODULES)
    from .sweep import promote, run_sweep

    if args.promote is not None:
        if not args.name:
            raise InvalidParameterError("--name", args.name, "--promote needs the entry's name")
        print(f"wrote {promote(args.promote, args.name, args.entry_out)}")
        return 0
    from fsmm_gym.evaluation.ray_backend import ray_session
    from fsmm_gym.evaluation.runner import default_workers

    from .sweep_config import load_sweep

    require_extra("ray", "fsmm sweep", ("ray", "ray.tune"))
    spec = load_sweep(args.config)
    check_writable_dir(args.out)
    with ray_session(args.address, args.workers if args.workers is not None else default_workers()):
        scores = run_sweep(spec, args.out, progress=not args.no_progress)
    for rank, s in enumerate(scores, start=1):
        print(f"{rank}. {s.name}: stability {s.stability_rate:.3f}, IQM rel. force error {s.iqm_force_error_rel:.4f}")
    return 0
