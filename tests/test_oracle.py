"""The oracle on a leaderboard's episodes (fsmm_gym.evaluation.gap_oracle): twins pin the true
parameters and change only the noise; each episode runs the candidate that is best on its twin."""

from __future__ import annotations

import dataclasses

import numpy as np
from gymnasium.utils import seeding

import fsmm_gym  # noqa: F401
from fsmm_gym.envs.base import env_class, make_env_core
from fsmm_gym.evaluation.gap_config import load_gap_config
from fsmm_gym.evaluation.gap_oracle import TWIN_SEED, episode_twins, oracle_records
from fsmm_gym.evaluation.gap_run import Arm, Job, run_job
from fsmm_gym.evaluation.suites import load_suite

ENV = "FSMMContact-v0"


def _params(ep):
    core = make_env_core(env_class(ENV), 1, ep.env_kwargs)
    return core.reset_slot(0, seeding.np_random(ep.seed)[0], ep.options)


def test_a_twin_has_the_episodes_parameters_and_another_seed():
    suite = load_suite("quick")
    sweep = [ep for ep in suite.episodes if ep.env_kwargs][:1]  # a nominal-rig episode (randomize: false)
    episodes = [suite.episodes[0], *sweep]
    for i, (ep, twin) in enumerate(zip(episodes, episode_twins(ENV, episodes))):
        assert twin.seed == TWIN_SEED + i != ep.seed and twin.env_kwargs == ep.env_kwargs
        mine, its = _params(ep), _params(twin)
        assert mine.keys() == its.keys()
        np.testing.assert_allclose([its[k] for k in mine], [mine[k] for k in mine], rtol=1e-12)


def test_each_episode_runs_the_candidate_best_on_its_twin(tmp_path):
    config = load_gap_config("grid")
    config = dataclasses.replace(config, candidates=config.candidates[:3])  # 3 tunings keep it short
    episodes = load_suite("quick").episodes[:3]
    picks, records = oracle_records(config, ENV, episodes, tmp_path, progress=False)
    twins = episode_twins(ENV, episodes)
    on_twins = {c.name: run_job(Job(ENV, Arm(c.name, law=dict(c.parameters)), twins)) for c in config.candidates}
    for i, (ep, pick, record) in enumerate(zip(episodes, picks, records)):
        best = min(on_twins, key=lambda c: (not on_twins[c][i]["stable"], on_twins[c][i]["force_error_rel"], c))
        assert pick == best
        law = next(c for c in config.candidates if c.name == pick).parameters
        assert record == run_job(Job(ENV, Arm(pick, law=dict(law)), (ep,)))[0]
