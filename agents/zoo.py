"""rl-zoo3 support: ``FSMMContactResidual-v0`` for ``--gym-packages``.

``FSMMContactResidual-v0`` is ``FSMMContact-v0`` with an inner controller named by a
plain-string env kwarg (``baseline``, default ``robust_force_fig4_7``; ``None`` for no
controller), so that rl-zoo3, whose ``env_kwargs`` hold only data, can train residual
agents. ``import fsmm_gym`` registers it (with the other envs); this module is kept so that
``--gym-packages fsmm_gym.agents.zoo`` goes on working::

    python -m rl_zoo3.train --algo sac --env FSMMContactResidual-v0 \\
        --gym-packages fsmm_gym --conf-file configs/agents/rl_zoo3_sac.yaml

Plain agents need no other env::

    python -m rl_zoo3.train --algo sac --env FSMMContact-v0 --gym-packages fsmm_gym \\
        --conf-file configs/agents/rl_zoo3_sac.yaml
"""

from __future__ import annotations

# importing this module ran the package root, which registers FSMMContactResidual-v0
RESIDUAL_ENV_ID = "FSMMContactResidual-v0"
