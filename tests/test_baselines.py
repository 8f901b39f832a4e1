"""The report's analytical controllers (fsmm_gym.baselines): filters, laws, envs, configs, errors."""

from __future__ import annotations

import copy
import math

import gymnasium as gym
import numpy as np
import pytest
from scipy import signal

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.baselines import (
    BASELINE_CONFIGS,
    AccelerationFeedbackImpedance,
    DiscreteFilter,
    ForceBasedImpedance,
    PositionBasedImpedance,
    RobustForceBasedImpedance,
    RobustPositionBasedImpedance,
    load_baseline,
)
from fsmm_gym.control.controller import Measurement
from fsmm_gym.errors import (
    ConfigFileError,
    ControllerMismatchError,
    ControllerNotBoundError,
    InvalidParameterError,
    UnknownParameterError,
)

ENV_1D, ENV_2DOF = "FSMMContact1D-v0", "FSMMContact-v0"
FIG45 = dict(m_d=50.0, b_d=439.8, k_d=1974.0)
FIG48 = dict(m_d=25.0, b_d=439.82, k_d=3947.8, b_s=560.3, k_s=25148.0)
FACTORIES = {
    "force": lambda: ForceBasedImpedance(**FIG45),
    "robust_force": lambda: RobustForceBasedImpedance(**FIG45),
    "accel": lambda: AccelerationFeedbackImpedance(**FIG45),
    "position": lambda: PositionBasedImpedance(**FIG48),
    "robust_position": lambda: RobustPositionBasedImpedance(**FIG48),
}
DT = 1e-3
FILTERS = {  # the transfer functions the baselines discretize
    "Q^-1": ((0.1, 1.0), (0.01, 1.0)),
    "G_s G_d": ((560.3, 25148.0), (25.0, 439.82, 3947.8)),
    "s^2 G_d": ((1.0, 0.0, 0.0), (25.0, 439.82, 3947.8)),
    "K/(s+a)^2": ((439.8, 1974.0), (1.0, 4.0, 4.0)),
    "order 3": (np.polymul((0.1, 1.0), (560.3, 25148.0)), np.polymul((0.01, 1.0), (25.0, 439.82, 3947.8))),
}


def _run(f: DiscreteFilter, u: np.ndarray) -> np.ndarray:
    return np.array([f.step(float(x)) for x in u])


# -- discretization ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", FILTERS)
def test_tustin_filter_matches_continuous_filter(name):
    num, den = FILTERS[name]
    f = DiscreteFilter(num, den, DT)
    t = np.arange(0.0, 2.0, DT)
    ramp = (1.0 - np.exp(-t / 0.05)) ** 2
    u = ramp * (np.sin(2 * np.pi * 3 * t) + 0.5 * np.sin(2 * np.pi * 17 * t) + 0.3)
    _, y_c, _ = signal.lsim((num, den), u, t)
    assert np.max(np.abs(_run(f, u) - y_c)) < 1e-3 * np.max(np.abs(y_c))  # measured 3e-7 .. 4e-4

    f.reset()
    _, step_c = signal.step((num, den), T=t)
    late = t >= 0.05  # Tustin sees the step as a ramp over the first period
    assert np.max(np.abs(_run(f, np.ones_like(t))[late] - step_c[late])) < 1e-2 * np.max(np.abs(step_c))

    w = np.logspace(-1, math.log10(2 * np.pi * 20), 40)  # up to 20 Hz, above the base modes
    _, h_d = signal.freqz(f.b, (1.0,) + f.a, worN=w * DT)
    _, h_c = signal.freqs(num, den, worN=w)
    assert np.max(np.abs(h_d - h_c) / np.abs(h_c)) < 5e-3  # Tustin warping: 0.13 % at 20 Hz

    dc = num[-1] / den[-1]
    assert f.dc_gain == pytest.approx(dc)
    assert sum(f.b) / (1.0 + sum(f.a)) == pytest.approx(dc, rel=1e-9, abs=1e-12)
    f.reset(2.0)  # steady state of a constant input: the output is dc * input from the first tick
    assert _run(f, np.full(50, 2.0)) == pytest.approx(np.full(50, 2.0 * dc), rel=1e-9, abs=1e-9)


