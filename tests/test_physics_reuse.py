"""A core built from released physics slots runs every episode to the same bits as fresh slots
(``BatchedCore.release``), and the leaderboard's pool pieces cover a member's episodes once, in order."""

from __future__ import annotations

import numpy as np

import fsmm_gym  # noqa: F401
from fsmm_gym.batch import core as core_module
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.runner import even_pieces
from fsmm_gym.evaluation.suites import load_suite


def _traces(env_id: str, entry_name: str, episodes):
    entry = load_entry(entry_name).for_task(env_id)
    env = entry.make_env(env_id)
    policy = entry.make_policy(env, "single")
    env.close()
    return lockstep_rollouts(env_id, entry.env_config(), episodes, policy)


def test_released_slots_give_the_same_episodes_as_new_ones():
    core_module._SPARE_PHYSICS.clear()
    first = load_suite("layered_wall/quick").episodes[:4]  # a layered wall leaves its slots in contact
    _traces("FSMMLayeredWall-v0", "robust_force_tuned", first)
    episodes = load_suite("quick").episodes[:6]
    assert sum(map(len, core_module._SPARE_PHYSICS.values())) >= 4  # these episodes take released slots
    reused = _traces("FSMMContact-v0", "robust_force_fig4_7", episodes)
    core_module._SPARE_PHYSICS.clear()
    fresh = _traces("FSMMContact-v0", "robust_force_fig4_7", episodes)
    for (p1, t1), (p2, t2) in zip(reused, fresh):
        assert p1 == p2
        np.testing.assert_array_equal(t1.contact_force, t2.contact_force)
        np.testing.assert_array_equal(t1.base_acceleration, t2.base_acceleration)


def test_even_pieces_cover_the_items_in_order_within_the_bound():
    for n in (0, 1, 127, 128, 129, 426, 1000):
        items = list(range(n))
        pieces = even_pieces(items, 128)
        assert [x for p in pieces for x in p] == items
        assert all(len(p) <= 128 for p in pieces)
        if n:
            assert len(pieces) == -(-n // 128) and max(map(len, pieces)) - min(map(len, pieces)) <= 1


def test_a_slot_reset_after_another_episode_starts_as_a_fresh_one():
    """The patches' and waves' origin (the tip's Y at reset) is set before the reset reads the first
    contact force: a wavy, patchy wall's episode is the same on a fresh slot and after another one."""
    import gymnasium as gym

    def run(env, seed):
        obs, _ = env.reset(seed=seed)
        rows = [obs]
        for _ in range(30):
            rows.append(env.step(np.zeros(env.action_space.shape, np.float32))[0])
        return np.array(rows)

    used = gym.make("FSMMSurfaceFollow-v0", controller="robust_force_fig4_7")
    run(used, 300003)  # leaves the slot where another episode ended
    again = run(used, 300004)  # one that starts pressing on a wave (the gate's training episode 4)
    fresh = run(gym.make("FSMMSurfaceFollow-v0", controller="robust_force_fig4_7"), 300004)
    np.testing.assert_array_equal(again, fresh)
