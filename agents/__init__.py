"""Residual SAC and PPO agents (stable-baselines3) on the analytical inner controllers.

* ``fsmm train --algo {sac,ppo} --base {robust_force,robust_position,none} ...``
  (``fsmm_gym.agents.cli``), or ``fsmm_gym.agents.train.train(...)`` from Python;
* hyperparameters: ``configs/agents/<algo>.yaml`` (``fsmm_gym.agents.config``);
* the env, the residual and the episode statistics: ``fsmm_gym.agents.envs``;
* evaluation on a suite, checkpoints: ``fsmm_gym.agents.callbacks``;
* files of a run and of a model folder: ``fsmm_gym.agents.artifacts``;
* rl-zoo3: ``configs/agents/rl_zoo3_<algo>.yaml`` and ``fsmm_gym.agents.zoo``.

Shipped models live in ``agents/models/<algo>_<base>/seed<S>/`` (``model.zip`` and its
``meta.json``), new ones in ``runs/models/`` unless ``--out`` says otherwise; leaderboard
entries of kind ``sb3`` point at them. Importing this package imports nothing heavy (the
CLI loads it for ``fsmm --help``).
"""
