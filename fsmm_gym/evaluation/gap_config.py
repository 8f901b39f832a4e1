"""The adaptation-gap gate's configuration (``configs/gap/grid.yaml``): candidates, protocol, gate.

A candidate is one tuning of the robust force-based law (``RobustForceBasedImpedance``, report
eq. 3.35) made from the ``base`` config by the grid's three axes:

* ``k_d``: the set-point stiffness, N/m;
* ``bandwidth_scale`` ``s``: ``m_d -> m_d / s^2``, ``b_d -> b_d / s`` (natural frequency times s,
  damping ratio kept, on a wall as on the set-point spring);
* ``q_corner_scale`` ``c``: ``tau1 -> c tau1``, ``tau2 -> c tau2`` (Q's corners 1/c as fast).

``include`` adds ``configs/baselines`` laws as they are. Every candidate must lie where the
project's stability analysis calls the law stable: no unstable wall within ``stability_check``'s
band on the sampled linear model of the nominal rig (``check_stability``, run before any episode).
Every mistake is a ``ConfigFileError`` naming the file and the field.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fsmm_gym.config import check_keys, check_name, config_path, is_config_name, load_yaml, resolve_config
from fsmm_gym.errors import ConfigFileError, FSMMError, UnknownParameterError

_KEYS = {"name", "description", "base", "grid", "include", "stability_check", "protocol", "gate", "reference_entries"}
GRID_AXES = ("k_d", "bandwidth_scale", "q_corner_scale")
_PROTOCOL_KEYS = ("train_episodes", "eval_episodes", "train_seed", "eval_seed", "twin_seed")
_GATE_KEYS = ("rel_gap_ci_low_min", "near_perfect_iqm", "solved_iqm", "oracle_stability_min")
MAX_CANDIDATES = 64
LAW = "robust_force_based"


@dataclass(frozen=True)
class Candidate:
    """One tuning: a name and the ``RobustForceBasedImpedance`` keyword arguments."""

    name: str
    parameters: dict[str, Any]

    def controller(self):
        from fsmm_gym.baselines import RobustForceBasedImpedance

        return RobustForceBasedImpedance(**self.parameters)


@dataclass(frozen=True)
class Protocol:
    """Episode counts per task and the first seed of each episode set (episode i: seed + i)."""

    train_episodes: int
    eval_episodes: int
    train_seed: int
    eval_seed: int
    twin_seed: int

    def seed_ranges(self) -> dict[str, range]:
        return {"train": range(self.train_seed, self.train_seed + self.train_episodes),
                "eval": range(self.eval_seed, self.eval_seed + self.eval_episodes),
                "twin": range(self.twin_seed, self.twin_seed + self.eval_episodes)}

    def overlap(self) -> str | None:
        """Two episode sets whose seeds overlap, as text, or None."""
        ranges = self.seed_ranges()
        for (a, ra), (b, rb) in itertools.combinations(ranges.items(), 2):
            if ra.start < rb.stop and rb.start < ra.stop:
                return f"{a} seeds {ra.start}-{ra.stop - 1} overlap {b} seeds {rb.start}-{rb.stop - 1}"
        return None


@dataclass(frozen=True)
class Gate:
    rel_gap_ci_low_min: float
    near_perfect_iqm: float
    solved_iqm: float
    oracle_stability_min: float


@dataclass(frozen=True)
class GapConfig:
    name: str
    description: str
    source: str
    candidates: tuple[Candidate, ...]
    protocol: Protocol
    gate: Gate
    reference_entries: tuple[str, ...]  # configs/entries names or resolved paths
    stability_check: dict[str, Any] | None = None  # {env_id, walls_n_per_m}
    grid: dict[str, list[float]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description, "source": self.source, "grid": self.grid,
                "candidates": [{"name": c.name, **c.parameters} for c in self.candidates],
                "protocol": vars(self.protocol), "gate": vars(self.gate),
                "reference_entries": [_shown(r) for r in self.reference_entries], "stability_check": self.stability_check}


def _number(value: Any, src: str, where: str, *, positive: bool = True) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or (positive and value <= 0):
        raise ConfigFileError(src, where, f"expected a finite number{' > 0' if positive else ''}, got {value!r}")
    return float(value)


def _integer(value: Any, low: int, src: str, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigFileError(src, where, f"expected an integer >= {low}, got {value!r}")
    return value


def _base_law(name: Any, src: str, where: str):
    """The ``RobustForceBasedImpedance`` of a configs/baselines name or path."""
    from fsmm_gym.baselines import RobustForceBasedImpedance, load_baseline

    if not isinstance(name, str) or not name:
        raise ConfigFileError(src, where, f"expected a configs/baselines name, got {name!r}")
    try:
        law = load_baseline(name)
    except (UnknownParameterError, ConfigFileError) as exc:
        raise ConfigFileError(src, where, str(exc)) from None
    if type(law) is not RobustForceBasedImpedance:
        raise ConfigFileError(src, where, f"{name!r} is a {type(law).__name__}; the gap's law family is {LAW}")
    return law


def _axis(grid: dict[str, Any], axis: str, src: str) -> list[float]:
    values = grid.get(axis)
    if not isinstance(values, list) or not values:
        raise ConfigFileError(src, f"grid.{axis}", f"expected a non-empty list of numbers > 0, got {values!r}")
    out = [_number(v, src, f"grid.{axis}") for v in values]
    if len(set(out)) != len(out):
        raise ConfigFileError(src, f"grid.{axis}", f"values repeat: {values}")
    return out


def _grid_candidates(base: Any, grid: dict[str, list[float]], src: str) -> list[Candidate]:
    from fsmm_gym.baselines.retune import retuned, setting_name
    from fsmm_gym.errors import InvalidParameterError

    out = []
    for values in itertools.product(*(grid[axis] for axis in GRID_AXES)):
        setting = dict(zip(GRID_AXES, values))
        try:
            law = retuned(base, **setting)
        except InvalidParameterError as exc:
            raise ConfigFileError(src, "grid", f"candidate {setting_name(setting)}: {exc}") from None
        out.append(Candidate(setting_name(setting), law.parameters()))
    return out


def _reference(value: Any, folder: Path, src: str) -> tuple[str, str]:
    """``(entry name, name or resolved path)`` of a reference entry."""
    from fsmm_gym.evaluation.entries import load_entry

    if not isinstance(value, str) or not value:
        raise ConfigFileError(src, "reference_entries", f"expected an entry name or path, got {value!r}")
    ref = value if is_config_name(value) or Path(value).is_absolute() else str((folder / value).resolve())
    try:
        return load_entry(ref).name, ref
    except FSMMError as exc:
        raise ConfigFileError(src, "reference_entries", f"{value!r}: {exc}") from None


def load_gap_config(name_or_path: str | Path = "grid") -> GapConfig:
    """The gate's config: a name under ``configs/gap`` (default ``grid``) or a YAML path.

    Raises:
        ConfigFileError: Naming the file and field: unknown keys, a missing or malformed field, a
            base or included law outside the family, repeated candidates, overlapping seeds.
        UnknownParameterError: A name that is no shipped config.
    """
    path = resolve_config(name_or_path, "gap")
    if is_config_name(name_or_path) and not path.exists():
        raise UnknownParameterError(str(name_or_path), sorted(p.stem for p in config_path("gap").glob("*.yaml")
                                                               if p.stem != "pi_soft_setpoint"), where="gap config")
    data = load_yaml(path)
    src = str(path)
    check_keys(data, _KEYS, src)
    for key in ("name", "base", "grid", "protocol", "gate"):
        if key not in data:
            raise ConfigFileError(src, key, "required")
    name = check_name(data["name"], src, "name")
    base = _base_law(data["base"], src, "base")
    grid_data = data["grid"]
    if not isinstance(grid_data, dict):
        raise ConfigFileError(src, "grid", f"expected a mapping of {GRID_AXES}")
    check_keys(grid_data, set(GRID_AXES), src, where="grid")
    grid = {axis: _axis(grid_data, axis, src) for axis in GRID_AXES}
    candidates = _grid_candidates(base, grid, src)
    include = data.get("include") or []
    if not isinstance(include, list):
        raise ConfigFileError(src, "include", f"expected a list of configs/baselines names, got {include!r}")
    for i, inc in enumerate(include):
        law = _base_law(inc, src, f"include[{i}]")
        candidates.append(Candidate(str(inc), {k: getattr(law, k) for k in law.parameter_names()}))
    seen: dict[str, str] = {}
    for cand in candidates:
        key = repr(sorted(cand.parameters.items()))
        if key in seen or cand.name in seen.values():
            raise ConfigFileError(src, "include", f"candidate {cand.name} repeats {seen.get(key, cand.name)}")
        seen[key] = cand.name
    if len(candidates) > MAX_CANDIDATES:
        raise ConfigFileError(src, "grid", f"{len(candidates)} candidates, over the cap of {MAX_CANDIDATES}")
    protocol = _protocol(data["protocol"], src)
    gate = _gate(data["gate"], src)
    refs = data.get("reference_entries") or []
    if not isinstance(refs, list):
        raise ConfigFileError(src, "reference_entries", f"expected a list of entries, got {refs!r}")
    named = [_reference(r, path.parent, src) for r in refs]
    names = [n for n, _ in named]
    for n in names:
        if names.count(n) > 1 or n in ("fixed", "oracle"):
            raise ConfigFileError(src, "reference_entries", f"entry name {n!r} is taken (by another reference, or "
                                                            "the arms 'fixed' and 'oracle')")
    references = tuple(r for _, r in named)
    return GapConfig(name, str(data.get("description", "")), _shown(path), tuple(candidates), protocol, gate,
                     references, parse_stability_check(data.get("stability_check"), src), grid)


def _shown(file: str | Path) -> str:
    """A config file as the gate's record shows it (its grid's ``source``, a reference entry): a shipped one by its path
    under ``configs/`` (the same in every checkout), anything else as given."""
    path, shipped = Path(file), config_path().resolve()
    if path.is_absolute() and path.resolve().is_relative_to(shipped):
        return f"configs/{path.resolve().relative_to(shipped).as_posix()}"
    return str(file)


def _protocol(data: Any, src: str) -> Protocol:
    if not isinstance(data, dict):
        raise ConfigFileError(src, "protocol", "expected a mapping")
    check_keys(data, set(_PROTOCOL_KEYS), src, where="protocol")
    values = {}
    for key in _PROTOCOL_KEYS:
        if key not in data:
            raise ConfigFileError(src, f"protocol.{key}", "required")
        values[key] = _integer(data[key], 1 if key.endswith("episodes") else 0, src, f"protocol.{key}")
    protocol = Protocol(**values)
    if (problem := protocol.overlap()) is not None:
        raise ConfigFileError(src, "protocol", problem)
    return protocol


def _gate(data: Any, src: str) -> Gate:
    if not isinstance(data, dict):
        raise ConfigFileError(src, "gate", "expected a mapping")
    check_keys(data, set(_GATE_KEYS), src, where="gate")
    for key in _GATE_KEYS:
        if key not in data:
            raise ConfigFileError(src, f"gate.{key}", "required")
    gate = Gate(**{k: _number(data[k], src, f"gate.{k}") for k in _GATE_KEYS})
    if gate.oracle_stability_min > 1.0:
        raise ConfigFileError(src, "gate.oracle_stability_min",
                              f"a stability rate, at most 1, got {gate.oracle_stability_min!r}")
    return gate


def parse_stability_check(data: Any, src: str, where: str = "stability_check") -> dict[str, Any] | None:
    """A ``stability_check`` field (``{env_id, walls_n_per_m: [low, high]}``, or false / absent: None).

    Raises:
        ConfigFileError: Naming ``src`` and ``where`` (or its subfield).
    """
    if data is None or data is False:
        return None
    if not isinstance(data, dict):
        raise ConfigFileError(src, where, f"expected {{env_id, walls_n_per_m}} or false, got {data!r}")
    check_keys(data, {"env_id", "walls_n_per_m"}, src, where=where)
    walls = data.get("walls_n_per_m")
    if not (isinstance(walls, list) and len(walls) == 2):
        raise ConfigFileError(src, f"{where}.walls_n_per_m", f"expected [low, high] N/m, got {walls!r}")
    lo, hi = (_number(w, src, f"{where}.walls_n_per_m") for w in walls)
    if lo >= hi:
        raise ConfigFileError(src, f"{where}.walls_n_per_m", f"low {lo:g} must be below high {hi:g}")
    env_id = data.get("env_id", "FSMMContact-v0")
    if not isinstance(env_id, str):
        raise ConfigFileError(src, f"{where}.env_id", f"expected an env id, got {env_id!r}")
    return {"env_id": env_id, "walls_n_per_m": [lo, hi]}


def predicted_unstable_ranges(controller: Any, check: dict[str, Any]) -> tuple[list[list[float]], list[list[float]]]:
    """``(all, inside the band)``: the unstable wall ranges (N/m, searched over 1e2-1e7) that the sampled
    model of ``check["env_id"]``'s nominal rig predicts for ``controller``, and those that touch the
    band ``check["walls_n_per_m"]``."""
    from fsmm_gym.evaluation.prediction import sampled_model_ranges

    lo, hi = check["walls_n_per_m"]
    ranges = [[float(a), float(b)] for a, b in sampled_model_ranges(controller, check["env_id"])]
    return ranges, [r for r in ranges if r[0] <= hi and r[1] >= lo]


def check_stability(config: GapConfig) -> dict[str, list[list[float]]]:
    """The predicted unstable wall ranges (N/m, searched over 1e2-1e7) of every candidate.

    Raises:
        ConfigFileError: Field ``grid``: a candidate unstable at some wall of the check's band.
    """
    if config.stability_check is None:
        return {}
    check = config.stability_check
    lo, hi = check["walls_n_per_m"]
    out = {}
    for cand in config.candidates:
        ranges, bad = predicted_unstable_ranges(cand.controller(), check)
        if bad:
            shown = ", ".join(f"{a:.3g}-{b:.3g}" for a, b in bad)
            raise ConfigFileError(config.source, "grid", f"candidate {cand.name} is predicted unstable on walls "
                                                         f"{shown} N/m, inside the checked band {lo:g}-{hi:g} N/m "
                                                         f"(sampled model of {check['env_id']}'s nominal rig)")
        out[cand.name] = ranges
    return out
