"""Bad input gets a named exception (fsmm_gym.errors) whose message names the culprit, and
leaves the env usable."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym
from fsmm_gym.errors import (
    ConfigFileError,
    ConflictingParametersError,
    FSMMError,
    InvalidActionError,
    InvalidParameterError,
    UnknownParameterError,
)
from fsmm_gym.tasks.randomization import ParameterSpace

SHIPPED = Path(__file__).resolve().parents[1] / "configs" / "randomization" / "fsmm_contact_v0.yaml"


@pytest.fixture(params=fsmm_gym.ENV_IDS)
def env(request):
    e = gym.make(request.param).unwrapped
    e.reset(seed=0)
    return e


# -- reset options ------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["wall_stiffness", "base_stiffness", "base_mass"])
def test_negative_stiffness_or_mass_option(env, name):
    with pytest.raises(InvalidParameterError, match=name) as exc:
        env.reset(options={name: -1000.0})
    assert exc.value.name == name and exc.value.value == -1000.0


def test_unknown_option(env):
    with pytest.raises(UnknownParameterError, match="wall_stifness"):
        env.reset(options={"wall_stifness": 1e4})


def test_1d_only_option_rejected_by_rig():
    e = gym.make("FSMMContact-v0").unwrapped
    with pytest.raises(UnknownParameterError, match="ee_mass"):
        e.reset(options={"ee_mass": 5.0})


@pytest.mark.parametrize("value", [math.nan, math.inf, "heavy", None])
def test_non_finite_or_non_numeric_option(env, value):
    with pytest.raises(InvalidParameterError, match="base_mass"):
        env.reset(options={"base_mass": value})


def test_conflicting_pins(env):
    with pytest.raises(ConflictingParametersError, match="base_stiffness") as exc:
        env.reset(options={"base_stiffness": 4e4, "base_natural_frequency_hz": 7.0})
    assert "base_natural_frequency_hz" in str(exc.value)
    with pytest.raises(ConflictingParametersError, match="wall_damping_ratio"):
        env.reset(options={"wall_damping": 10.0, "wall_damping_ratio": 0.1})


# -- randomization overrides --------------------------------------------------------------
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_randomization_override_low_above_high(env_id):
    with pytest.raises(InvalidParameterError, match="base_mass") as exc:
        gym.make(env_id, randomization={"base_mass": {"low": 20.0, "high": 10.0}})
    assert "low" in str(exc.value) and "randomization" in str(exc.value)
    # the shipped file is fine: the message must not blame it
    assert not isinstance(exc.value, ConfigFileError)


def test_randomization_override_unknown_entry_and_field():
    with pytest.raises(UnknownParameterError, match="base_masss"):
        gym.make("FSMMContact-v0", randomization={"base_masss": {"low": 1.0}})
    with pytest.raises(UnknownParameterError, match="lo"):
        gym.make("FSMMContact-v0", randomization={"base_mass": {"lo": 1.0}})


def test_randomization_override_bad_distribution():
    with pytest.raises(InvalidParameterError, match="wall_stiffness"):
        gym.make("FSMMContact-v0", randomization={"wall_stiffness": {"distribution": "gaussian"}})


# -- actions ------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_action(env, bad):
    a = np.zeros(env.action_space.shape, dtype=np.float32)
    a[0] = bad
    with pytest.raises(InvalidActionError, match="NaN or inf"):
        env.step(a)


@pytest.mark.parametrize("shape", [(3,), (1, 2), ()])
def test_wrong_action_shape(env, shape):
    with pytest.raises(InvalidActionError, match="shape"):
        env.step(np.zeros(shape, dtype=np.float32))


# -- constructor --------------------------------------------------------------------------
@pytest.mark.parametrize(("kwargs", "name"), [
    ({"agent_frequency_hz": 300.0}, "agent_frequency_hz"),  # 1000 Hz / 300 Hz is not an integer
    ({"agent_frequency_hz": 2000.0}, "agent_frequency_hz"),  # faster than the control loop
    ({"physics_timestep_s": 0.001}, "physics_timestep_s"),  # > 0.5 ms
    ({"physics_timestep_s": 0.0003}, "physics_timestep_s"),  # does not divide 1 ms
    ({"residual_scale": -5.0}, "residual_scale"),
    ({"max_command_force": math.nan}, "max_command_force"),
    ({"initial_gap_m": 0.5}, "initial_gap_m"),
    ({"force_weight": -1.0}, "force_weight"),
])
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_invalid_constructor_kwargs(env_id, kwargs, name):
    with pytest.raises(InvalidParameterError, match=name) as exc:
        gym.make(env_id, **kwargs)
    assert exc.value.name == name


# -- randomization YAML files -------------------------------------------------------------
MALFORMED = [
    # (how the shipped file is broken, the field the error must name)
    (lambda t: t.replace("high: 1.0e6}", "high: 1.0e2}"), "wall_stiffness"),  # low > high
    (lambda t: t.replace("distribution: loguniform", "distribution: gaussian"), "wall_stiffness"),
    (lambda t: t.replace("nominal: 11.97,", "nominal: heavy,"), "base_mass"),
    (lambda t: t.replace("{nominal: 7.0,", "{nominal: 7.0, mode: 3,"), "base_natural_frequency_hz.mode"),
    (lambda t: t.replace("target_force:  ", "target_forse:  "), "target_forse"),
    (lambda t: t.replace("low: 0.0,    high: 0.1}     # -, relative", "low: 0.0}     # -, relative"), "wall_damping_ratio"),
    (lambda t: t.replace("low: 9.6,", "low: -9.6,"), "base_mass"),
]


@pytest.mark.parametrize(("corrupt", "field"), MALFORMED)
def test_malformed_randomization_yaml(tmp_path, corrupt, field):
    text = SHIPPED.read_text()
    bad = corrupt(text)
    assert bad != text, "the corruption did not apply: the shipped file changed"
    path = tmp_path / "broken.yaml"
    path.write_text(bad)
    with pytest.raises(ConfigFileError) as exc:
        ParameterSpace.from_yaml(path)
    assert str(path) in str(exc.value) and field in str(exc.value)
    assert exc.value.path == str(path)


@pytest.mark.parametrize("content", ["", "- a\n- b\n", "wall_stiffness: {nominal: 1.0e5\n"])
def test_unreadable_randomization_yaml(tmp_path, content):
    path = tmp_path / "broken.yaml"
    path.write_text(content)
    with pytest.raises(ConfigFileError, match="broken.yaml"):
        ParameterSpace.from_yaml(path)
    with pytest.raises(ConfigFileError, match="file not found"):
        ParameterSpace.from_yaml(tmp_path / "missing.yaml")


def test_shipped_yaml_loads():
    space = ParameterSpace.from_yaml(SHIPPED)
    assert space.ranges["base_mass"].nominal == 11.97


# -- the env keeps working after an error --------------------------------------------------
def test_env_usable_after_errors(env):
    """Rejected calls change nothing: after them the episode continues exactly as an
    untouched copy does, and reset/step work."""
    push = np.zeros(env.action_space.shape, dtype=np.float32)
    push[0] = 0.3
    env.step(push)
    twin = copy.deepcopy(env)
    bad_calls = [
        lambda: env.step(np.full(env.action_space.shape, np.nan, dtype=np.float32)),
        lambda: env.step(np.zeros(5, dtype=np.float32)),
        lambda: env.reset(options={"wall_stiffness": -1.0}),
        lambda: env.reset(options={"nope": 1.0}),
        lambda: env.reset(options={"base_stiffness": 4e4, "base_natural_frequency_hz": 7.0}),
    ]
    for call in bad_calls:
        with pytest.raises(FSMMError):
            call()
    for _ in range(5):
        a, b = env.step(push), twin.step(push)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
    obs, info = env.reset(seed=1, options={"wall_stiffness": 2e4})
    assert info["params"]["wall_stiffness"] == 2e4
    obs, reward, terminated, truncated, _ = env.step(push)
    assert np.all(np.isfinite(obs)) and math.isfinite(reward) and not terminated


def test_errors_are_standard_exception_types():
    """Callers that catch ValueError / KeyError still catch ours."""
    assert issubclass(InvalidParameterError, ValueError) and issubclass(InvalidActionError, ValueError)
    assert issubclass(UnknownParameterError, KeyError) and issubclass(ConfigFileError, ValueError)


@pytest.mark.parametrize("value", [True, np.bool_(False), 10**400, 1j])
def test_bool_huge_or_complex_option_is_named(env, value):
    with pytest.raises(InvalidParameterError, match="wall_stiffness"):
        env.reset(options={"wall_stiffness": value})


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
@pytest.mark.parametrize("value", [10**400, True])
def test_bool_or_huge_randomization_bound_is_named(env_id, value):
    with pytest.raises(InvalidParameterError, match="wall_stiffness"):
        gym.make(env_id, randomization={"wall_stiffness": {"high": value}})


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_a_refused_first_reset_leaves_the_made_env_usable(env_id):
    env = gym.make(env_id)
    with pytest.raises(InvalidParameterError):
        env.reset(options={"wall_stiffness": -1.0})
    env.reset(seed=0)
    env.step(env.action_space.sample())
