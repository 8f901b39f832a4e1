"""PNG plots of the analysis data objects (report Figs 3.7–3.16 are drawn by ``figures``).

The functions here only draw: they take the data objects of
:mod:`~fsmm_gym.analysis.responses`, :mod:`~fsmm_gym.analysis.bounds` and
:mod:`~fsmm_gym.analysis.stability` and write one PNG each. They use
``matplotlib.figure.Figure`` directly (the Agg canvas), so they never touch pyplot's
global state or the user's backend.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from fsmm_gym.analysis.bounds import UncertaintyBound
from fsmm_gym.analysis.responses import FrequencyResponse, StepResponse
from fsmm_gym.analysis.stability import ContactStabilityResult

_DPI = 120


def _save(fig: Figure, path: str | Path, title: str) -> Path:
    fig.suptitle(title, fontsize=9, wrap=True)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=_DPI)
    return path


def _complex_axes(ax: Axes, curves: Sequence[FrequencyResponse], xlabel: str, ylabel: str) -> None:
    for c in curves:
        ax.plot(c.values.real, c.values.imag, label=c.label)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.ticklabel_format(style="sci", scilimits=(-2, 3))
    ax.locator_params(nbins=6)
    ax.grid(True, alpha=0.3)
    if any(c.label for c in curves):
        ax.legend(fontsize=8)


def plot_complex_plane(curves: Sequence[FrequencyResponse], path: str | Path, title: str,
                       xlabel: str = "Re", ylabel: str = "Im") -> Path:
    """Curves G(jω) in the complex plane (for example A(jω), Figs 3.7 and 3.14)."""
    fig = Figure(figsize=(6.4, 4.8))
    _complex_axes(fig.add_subplot(1, 1, 1), curves, xlabel, ylabel)
    return _save(fig, path, title)


def plot_nyquist(responses: Sequence[FrequencyResponse], path: str | Path, title: str, *,
                 results: Sequence[ContactStabilityResult | None] | None = None,
                 zoom_omega: float | None = None) -> Path:
    """One Nyquist panel per admittance, stacked; crossings of the negative real axis marked.

    Args:
        responses: T(jω) samples, one panel each (their labels title the panels).
        path: Output PNG.
        title: Figure title.
        results: Optional stability results (same order) whose crossings are marked
            with the marginal stiffness k = −1/T(jω).
        zoom_omega: If given, a second column shows only ω >= zoom_omega (rad/s), the
            high-frequency region near the origin where the base mode acts.
    """
    cols = 1 if zoom_omega is None else 2
    fig = Figure(figsize=(5.2 * cols, 3.6 * len(responses)))
    for i, resp in enumerate(responses):
        views = [resp] if zoom_omega is None else [resp, resp.above(zoom_omega)]
        for j, view in enumerate(views):
            ax = fig.add_subplot(len(responses), cols, i * cols + j + 1)
            _complex_axes(ax, [FrequencyResponse(view.omega, view.values)], "Re T(jω) (m/N)", "Im T(jω) (m/N)")
            ax.set_title(resp.label + (f" (ω ≥ {zoom_omega:g} rad/s)" if j else ""), fontsize=8)
            res = results[i] if results is not None else None
            for n, c in enumerate(res.crossings if res is not None else ()):
                if j == len(views) - 1 and c.omega >= (zoom_omega or 0.0):  # label in the closest view only
                    ax.plot(-1.0 / c.stiffness, 0.0, "rx")
                    ax.annotate(f"k={c.stiffness:.4g} N/m\nω={c.omega:.3g} rad/s", (-1.0 / c.stiffness, 0.0),
                                fontsize=7, color="r", xytext=(-60, 10 if n % 2 else -28), textcoords="offset points")
    return _save(fig, path, title)


def plot_magnitudes(curves: Sequence[FrequencyResponse], path: str | Path, title: str,
                    ylabel: str = "magnitude", styles: Sequence[str] | None = None) -> Path:
    """|G(jω)| against ω on log-log axes (Figs 3.11, 3.12)."""
    fig = Figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot(1, 1, 1)
    for i, c in enumerate(curves):
        ax.loglog(c.omega, c.magnitude, styles[i] if styles else "-", label=c.label)
    ax.set_xlabel("ω (rad/s)")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path, title)


def plot_uncertainty_bounds(bounds: Sequence[UncertaintyBound], path: str | Path, title: str,
                            uncertainties: Sequence[FrequencyResponse] = ()) -> Path:
    """g(ω) (solid) and optionally the actual |U(jω)| (dashed) on log-log axes (Fig 3.13)."""
    fig = Figure(figsize=(6.4, 6.4))
    ax, ax_t = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
    for b in bounds:
        ax.loglog(b.omega, np.maximum(b.g, 1e-300), label=f"g(ω): {b.label}")
        ax_t.semilogx(b.omega, b.theta_deg, label=b.label)
    for u in uncertainties:
        ax.loglog(u.omega, u.magnitude, "--", label=u.label)
    ax.set_ylabel("bound / |uncertainty|")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    ax_t.axhline(90.0, color="0.6", lw=0.6)
    ax_t.set_xlabel("ω (rad/s)")
    ax_t.set_ylabel("θ (deg)")
    ax_t.grid(True, which="both", alpha=0.3)
    ax_t.legend(fontsize=7)
    return _save(fig, path, title)


def plot_step_responses(responses: Sequence[StepResponse], path: str | Path, title: str,
                        styles: Sequence[str] | None = None, ylabel: str = "X_e per unit step of F_e (m/N)") -> Path:
    """Step responses against time (Fig 3.16)."""
    fig = Figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot(1, 1, 1)
    for i, r in enumerate(responses):
        ax.plot(r.time, r.output, styles[i] if styles else "-", label=r.label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path, title)


def plot_stiffness_ranges(results: Sequence[tuple[str, ContactStabilityResult]], path: str | Path, title: str) -> Path:
    """Unstable wall-stiffness intervals as red bars on a log axis, one row per case."""
    fig = Figure(figsize=(7.0, 0.6 * len(results) + 1.6))
    ax = fig.add_subplot(1, 1, 1)
    for row, (_, res) in enumerate(results):
        ax.plot([res.k_min, res.k_max], [row, row], color="0.8", lw=6, solid_capstyle="butt")
        for lo, hi in res.unstable_ranges:
            ax.plot([lo, hi], [row, row], color="tab:red", lw=6, solid_capstyle="butt")
    ax.set_xscale("log")
    ax.invert_yaxis()  # first case on top
    ax.set_yticks(range(len(results)), [name for name, _ in results], fontsize=7)
    ax.set_xlabel("wall stiffness k (N/m); red = unstable contact")
    ax.grid(True, axis="x", which="both", alpha=0.3)
    return _save(fig, path, title)
