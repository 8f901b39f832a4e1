"""The physics the tasks need, each against an independent calculation (issue 17, item 2).

* the wall follows its schedule: after a stiffness switch the static press obeys ``F = k₂ d``,
  a wall the explicit step cannot hold ends the episode as diverged at the switch (the
  integrability check re-evaluated), a moving wall is where its schedule puts it;
* Coulomb friction: steady sliding gives ``F_t = -μ F_n sgn(v_t)`` and the F/T sensor reads it;
* an external force on the base: the 1-DOF base driven by a sine answers with the amplitude and
  phase of ``1 / (m_b s² + c_b s + k_b)``;
* a start in free space up to 5 cm from the wall.
"""

from __future__ import annotations

import cmath
import math

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.control.observation import FORCE_SCALE_N
from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.sim.wall import W_X, W_X_NOMINAL
from fsmm_gym.tasks.base import Task
from fsmm_gym.tasks.force_step import ContactTask
from fsmm_gym.tasks.parameters import PARAMETERS

BASELINE = "robust_force_fig4_7"
SWITCH_S = 1.5


class StiffnessSwitchTask(ContactTask):
    """The force step, with the wall's stiffness switched to ``new_stiffness`` at SWITCH_S."""

    channels = ("normal_force_target", "wall_stiffness")
    schedule_parameters = ("preload_force", "target_force", "wall_stiffness")
    new_stiffness = 2e5

    def schedules(self, times, p):
        k = np.where(times.start_s < SWITCH_S, p["wall_stiffness"], self.new_stiffness)
        return {**super().schedules(times, p), "wall_stiffness": k}


class UnintegrableSwitchTask(StiffnessSwitchTask):
    new_stiffness = 1e9  # (w h)² = 1e9 / 3.85 kg · (0.5 ms)² = 65 > 4


def _run(task, steps, seed=0, **kwargs):
    env = gym.make("FSMMContact-v0", task=task, controller=BASELINE, sensor_noise=False, **kwargs)
    obs, info = env.reset(seed=seed, options={"wall_stiffness": 2e4, "target_force": 25.0, "wall_damping": 0.0})
    infos = [info]
    for _ in range(steps):
        obs, _, terminated, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
        infos.append({**info, "obs": obs, "wall_x": float(env.unwrapped.core.walls[0, W_X]),
                      "wall_x_nominal": float(env.unwrapped.core.walls[0, W_X_NOMINAL])})
        if terminated:
            break
    return env, infos


def test_a_stiffness_switch_gives_the_new_static_law():
    _, infos = _run(StiffnessSwitchTask, 290)
    before = [i for i in infos[1:] if 1.2 < i["time_s"] < SWITCH_S]
    after = [i for i in infos[1:] if i["time_s"] > 2.5]
    for rows, k in ((before, 2e4), (after, 2e5)):
        for i in rows:  # the wall is undamped: F = k d exactly, whatever the tip's motion
            assert i["contact_force"] == pytest.approx(k * i["penetration"], rel=1e-9)
        assert np.mean([i["contact_force"] for i in rows]) == pytest.approx(25.0, rel=0.05)  # the law holds F*


def test_a_switch_to_a_wall_the_step_cannot_hold_ends_the_episode_there_as_diverged():
    _, infos = _run(UnintegrableSwitchTask, 300)
    last = infos[-1]
    assert last["diverged"] and SWITCH_S <= last["time_s"] <= SWITCH_S + 0.011


class MovingWallTask(ContactTask):
    channels = ("normal_force_target", "wall_position_offset")

    def schedules(self, times, p):
        return {**super().schedules(times, p),
                "wall_position_offset": 1e-3 * np.sin(2 * np.pi * 2.0 * times.start_s)}


def test_a_moving_wall_is_where_its_schedule_puts_it():
    _, infos = _run(MovingWallTask, 200)
    for i in infos[1:]:
        start = i["time_s"] - 1e-3  # the last tick's start
        assert i["wall_x"] - i["wall_x_nominal"] == pytest.approx(1e-3 * math.sin(2 * math.pi * 2.0 * start), abs=1e-12)
    # the force swings about that of the static wall, by less than the wall's own k_w · 1 mm (the arm
    # gives way) and more than the law's k_d · 1 mm (it cannot follow the wall exactly)
    _, static = _run(ContactTask, 200)
    swing = np.array([i["contact_force"] - s["contact_force"] for i, s in zip(infos[1:], static[1:]) if i["time_s"] > 1.5])
    k_w, k_d = 2e4, 1974.0  # the pinned wall, robust_force_fig4_7
    assert abs(swing.mean()) < 0.25 * k_w * 1e-3 and k_d * 1e-3 < np.abs(swing).max() < k_w * 1e-3


SLIDE_SPEED_M_S, MU = 0.05, 0.4


class SlideTask(ContactTask):
    """The force step, then the set-point slides along the wall at SLIDE_SPEED_M_S from 1.2 s."""

    channels = ("normal_force_target", "setpoint_tangential_offset")
    parameter_ranges = {"friction_coefficient": (PARAMETERS["friction_coefficient"], MU, "uniform", MU, MU)}

    def schedules(self, times, p):
        y = SLIDE_SPEED_M_S * np.clip(times.start_s - 1.2, 0.0, None)
        return {**super().schedules(times, p), "setpoint_tangential_offset": y}


