"""Where the residual enters, the energy tank and the low-pass on it (issue 12 ablations), against independent
calculations: the tank's work accounting, the DC gain of Q⁻¹, a first-order lag's step response, named errors."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines import load_baseline
from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.control.passivity import tank_step


def test_the_tank_never_lets_the_residual_inject_more_than_its_capacity():
    """Over every prefix of a random run, the work the scaled residual does (Σ r·v dt) <= E_max."""
    rng = np.random.default_rng(0)
    capacity, dt, level, work = 0.05, 1e-3, 1.0, 0.0
    for _ in range(20000):
        r, v = rng.normal(5, 10, 2), rng.normal(0.02, 0.05, 2)  # biased: the residual mostly injects
        level = tank_step(capacity, dt, level, r, v, 2)
        work += float(r @ v) * dt
        assert work <= capacity + 1e-12
        assert 0.0 <= level <= 1.0
    assert level < 0.2  # the biased residual keeps it nearly empty


def test_a_dissipating_residual_refills_the_tank_up_to_its_capacity():
    r, v = np.array([5.0]), np.array([-0.1])  # r · v < 0: the residual brakes
    level = tank_step(1.0, 1e-3, 0.5, r, v, 1)
    assert level == pytest.approx(0.5 + 5.0 * 0.1 * 1e-3) and r[0] == 5.0
    assert tank_step(1.0, 1.0, 0.99, r, v, 1) == 1.0


@pytest.mark.parametrize("corner_hz", [20.0, 40.0, 80.0])
def test_the_residual_low_pass_is_a_first_order_lag_at_its_corner(corner_hz):
    """``residual_lowpass_hz`` (round nine's base-shaker row): a held action reaches the applied force as the continuous
    first-order lag 1/(1 + s/(2π f_c)) does, 1 - exp(-2π f_c t) at the end of each 10 ms step, and decays
    as exp(-2π f_c t) once the action is 0 (no inner law: the command is the applied residual)."""
    held = gym.make("FSMMContact-v0", sensor_noise=False)
    held.reset(seed=0)
    action = np.array([0.6, -0.3], np.float32)
    full = np.array(held.step(action)[4]["commanded_force"])  # applied as held, at once
    env = gym.make("FSMMContact-v0", sensor_noise=False, residual_lowpass_hz=corner_hz)
    env.reset(seed=0)
    step_s = env.unwrapped.dt  # the agent step, s (10 control ticks)
    for k in range(1, 4):
        applied = np.array(env.step(action)[4]["commanded_force"])
        np.testing.assert_allclose(applied, full * -math.expm1(-2 * math.pi * corner_hz * k * step_s), rtol=1e-9)
    for k in range(1, 3):
        decayed = np.array(env.step(np.zeros(2, np.float32))[4]["commanded_force"])
        np.testing.assert_allclose(decayed, applied * math.exp(-2 * math.pi * corner_hz * k * step_s), rtol=1e-9)


def _rollout(action, steps=300, **kwargs):
    env = gym.make("FSMMContact1D-v0", controller=load_baseline("robust_force_1d"), sensor_noise=False,
                   randomize=False, record_trace=True, **kwargs)
    obs, _ = env.reset(seed=0, options={"wall_stiffness": 3e4})
    forces = []
    for i in range(steps):
        obs, _, terminated, _, info = env.step(action(i))
        assert not terminated
        forces += info["trace"]["contact_force"]
    return np.asarray(forces), obs


def test_a_large_tank_changes_nothing_and_a_small_one_is_drained_by_a_pumping_residual():
    def pumping(i):
        return np.array([1.0 if (i // 2) % 2 else -1.0], np.float32)  # +-20 N square wave at 25 Hz
    plain, obs_plain = _rollout(pumping)
    large, obs_large = _rollout(pumping, residual_energy_tank_j=1e9)
    np.testing.assert_array_equal(large, plain)
    assert obs_large.shape == (obs_plain.shape[0] + 1,) and obs_large[-1] > 0.99
    small, obs_small = _rollout(pumping, residual_energy_tank_j=1e-3)
    assert obs_small[-1] < 0.5 and np.isfinite(small).all()
    assert not np.array_equal(small, plain)  # the tank cut the injecting half-cycles


def test_a_constant_residual_in_front_of_q_inverse_has_the_same_static_effect():
    """Q⁻¹ has DC gain 1: a residual stepped to 5 N at 1.5 s shifts the settled force equally at either
    entry; in front of Q⁻¹ = (0.1 s + 1)/(0.01 s + 1) the step reaches the contact through the lead."""
    def push(i):
        return np.array([0.25 if i >= 150 else 0.0], np.float32)
    after, _ = _rollout(push)
    before, _ = _rollout(push, residual_entry="before_lag_inverse")
    np.testing.assert_array_equal(before[:1500], after[:1500])
    assert before[-1] == pytest.approx(after[-1], rel=2e-3)
    jump = slice(1500, 1600)
    assert np.max(np.abs(before[jump] - after[jump])) > 0.5  # the transient differs


@pytest.mark.parametrize("kwargs, name", [
    ({"residual_entry": "inside"}, "residual_entry"),
    ({"residual_entry": "before_lag_inverse", "controller": "force_fig4_5"}, "residual_entry"),
    ({"residual_entry": "before_lag_inverse", "controller": None}, "residual_entry"),
    ({"residual_energy_tank_j": 0.0}, "residual_energy_tank_j"),
    ({"residual_energy_tank_j": 0.1, "controller": None}, "residual_energy_tank_j"),
    ({"residual_energy_tank_j": 0.1, "residual_entry": "before_lag_inverse"}, "residual_energy_tank_j"),
    ({"residual_energy_tank_j": 0.1, "action_mode": "variable_impedance"}, "residual_energy_tank_j"),
])
def test_bad_residual_options_raise_named_errors(kwargs, name):
    kwargs = {"controller": "robust_force_fig4_7", **kwargs}
    if kwargs["controller"] is not None:
        kwargs["controller"] = load_baseline(kwargs["controller"])
    with pytest.raises(InvalidParameterError) as caught:
        gym.make("FSMMContact-v0", **kwargs)
    assert name in str(caught.value)
