"""rl-zoo3 support: importing this module registers ``FSMMContactResidual-v0``.

``FSMMContactResidual-v0`` is ``FSMMContact-v0`` with an inner controller named by a
plain-string env kwarg (``baseline``, default ``robust_force_fig4_7``; ``None`` for no
controller), so that rl-zoo3, whose ``env_kwargs`` hold only data, can train residual
agents::

    python -m rl_zoo3.train --algo sac --env FSMMContactResidual-v0 \\
        --gym-packages fsmm_gym.agents.zoo --conf-file configs/agents/rl_zoo3_sac.yaml

Plain agents need no import beyond ``fsmm_gym``::

    python -m rl_zoo3.train --algo sac --env FSMMContact-v0 --gym-packages fsmm_gym \\
        --conf-file configs/agents/rl_zoo3_sac.yaml
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from fsmm_gym import EPISODE_STEPS

RESIDUAL_ENV_ID = "FSMMContactResidual-v0"

if RESIDUAL_ENV_ID not in registry:  # fsmm_gym itself may register it one day
    register(id=RESIDUAL_ENV_ID, entry_point="fsmm_gym.agents.envs:make_residual_env",
             max_episode_steps=EPISODE_STEPS)