def test_steady_sliding_gives_mu_times_the_normal_force_and_the_ft_sensor_reads_it():
    env, infos = _run(SlideTask, 290)
    core = env.unwrapped.core
    assert infos[0]["params"]["friction_coefficient"] == MU
    sliding = [i for i in infos[1:] if i["time_s"] > 1.8]
    # (the trace of the last step: tip Y and the tangential force at every tick)
    tip_y, ft, fn = core.trace_tip[0, :, 1], core.trace_tangential[0], core.trace_force[0]
    v = np.gradient(tip_y, env.unwrapped.control_dt)
    assert np.all(v > 10 * 1e-3)  # sliding, far above the 1 mm/s breakaway speed
    assert ft == pytest.approx(-MU * fn, rel=1e-12)
    for i in sliding:  # the F/T sensor's Y axis (exact readings): the friction on the tip
        fy = float(i["obs"][5]) * FORCE_SCALE_N
        assert fy == pytest.approx(-MU * i["contact_force"], rel=2e-3, abs=0.05)


class ShakenBaseTask(ContactTask):
    """No contact (the wall far away), a sine force on the base."""

    channels = ("normal_force_target", "base_force")
    amplitude_n, frequency_hz = 10.0, 6.0

    def schedules(self, times, p):
        force = np.zeros(times.start_s.shape + (self.model.task_dim,))
        force[..., 0] = self.amplitude_n * np.sin(2 * np.pi * self.frequency_hz * times.start_s)
        return {**super().schedules(times, p), "base_force": force}


@pytest.mark.parametrize("frequency_hz", [3.0, 20.0])  # below and above the 8 Hz base mode
def test_the_base_answers_a_sine_force_as_its_transfer_function_says(frequency_hz, monkeypatch):
    """Amplitude within 3 % and phase within 0.05 rad of the continuous transfer function: MuJoCo's
    Euler step at h = 0.5 ms with its implicitly integrated damping and the force held over each
    1 ms tick depart from it by up to 2.2 % and 0.034 rad here (measured)."""
    monkeypatch.setattr(ShakenBaseTask, "frequency_hz", frequency_hz)
    env = gym.make("FSMMContact1D-v0", task=ShakenBaseTask, sensor_noise=False, initial_gap_m=0.02, record_trace=True)
    _, info = env.reset(seed=0, options={"base_damping_ratio": 0.1, "base_natural_frequency_hz": 8.0})
    p = info["params"]
    accel = []
    for _ in range(300):
        _, _, terminated, _, step_info = env.step(np.zeros(1, np.float32))
        accel += [a[0] for a in step_info["trace"]["base_acceleration"]]
        assert not terminated and not step_info["in_contact"]
    t = np.arange(1, len(accel) + 1) * 1e-3
    w = 2 * np.pi * frequency_hz
    keep = t > 1.5  # the transient (time constant 1/(ζ ω_n) = 0.2 s) has gone
    # least squares of a = A sin(w t) + B cos(w t); the force of the tick ending at t is F0 sin(w (t - 1 ms))
    basis = np.stack([np.sin(w * t[keep]), np.cos(w * t[keep])], axis=1)
    (a_sin, a_cos), *_ = np.linalg.lstsq(basis, np.asarray(accel)[keep], rcond=None)
    measured = complex(a_sin, a_cos) * cmath.exp(1j * w * 1e-3)  # phasor relative to the force
    s = 1j * w
    # the end-effector rides on its free slide joint, so the base's springs carry the platform alone
    expected = ShakenBaseTask.amplitude_n * s**2 / (p["base_mass"] * s**2 + p["base_damping"] * s + p["base_stiffness"])
    assert abs(measured) == pytest.approx(abs(expected), rel=0.03)
    assert cmath.phase(measured / expected) == pytest.approx(0.0, abs=0.05)
    # and not vacuous: a base 30 % heavier and stiffer (the same mode) would be far off
    other = ShakenBaseTask.amplitude_n * s**2 / (1.3 * p["base_mass"] * s**2 + p["base_damping"] * s
                                                 + 1.3 * p["base_stiffness"])
    assert abs(abs(measured) / abs(other) - 1.0) > 0.1


@pytest.mark.parametrize("env_id", ["FSMMContact-v0", "FSMMContact1D-v0"])
def test_an_episode_can_start_in_free_space_up_to_5_cm_from_the_wall(env_id):
    env = gym.make(env_id, initial_gap_m=0.05, sensor_noise=False)
    _, info = env.reset(seed=0, options={"wall_position_offset": 0.0})
    assert env.unwrapped.physics.penetration == pytest.approx(-0.05, abs=1e-9)
    with pytest.raises(InvalidParameterError, match="initial_gap_m"):
        gym.make(env_id, initial_gap_m=0.06)


def test_a_task_class_must_state_the_target():
    class NoTarget(Task):
        channels = ("base_force",)

        def schedules(self, times, p):
            return {"base_force": np.zeros(times.start_s.shape + (2,))}

    with pytest.raises(InvalidParameterError, match="normal_force_target"):
        gym.make("FSMMContact-v0", task=NoTarget)

    class NoSchedules(Task):
        pass

    with pytest.raises(InvalidParameterError, match="must define schedules"):
        gym.make("FSMMContact-v0", task=NoSchedules)
