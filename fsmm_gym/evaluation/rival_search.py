"""Issue 19's searches of the analytical rivals (``configs/rivals/search.yaml``, ``scripts/tune_rival.py``).

Every search has 20 settings — the budget of the adaptation-gap gate's fixed law: 20 tunings on its
40 training episodes (seeds 300000+) per task — and ranks them by the leaderboard's rule
(``rank_key``: stability rate, then IQM of ``force_error_rel``, then the setting's values). Two kinds:

* a **policy search** (no ``base``): a grid of an entry's ``policy_kwargs`` (the PI loop's gains,
  the adaptive law's target stiffness and bandwidth);
* a **law search** (``base``: a ``configs/baselines`` law): a grid of ``fsmm_gym.baselines.retune``
  axes; each setting is a law of the base's family, checked by the sampled linear model of the
  nominal rig before any episode, as the gate checks its candidates (``stability_check``, the gate's
  field: ``gap_config.predicted_unstable_ranges``): one predicted unstable on a wall of its band is
  not run and ranks last, so the
  search stays inside the region the analysis calls stable. Its choice per task becomes
  ``configs/baselines/<entry>_<task slug>.yaml`` and the entry ``configs/entries/<entry>.yaml``
  (``tuned_law_yaml``, ``tuned_entry_yaml``).

Every mistake of the file is a ``ConfigFileError`` naming the field.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fsmm_gym.config import check_keys, config_path, load_yaml
from fsmm_gym.errors import ConfigFileError, FSMMError

SETTINGS_PER_SEARCH = 20
_KEYS = {"out", "grid", "base", "stability_check"}


@dataclass(frozen=True)
class RivalSearch:
    """One entry's search: its grid (axis -> values), record path and, for a law search, its base law."""

    entry: str
    out: str
    grid: dict[str, list[float]]
    base: str | None = None
    stability_check: dict[str, Any] | None = None  # {env_id, walls_n_per_m}: a law search's

    def settings(self) -> list[dict[str, float]]:
        return [dict(zip(self.grid, values)) for values in itertools.product(*self.grid.values())]


def load_searches(path: str | Path | None = None) -> dict[str, RivalSearch]:
    """Every search of ``configs/rivals/search.yaml`` (or ``path``), by entry name.

    Raises:
        ConfigFileError: Naming the file and field: unknown keys, a grid that is not 20 settings of
            finite numbers, an unknown retune axis or base law, a malformed stability band.
    """
    from fsmm_gym.baselines import load_baseline
    from fsmm_gym.baselines.retune import RETUNE_AXES
    from fsmm_gym.evaluation.gap_config import parse_stability_check

    path = Path(path) if path is not None else config_path("rivals", "search.yaml")
    data, src = load_yaml(path), str(path)
    out = {}
    for entry, spec in data.items():
        if not isinstance(spec, dict):
            raise ConfigFileError(src, str(entry), "expected a mapping of out, grid (and base, stability_check)")
        check_keys(spec, _KEYS, src, where=str(entry))
        for key in ("out", "grid"):
            if key not in spec:
                raise ConfigFileError(src, f"{entry}.{key}", "required")
        grid = _grid(spec["grid"], src, f"{entry}.grid")
        base, check = spec.get("base"), None
        if base is not None:
            try:
                load_baseline(base)
            except FSMMError as exc:
                raise ConfigFileError(src, f"{entry}.base", str(exc)) from None
            check_keys(grid, set(RETUNE_AXES), src, where=f"{entry}.grid")
            check = parse_stability_check(spec.get("stability_check"), src, f"{entry}.stability_check")
            if check is None:
                raise ConfigFileError(src, f"{entry}.stability_check", "required in a law search (with base)")
        elif "stability_check" in spec:
            raise ConfigFileError(src, f"{entry}.stability_check", "only a law search (with base) has one")
        out[str(entry)] = RivalSearch(str(entry), str(spec["out"]), grid, base, check)
    return out


