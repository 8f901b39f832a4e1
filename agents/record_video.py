"""``python -m fsmm_gym.agents.record_video``: rl-zoo3's ``record_video`` for the FSMM envs.

rl-zoo3's ``python -m rl_zoo3.record_video`` (2.x) has no ``--gym-packages`` option, unlike
its ``train`` and ``enjoy``, so it never imports ``fsmm_gym`` and ``FSMMContact-v0`` is an
unknown id. This module takes the same arguments as ``rl_zoo3.record_video`` plus
``--gym-packages`` (modules to import first, as ``train`` and ``enjoy`` do; ``fsmm_gym``
is always imported), then runs rl-zoo3's script unchanged::

    MUJOCO_GL=egl python -m fsmm_gym.agents.record_video --algo sac --env FSMMContact-v0 \\
        -f logs --exp-id 1 -n 300 --no-render -o videos

``--no-render`` only skips the script's extra ``env.render()`` call: SB3's
``VecVideoRecorder`` grabs its own frames, so the mp4 is written headless.
"""

from __future__ import annotations

import argparse
import importlib
import runpy
import sys

# importing this module ran the package root, which registers the envs
ZOO_SCRIPT = "rl_zoo3.record_video"


def import_gym_packages(argv: list[str]) -> list[str]:
    """Import the modules named by ``--gym-packages`` in ``argv``; return the other arguments.

    Args:
        argv: Command-line arguments, without the program name.

    Returns:
        ``argv`` without ``--gym-packages`` and its values, for rl-zoo3's parser.

    Raises:
        ModuleNotFoundError: A named module cannot be imported.
    """
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--gym-packages", nargs="+", default=[])
    known, rest = parser.parse_known_args(argv)
    for module in known.gym_packages:
        importlib.import_module(module)
    return rest


def main(argv: list[str] | None = None) -> None:
    """Run ``rl_zoo3.record_video`` with ``argv`` (default ``sys.argv[1:]``) after the imports."""
    rest = import_gym_packages(sys.argv[1:] if argv is None else list(argv))
    sys.argv = [ZOO_SCRIPT, *rest]
    runpy.run_module(ZOO_SCRIPT, run_name="__main__", alter_sys=True)


if __name__ == "__main__":
    main()
