"""Named baseline parameter sets: ``configs/baselines/<name>.yaml`` -> a controller.

A file holds::

    controller: robust_force_based      # one of CONTROLLER_TYPES
    description: free text (optional)
    parameters: {m_d: 50.0, b_d: 439.8, k_d: 1974.0, tau1: 0.01, tau2: 0.1}

Unknown keys, a wrong controller name or a parameter out of its domain raise
``ConfigFileError`` naming the file and the field.
"""

from __future__ import annotations

from pathlib import Path

from fsmm_gym.config import check_keys, config_path, is_config_name, load_yaml, resolve_config
from fsmm_gym.errors import ConfigFileError, InvalidParameterError, UnknownParameterError

from .base import ImpedanceBaseline, register_shipped_configs
from .force_based import AccelerationFeedbackImpedance, ForceBasedImpedance, RobustForceBasedImpedance
from .position_based import PositionBasedImpedance, RobustPositionBasedImpedance

CONTROLLER_TYPES: dict[str, type[ImpedanceBaseline]] = {
    "force_based": ForceBasedImpedance,
    "robust_force_based": RobustForceBasedImpedance,
    "acceleration_feedback": AccelerationFeedbackImpedance,
    "position_based": PositionBasedImpedance,
    "robust_position_based": RobustPositionBasedImpedance,
}
TOP_LEVEL_KEYS = {"controller", "description", "parameters"}


def _config_dir() -> Path:
    return config_path("baselines")


def _shipped_names() -> tuple[str, ...]:
    return tuple(sorted(p.stem for p in _config_dir().glob("*.yaml")))


BASELINE_CONFIGS = _shipped_names()


def load_baseline(name_or_path: str | Path) -> ImpedanceBaseline:
    """Build the controller of a shipped config name (e.g. ``"robust_force_fig4_7"``) or a YAML path
    (``configs/baselines/<file>`` from any folder too: ``fsmm_gym.config.resolve_config``).

    Raises:
        UnknownParameterError: For a name that is neither a shipped config nor a file.
        ConfigFileError: For a malformed file, naming the file and the field.
    """
    text = str(name_or_path)
    if is_config_name(text) and text not in BASELINE_CONFIGS:
        raise UnknownParameterError(text, BASELINE_CONFIGS, where="baseline config")
    path = resolve_config(text, "baselines")
    data = load_yaml(path)
    where = str(path)
    check_keys(data, TOP_LEVEL_KEYS, where)
    kind = data.get("controller")
    if kind not in CONTROLLER_TYPES:
        raise ConfigFileError(where, "controller", f"got {kind!r}; expected one of {', '.join(CONTROLLER_TYPES)}")
    params = data.get("parameters", {})
    if not isinstance(params, dict):
        raise ConfigFileError(where, "parameters", f"expected a mapping, got {type(params).__name__}")
    cls = CONTROLLER_TYPES[kind]
    check_keys(params, set(cls.parameter_names()), where, "parameters")
    try:
        return cls(**params)
    except InvalidParameterError as exc:
        raise ConfigFileError(where, f"parameters.{exc.name}", f"{exc.value!r} {exc.reason}") from exc
    except TypeError as exc:  # a required parameter is missing
        raise ConfigFileError(where, "parameters", str(exc)) from exc


def configs_for(controller: ImpedanceBaseline, task_dim: int) -> tuple[str, ...]:
    """The shipped configs of ``controller``'s law (same class) pinned to ``task_dim``.

    Those whose parameters equal ``controller``'s but for ``task_dim`` if any (the 1-D twin
    of a 2-D config, and back), else every such config of the law, by name.
    """
    def law_parameters(c: ImpedanceBaseline) -> dict:
        return {k: v for k, v in c.parameters().items() if k != "task_dim"}

    candidates = {name: c for name in BASELINE_CONFIGS
                  if type(c := load_baseline(name)) is type(controller) and c.task_dim == task_dim}
    twins = [name for name, c in candidates.items() if law_parameters(c) == law_parameters(controller)]
    return tuple(twins or candidates)


register_shipped_configs(configs_for)