def test_filter_rejects_improper_transfer_function():
    with pytest.raises(InvalidParameterError):
        DiscreteFilter((1.0, 0.0, 0.0), (1.0, 1.0), DT)
    with pytest.raises(InvalidParameterError):
        DiscreteFilter((1.0,), (1.0, 1.0), 0.0)


# -- laws, from Measurements only --------------------------------------------------------------
def _spec(env_id):
    return gym.make(env_id).unwrapped.rig_spec


def _measurements(spec, n=400, seed=0):
    rng = np.random.default_rng(seed)
    q0 = spec.observation_layout.joint_origin
    out = []
    for k in range(n):
        d = spec.task_dim
        out.append(Measurement(tuple(q + 1e-3 * rng.standard_normal() for q in q0),
                               tuple(0.01 * rng.standard_normal() for _ in q0),
                               tuple(-20.0 * (i == 0) + rng.standard_normal() for i in range(d)),
                               tuple(0.1 * rng.standard_normal() for _ in range(d)),
                               10.0 if k < n // 2 else 25.0))
    return out


@pytest.mark.parametrize("env_id", [ENV_1D, ENV_2DOF])
@pytest.mark.parametrize("kind", FACTORIES)
def test_command_depends_only_on_measurements_and_reset(kind, env_id):
    spec = _spec(env_id)
    ms = _measurements(spec)
    ctrl, other = FACTORIES[kind](), FACTORIES[kind]()
    ctrl.bind(spec)
    other.bind(spec)
    first = [ctrl.command(m) for m in ms]
    assert all(len(f) == spec.task_dim and all(math.isfinite(x) for x in f) for f in first)
    ctrl.reset()
    assert [ctrl.command(m) for m in ms] == first
    assert [other.command(m) for m in ms] == first
    clone = copy.deepcopy(ctrl)
    clone.reset()
    assert [clone.command(m) for m in ms[:50]] == first[:50]


@pytest.mark.parametrize("env_id", [ENV_1D, ENV_2DOF])
def test_force_based_law_is_eq_3_6(env_id):
    spec = _spec(env_id)
    ctrl = ForceBasedImpedance(**FIG45)
    ctrl.bind(spec)
    m = _measurements(spec, n=1)[0]
    x = np.array(spec.tip_position(m.joint_positions))
    v = spec.jacobian(m.joint_positions) @ np.array(m.joint_velocities)
    x0 = np.array(spec.contact_position)
    x0[0] = spec.nominal_wall_x + m.target_force / FIG45["k_d"]
    fe = np.array(m.force)
    mt = spec.task_space_inertia(m.joint_positions) / FIG45["m_d"]
    expected = (mt - np.eye(len(fe))) @ fe - mt @ (FIG45["b_d"] * v + FIG45["k_d"] * (x - x0))
    assert np.array(ctrl.command(m)) == pytest.approx(expected, rel=1e-9, abs=1e-9)


def test_q_switch_is_bumpless_and_position_law_statics():
    spec = _spec(ENV_1D)
    m = Measurement((0.001,), (0.0,), (-20.0,), (0.0,), 25.0)
    robust = RobustForceBasedImpedance(**FIG45, q_enable_time_s=0.1)
    plain = ForceBasedImpedance(**FIG45)
    for c in (robust, plain):
        c.bind(spec)
    out = [robust.command(m)[0] for _ in range(300)]  # constant input: no jump at tick 100
    assert out == pytest.approx([plain.command(m)[0]] * 300, rel=1e-12)
    pos = PositionBasedImpedance(**FIG48)  # static eq. 3.43: F = (k_s/k_d - 1) F_e + k_s (X_0 - X_m)
    pos.bind(spec)
    x0 = spec.nominal_wall_x + 25.0 / FIG48["k_d"]
    static = (FIG48["k_s"] / FIG48["k_d"] - 1.0) * -20.0 + FIG48["k_s"] * (x0 - spec.tip_position((0.001,))[0])
    assert [pos.command(m)[0] for _ in range(3)] == pytest.approx([static] * 3, rel=1e-9)


# -- in the envs -------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", [ENV_1D, ENV_2DOF])
@pytest.mark.parametrize("kind", FACTORIES)
def test_controller_runs_in_env(kind, env_id):
    env = gym.make(env_id, controller=FACTORIES[kind]())
    obs, _ = env.reset(seed=3)
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        assert np.all(np.isfinite(obs)) and math.isfinite(reward)
        if terminated or truncated:
            obs, _ = env.reset()


@pytest.mark.parametrize("name", BASELINE_CONFIGS)
def test_shipped_configs_bind_to_their_env(name):
    env_id = ENV_1D if name.endswith("_1d") else ENV_2DOF
    env = gym.make(env_id, controller=load_baseline(name))
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    wrong = ENV_2DOF if env_id == ENV_1D else ENV_1D
    with pytest.raises(ControllerMismatchError):
        gym.make(wrong, controller=load_baseline(name))


def _static_env(controller, **kw):
    env = gym.make(ENV_1D, controller=controller, randomize=False, sensor_noise=False, **kw)
    env.reset(seed=0, options={"wall_stiffness": 1e6, "wall_position_offset": 0.0})
    return env


def _contact_forces(env, steps):
    forces = []
    for _ in range(steps):
        _, _, terminated, _, info = env.step(np.zeros(1, dtype=np.float32))
        assert not terminated
        forces.append(info["contact_force"])
    return np.array(forces)


@pytest.mark.parametrize("name", ["robust_force_1d", "robust_position_1d"])
def test_static_contact_force_is_the_series_spring_prediction(name):
    """Steady force = F* / (1 + k_d/k_w + k_d/k_b): three springs in series.

    X_0 = wall + F*/k_d, and the set-point is held relative to the base, whose spring k_b
    yields under the contact force. The brief's two-spring figure F* k_w/(k_w + k_d) leaves
    k_b out; in the 1-D env k_d/k_b = 1974/37500 = 5 %, so it is checked only loosely.
    """
    ctrl = load_baseline(name)
    env = _static_env(ctrl)
    p = env.unwrapped.params
    forces = _contact_forces(env, 300)[-50:]  # the last 0.5 s of 3 s; the step is at 1 s
    k_d, k_w, k_b, target = ctrl.k_d, p["wall_stiffness"], p["base_stiffness"], p["target_force"]
    assert np.ptp(forces) < 0.01 * target
    assert forces.mean() == pytest.approx(target / (1.0 + k_d / k_w + k_d / k_b), rel=0.01)
    assert forces.mean() == pytest.approx(target * k_w / (k_w + k_d), rel=0.12)


def test_plain_force_based_chatters_on_a_stiff_wall_and_q_fixes_it():
    """The report's finding (Figs 4.5-4.7), reproduced in the 1-D env at k_w = 1e6 N/m."""
    plain = _contact_forces(_static_env(load_baseline("force_1d")), 300)[-100:]
    robust = _contact_forces(_static_env(load_baseline("robust_force_1d")), 300)[-100:]
    assert plain.std() > 5.0 and robust.std() < 0.1


@pytest.mark.parametrize("env_id", [ENV_1D, ENV_2DOF])
def test_predict_matches_in_loop_use(env_id):
    kw = dict(randomize=False, sensor_noise=False, agent_frequency_hz=1000.0, max_command_force=500.0,
              max_episode_steps=1300)
    opts = {"wall_stiffness": 1e5}
    inner = gym.make(env_id, controller=RobustForceBasedImpedance(**FIG45), **kw)
    inner.reset(seed=0, options=opts)
    policy_env = gym.make(env_id, **kw)
    obs, _ = policy_env.reset(seed=0, options=opts)
    policy = RobustForceBasedImpedance(**FIG45)
    policy.bind(policy_env.unwrapped.rig_spec)
    zero = np.zeros(inner.action_space.shape, dtype=np.float32)
    f_inner, f_policy = [], []
    for k in range(1300):  # across the force step at t = 1 s
        action, _ = policy.predict(obs, episode_start=k == 0)
        assert action.dtype == np.float32 and np.all(np.abs(action) <= 1.0)
        obs, *_, info = policy_env.step(action)
        f_policy.append(info["contact_force"])
        f_inner.append(inner.step(zero)[-1]["contact_force"])
    assert np.max(np.abs(np.array(f_policy) - f_inner)) < 1e-4 * max(f_inner)  # float32 obs: ~1e-6 N
    assert np.mean(f_inner[-100:]) > 20.0


# -- errors ------------------------------------------------------------------------------------
@pytest.mark.parametrize("cls, kwargs, field", [
    (RobustForceBasedImpedance, dict(FIG45, tau1=0.1, tau2=0.1), "tau1"),
    (RobustForceBasedImpedance, dict(FIG45, tau1=0.2, tau2=0.1), "tau1"),
    (RobustForceBasedImpedance, dict(FIG45, tau1=0.0), "tau1"),
    (RobustForceBasedImpedance, dict(FIG45, q_enable_time_s=-1.0), "q_enable_time_s"),
    (ForceBasedImpedance, dict(FIG45, m_d=0.0), "m_d"),
    (ForceBasedImpedance, dict(FIG45, m_d=-5.0), "m_d"),
    (ForceBasedImpedance, dict(FIG45, b_d=-1.0), "b_d"),
    (ForceBasedImpedance, dict(FIG45, k_d=0.0), "k_d"),
    (ForceBasedImpedance, dict(FIG45, k_d=float("nan")), "k_d"),
    (ForceBasedImpedance, dict(FIG45, m_d=True), "m_d"),
    (ForceBasedImpedance, dict(FIG45, task_dim=3), "task_dim"),
    (AccelerationFeedbackImpedance, dict(FIG45, a=0.0), "a"),
    (PositionBasedImpedance, dict(FIG48, b_s=-560.3), "b_s"),
    (PositionBasedImpedance, dict(FIG48, k_s=-1.0), "k_s"),
    (RobustPositionBasedImpedance, dict(FIG48, tau1=0.1, tau2=0.01), "tau1"),
])
def test_bad_parameters_raise_named_errors(cls, kwargs, field):
    with pytest.raises(InvalidParameterError) as info:
        cls(**kwargs)
    assert info.value.name == field


def test_mismatched_use_raises():
    with pytest.raises(ControllerMismatchError):
        gym.make(ENV_2DOF, controller=ForceBasedImpedance(**FIG45, task_dim=1))
    with pytest.raises(ControllerMismatchError):
        gym.make(ENV_1D, controller=PositionBasedImpedance(**FIG48, task_dim=2))
    ctrl = ForceBasedImpedance(**FIG45)
    with pytest.raises(ControllerNotBoundError):
        ctrl.command(Measurement((0.0,), (0.0,), (0.0,), (0.0,), 10.0))
    env = gym.make(ENV_1D)  # agent at 100 Hz: one action per 10 control ticks
    obs, _ = env.reset(seed=0)
    ctrl.bind(env.unwrapped.rig_spec)
    with pytest.raises(ControllerMismatchError, match="agent_frequency_hz"):
        ctrl.predict(obs)
    fast = gym.make(ENV_1D, agent_frequency_hz=1000.0)
    obs, _ = fast.reset(seed=0)
    ctrl.bind(fast.unwrapped.rig_spec)
    with pytest.raises(ControllerMismatchError):
        ctrl.predict(np.stack([obs, obs]))
    assert ctrl.predict(obs[None, :])[0].shape == (1, 1)
    # (an env no longer runs the controller object itself but its law, with its own state:
    # using one object inside an env and for predict is no misuse; tests/test_core.py)


def test_config_errors_name_file_and_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("controller: force_based\nparameters: {m_d: 50.0, b_d: 439.8, k_d: 1974.0, zeta: 0.7}\n")
    with pytest.raises(ConfigFileError) as info:
        load_baseline(bad)
    assert info.value.field == "parameters.zeta" and str(bad) in str(info.value)
    bad.write_text("controller: force_based\ngains: {}\n")
    with pytest.raises(ConfigFileError, match="'gains'"):
        load_baseline(str(bad))
    bad.write_text("controller: pid\nparameters: {}\n")
    with pytest.raises(ConfigFileError, match="'controller'"):
        load_baseline(bad)
    bad.write_text("controller: robust_force_based\nparameters: {m_d: 50.0, b_d: 439.8, k_d: 1974.0, tau1: 0.1}\n")
    with pytest.raises(ConfigFileError) as info:
        load_baseline(bad)
    assert info.value.field == "parameters.tau1"
    with pytest.raises(UnknownParameterError):
        load_baseline("no_such_baseline")
    good = load_baseline("robust_force_fig4_7")
    assert isinstance(good, RobustForceBasedImpedance)
    assert good.parameters() == dict(FIG45, tau1=0.01, tau2=0.1, q_enable_time_s=0.0, task_dim=2)