def _grid(value: Any, src: str, where: str) -> dict[str, list[float]]:
    if not isinstance(value, dict) or not value:
        raise ConfigFileError(src, where, f"expected a mapping of axis -> list of numbers, got {value!r}")
    grid = {}
    for axis, values in value.items():
        ok = isinstance(values, list) and values and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values)
        if not ok or len(set(values)) != len(values):
            raise ConfigFileError(src, f"{where}.{axis}", f"expected distinct finite numbers, got {values!r}")
        grid[str(axis)] = [float(v) for v in values]
    n = math.prod(len(v) for v in grid.values())
    if n != SETTINGS_PER_SEARCH:
        raise ConfigFileError(src, where, f"{n} settings; every search has the budget of {SETTINGS_PER_SEARCH}")
    return grid


def rank_key(row: dict[str, Any], grid: dict[str, list[float]]) -> tuple:
    """The leaderboard's rule: stability first, then IQM relative force error; settings predicted
    unstable (not run) last; ties by the setting's values."""
    return (not row.get("predicted_stable", True), -row["stability_rate"], row["iqm_force_error_rel"],
            *(row[k] for k in grid))


@dataclass(frozen=True)
class LawSetting:
    """One setting of a law search: its name, grid values, law, and the sampled model's verdict."""

    name: str
    setting: dict[str, float]
    law: Any
    unstable_ranges_n_per_m: list[list[float]]
    predicted_stable: bool


def law_settings(search: RivalSearch) -> list[LawSetting]:
    """The laws of a law search with their predicted unstable wall ranges (its ``stability_check``)."""
    from fsmm_gym.baselines import load_baseline
    from fsmm_gym.baselines.retune import retuned, setting_name
    from fsmm_gym.evaluation.gap_config import predicted_unstable_ranges

    if search.base is None or search.stability_check is None:
        raise ValueError(f"{search.entry}'s search is a policy search (no base law)")
    base = load_baseline(search.base)
    out = []
    for setting in search.settings():
        law = retuned(base, **setting)
        ranges, inside = predicted_unstable_ranges(law, search.stability_check)
        out.append(LawSetting(setting_name(setting), setting, law, ranges, not inside))
    return out


def controller_name(law: Any) -> str:
    """The ``configs/baselines`` controller name of a law's class."""
    from fsmm_gym.baselines.config import CONTROLLER_TYPES

    return next(name for name, cls in CONTROLLER_TYPES.items() if type(law) is cls)


def tuned_law_yaml(law: Any, env_id: str, setting: str, row: dict[str, Any], script: str, record: str,
                   family: str) -> str:
    """A ``configs/baselines`` file of a search's choice on ``env_id`` (``row``: its training numbers)."""
    values = ", ".join(f"{k}: {int(v) if k == 'task_dim' else float(v)}" for k, v in law.parameters().items())
    return (f"# Written by {script} from {record}: the search's choice on {env_id}\n"
            f"# ({setting}: best of its {SETTINGS_PER_SEARCH} settings on the 40 training episodes, stability rate "
            f"{row['stability_rate']:.3f},\n# IQM relative force error {row['iqm_force_error_rel']:.3f}). Not in the report.\n"
            f"controller: {controller_name(law)}\n"
            f"description: {family} tuned for {env_id} ({setting}; {script})\n"
            f"parameters: {{{values}}}\n")


def tuned_entry_yaml(entry: str, laws: dict[str, str], header: list[str], description: str) -> str:
    """A ``kind: baseline`` entry of per-task laws (``laws``: env id -> configs/baselines name)."""
    from fsmm_gym.evaluation.suites import BASE_TASK

    lines = [f"# {h}" for h in header] + [f"name: {entry}", "kind: baseline", f"baseline: {laws[BASE_TASK]}", "per_task:"]
    lines += [f"  {env_id}: {{baseline: {law}}}" for env_id, law in laws.items() if env_id != BASE_TASK]
    lines.append(f"description: {description}")
    return "\n".join(lines) + "\n"
