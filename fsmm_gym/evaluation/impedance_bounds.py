"""Which variable-impedance boxes keep contact stable: the frozen-impedance check of the bounds.

``analyze_impedance_bounds`` closes the sampled linear model of an env's nominal rig
(``fsmm_gym.evaluation.prediction.sampled_model_ranges``: the law as the env runs it, 1 kHz,
held command, explicit wall, nominal wall damping) with the law at every ``(b_d, k_d)`` of a
grid over an ``fsmm_gym.control.impedance.ImpedanceBounds`` box (corners included) and reports the
wall stiffnesses at which each frozen impedance is unstable. A box passes when no grid point
is unstable at any wall in ``walls_n_per_m`` (1e3-1e6 N/m). The rate bounds of the action
mode (``fsmm_gym.control.impedance``) are what keeps the time-varying law close to these frozen ones.
Compute here, draw with ``plot_impedance_bounds``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fsmm_gym.evaluation.prediction import STIFFNESS_SPAN_N_PER_M, Ranges, sampled_model_ranges
from fsmm_gym.control.impedance import ImpedanceBounds
from fsmm_gym.control.law import ImpedanceLaw, as_law

WALLS_N_PER_M = (1e3, 1e6)  # the benchmark's walls


@dataclass(frozen=True)
class ImpedanceBoxAnalysis:
    """The frozen-impedance stability of a box (``analyze_impedance_bounds``).

    Attributes:
        law: The force-based law whose ``(b_d, k_d)`` vary (its other blocks fixed).
        bounds: The box and rates.
        env_id: The env whose nominal rig was linearized.
        walls_n_per_m: ``(low, high)`` wall stiffnesses that must be stable, N/m.
        damping_n_s_per_m: (n_b,) grid of ``b_d``. stiffness_n_per_m: (n_k,) grid of ``k_d``.
        unstable_ranges: ``[i][j]``: unstable wall ranges (N/m, searched over 1e2-1e7) at
            ``(damping[i], stiffness[j])``.
    """

    law: ImpedanceLaw
    bounds: ImpedanceBounds
    env_id: str
    walls_n_per_m: tuple[float, float]
    damping_n_s_per_m: np.ndarray
    stiffness_n_per_m: np.ndarray
    unstable_ranges: list[list[Ranges]]

    def lowest_unstable_wall(self) -> np.ndarray:
        """(n_b, n_k) lowest unstable wall stiffness of each grid point, N/m (inf: none up to 1e7)."""
        return np.array([[min((lo for lo, _ in r), default=math.inf) for r in row] for row in self.unstable_ranges])

    def unstable_points(self) -> list[tuple[float, float, Ranges]]:
        """``(b_d, k_d, ranges)`` of the grid points unstable at some wall in ``walls_n_per_m``."""
        lo, hi = self.walls_n_per_m
        return [(float(b), float(k), r) for b, row in zip(self.damping_n_s_per_m, self.unstable_ranges)
                for k, r in zip(self.stiffness_n_per_m, row) if any(a <= hi and z >= lo for a, z in r)]

    @property
    def stable(self) -> bool:
        """Whether every frozen impedance of the grid is stable at every wall in ``walls_n_per_m``."""
        return not self.unstable_points()

    def to_dict(self) -> dict[str, Any]:
        return {"env_id": self.env_id, "law": dataclasses.asdict(self.law), "bounds": self.bounds.to_dict(),
                "walls_n_per_m": list(self.walls_n_per_m), "stable": self.stable,
                "damping_n_s_per_m": self.damping_n_s_per_m.tolist(),
                "stiffness_n_per_m": self.stiffness_n_per_m.tolist(),
                "unstable_ranges": [[[list(x) for x in r] for r in row] for row in self.unstable_ranges],
                "unstable_points": [[b, k, [list(x) for x in r]] for b, k, r in self.unstable_points()]}


def _grid(lo: float, hi: float, n: int) -> np.ndarray:
    """``n`` values from ``lo`` to ``hi``, log-spaced when ``lo > 0``."""
    return np.geomspace(lo, hi, n) if lo > 0 else np.linspace(lo, hi, n)


def analyze_impedance_bounds(controller: object, bounds: ImpedanceBounds | None = None,
                             env_id: str = "FSMMContact-v0", walls_n_per_m: tuple[float, float] = WALLS_N_PER_M,
                             n_grid: int = 7) -> ImpedanceBoxAnalysis:
    """The frozen-impedance check of a box for a force-based law (module docstring).

    Args:
        controller: A force-based ``ImpedanceLaw`` or a controller stating one.
        bounds: The box (None: the action mode's defaults); it must contain the law's impedance.
        env_id: The env whose nominal rig is linearized.
        walls_n_per_m: Walls that must be stable, N/m, within 1e2-1e7.
        n_grid: Grid points per axis (>= 2; corners included).

    Raises:
        InvalidParameterError: For a law that is not force-based or not inside the box.
        ValueError: For ``n_grid < 2`` or walls outside the searched span.
    """
    law = as_law(controller)
    bounds = bounds or ImpedanceBounds()
    bounds.check_law(law)
    if isinstance(n_grid, bool) or not isinstance(n_grid, int) or n_grid < 2:
        raise ValueError(f"n_grid={n_grid!r}: must be an integer >= 2")
    span_lo, span_hi = STIFFNESS_SPAN_N_PER_M
    if not span_lo <= walls_n_per_m[0] < walls_n_per_m[1] <= span_hi:
        raise ValueError(f"walls_n_per_m={walls_n_per_m}: must be an interval within {STIFFNESS_SPAN_N_PER_M}")
    damping, stiffness = _grid(*bounds.damping_n_s_per_m, n_grid), _grid(*bounds.stiffness_n_per_m, n_grid)
    ranges = [[sampled_model_ranges(dataclasses.replace(law, b_d=float(b), k_d=float(k)), env_id) for k in stiffness]
              for b in damping]
    return ImpedanceBoxAnalysis(law, bounds, env_id, tuple(walls_n_per_m), damping, stiffness, ranges)


def plot_impedance_bounds(analysis: ImpedanceBoxAnalysis, path: str | Path, title: str) -> Path:
    """Map of the lowest unstable wall stiffness over the box's grid (PNG or SVG at ``path``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    low = analysis.lowest_unstable_wall()
    shown = np.log10(np.minimum(low, STIFFNESS_SPAN_N_PER_M[1]))
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    mesh = ax.pcolormesh(analysis.stiffness_n_per_m, analysis.damping_n_s_per_m, shown, shading="nearest",
                         cmap="viridis", vmin=2.0, vmax=7.0)
    bar = fig.colorbar(mesh, ax=ax)
    bar.set_label("log10 lowest unstable wall stiffness (N/m); 7 = none up to 1e7")
    for i, b in enumerate(analysis.damping_n_s_per_m):
        for j, k in enumerate(analysis.stiffness_n_per_m):
            bad = low[i, j] <= analysis.walls_n_per_m[1]
            ax.plot(k, b, "x" if bad else "o", color="red" if bad else "white", ms=5)
    ax.plot(analysis.law.k_d, analysis.law.b_d, "*", color="orange", ms=12, label="law's own impedance (start)")
    ax.set_xscale("log" if analysis.stiffness_n_per_m[0] > 0 else "linear")
    ax.set_yscale("log")
    ax.set_xlabel("desired stiffness k_d (N/m)")
    ax.set_ylabel("desired damping b_d (N·s/m)")
    ax.set_title(title)
    ax.legend(loc="lower left", fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path
