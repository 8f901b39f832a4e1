"""Per-episode metrics of force tracking, computed from the true signals of an ``EpisodeTrace``.

Every metric is defined once, with its unit and time window, in the ``EpisodeMetrics``
docstring; every threshold is a named constant below. The step time ``t_s`` is
``trace.step_time_s``, the task's ``force_step_time_s`` (1.0 s by default: the force step of
``FSMMContact-v0``, the start of a profile or of the hold on the other tasks), and ``t_end`` the
last sample (the episode's length: 3 s on ``FSMMContact-v0``, 4-6 s on the other tasks).
Every metric compares the force with the target sample by sample, so a time-varying target
(``FSMMForceTracking-v0``) needs no other definition; only rule 2 below treats it apart.
Because the trace holds true (noise-free) signals, the metrics do not depend on ``sensor_noise``.

Stability (``EpisodeMetrics.stable``). The *final window* is the last
``FINAL_WINDOW_S`` (1 s, i.e. [t_end - 1, t_end] s) of the episode, split into two halves A and B
(0.5 s each). An episode is stable if and only if none of these holds:

1. ``diverged``: the physics diverged or a recorded signal is non-finite.
2. ``force_oscillation``: with ``r_A``, ``r_B`` the RMS over A and B of the contact
   force's residual (``oscillation_residual``) and ``F*`` the mean target over the window:
   ``r_B > OSC_LARGE_REL * F*`` (a large oscillation 1.5 s after the step, decaying or
   not), or ``r_B > max(OSC_RMS_REL * F*, OSC_RMS_MIN_N)`` and
   ``r_B >= OSC_DECAY_RATIO * r_A`` (sustained: not decaying), or
   ``r_B > max(OSC_GROWTH_MIN_REL * F*, OSC_GROWTH_MIN_N)`` and
   ``r_B > OSC_GROWTH_FACTOR * r_A`` (growing). The growth floor sits above the force
   ripple that F/T noise (1/32 N counts) and a policy acting on it leave in a stable
   contact, which varies by more than 1.5x between two halves of a window.
   The residual is the force minus its least-squares fit over the final window on

   * a cubic in time, where the target is constant over the window (so a slow settle or
     drift, monotonic or S-shaped, is not an oscillation; oscillations of 2 Hz and faster
     keep over 84% of their RMS, at 1.5 Hz over 43% — the base modes are 5-10 Hz and contact
     modes faster);
   * a cubic in time, the target and its time derivative, where the target varies over the
     window (``np.ptp > 0``): what a stable linear time-invariant response to the target
     explains besides the drift. A sinusoid of the target's frequency, of any amplitude and
     phase, is a combination of the target and its derivative, so a loop that follows a sine
     with a gain or phase error leaves no residual, while an oscillation at another frequency
     keeps nearly all of its RMS;
   * plus, where the task's external force on the base or tip (``trace.disturbance_force_n``)
     varies over the window, that force ``d``, ``dd/dt`` and both times the normalized time:
     the forced response of a stable loop to a shaker (``FSMMBaseShaker-v0``), whose gain and
     phase may drift over the window as a chirp moves through the base resonance. A shaker's
     forced ripple of 10 N leaves under 0.1 N (under 0.3 N for a chirp); an oscillation at
     another frequency than the shaker's keeps most of its RMS.
3. ``base_vibration_growth``: the RMS over B of the base-acceleration norm (each axis
   minus its mean over the window) exceeds ``BASE_GROWTH_MIN_M_S2`` and
   ``BASE_GROWTH_FACTOR`` times the RMS over A.
4. ``repeated_contact_loss``: more than ``MAX_CONTACT_LOSSES_AFTER_STEP`` contact losses
   start at or after ``t_s``. A contact loss is a run of samples with zero contact
   force lasting at least ``CONTACT_LOSS_MIN_S``, after the first sample in contact.
5. ``contact_lost_in_final_window``: the final window holds a run of zero contact force
   of at least ``CONTACT_LOSS_MIN_S`` (this includes never touching the wall).

Robustness (checked numerically): a first-order or critically damped settle with any
time constant leaves ``r_B`` below 1.5% of the step size after the detrend (under
``OSC_RMS_REL``, as the step is smaller than the target), and meets the growth clause
only for steps above about 60 N (the suites step by at most 35 N). Sustained sinusoids
of 1.5 Hz and faster whose RMS exceeds the sustained threshold are caught at any phase;
at 1 Hz (one period in the window) only amplitudes above about a third of the target
are caught at every phase, by the large-oscillation clause. A very lightly damped
ringing (envelope time constant above about 1.4 s) counts as sustained. These hold for the
constant-target residual; the time-varying one removes two more directions, so it leaves at most
as much of a settle.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from fsmm_gym.errors import TraceError
from fsmm_gym.evaluation.trace import EpisodeTrace, runs
from fsmm_gym.tasks.force_step import ContactTask, violating_ticks

METRICS_VERSION = 5  # bump when a definition changes: cached episode results are then recomputed
FINAL_WINDOW_S = 1.0  # s, length of the final window used by `stable`
FORCE_ERROR_DELAY_S = 0.5  # s after the step at which the force-error window starts
SETTLE_BAND_REL = 0.05  # -, settling band half-width relative to the target ...
SETTLE_BAND_MIN_N = 0.5  # N, ... or this, whichever is larger
CONTACT_LOSS_MIN_S = 0.005  # s, shortest zero-force run that counts as a contact loss
MAX_CONTACT_LOSSES_AFTER_STEP = 1  # -, more losses after the step = unstable
OSC_RMS_REL = 0.03  # -, sustained-oscillation RMS threshold relative to the target ...
OSC_RMS_MIN_N = 0.3  # N, ... or this, whichever is larger
OSC_DECAY_RATIO = 0.7  # -, r_B / r_A below this = decaying (envelope time constant < 1.4 s)
OSC_LARGE_REL = 0.10  # -, oscillation RMS over B relative to the target that is unstable anyway
OSC_GROWTH_FACTOR = 1.5  # -, r_B / r_A above this = growing ...
OSC_GROWTH_MIN_REL = 0.01  # -, ... if r_B is above this fraction of the target ...
OSC_GROWTH_MIN_N = 0.25  # N, ... and above this
OSC_DETREND_ORDER = 3  # -, degree of the polynomial removed from the final-window force
BASE_GROWTH_FACTOR = 1.25  # -, base-acceleration RMS ratio B / A above this = growing ...
BASE_GROWTH_MIN_M_S2 = 0.1  # m/s², ... if the RMS over B is above this
FORCE_ERROR_REL_WORST = 1.0  # -, cap of the relative force error (= applying no force); diverged value
_TINY = 1e-12  # keeps the half-window ratios finite (0/0 = 1)


@dataclass(frozen=True)
class EpisodeMetrics:
    """Scores of one episode. No field is ever NaN or infinite.

    Attributes:
        stable: See the module docstring (rules 1-5 on the final window).
        diverged: The physics diverged or a recorded signal was non-finite.
        force_error_rms_n: RMS of ``contact_force - target_force`` over
            ``[t_s + FORCE_ERROR_DELAY_S, t_end]``, N. Diverged:
            ``FORCE_ERROR_REL_WORST`` times the last recorded target (0 if none).
        force_error_rel: RMS of ``(contact_force - target_force) / target_force`` over
            the same window, dimensionless, capped at ``FORCE_ERROR_REL_WORST`` (1.0,
            the error of pressing with no force). Diverged: ``FORCE_ERROR_REL_WORST``.
        settled: After ``t_s`` the force ends inside the band
            ``|F - F*| <= max(SETTLE_BAND_REL * F*, SETTLE_BAND_MIN_N)``. Diverged: False.
        settling_time_s: Time after ``t_s`` of the first sample from which the force
            stays inside the band until ``t_end``, s. Not settled: ``t_end - t_s``;
            diverged: ``episode_duration_s - t_s``.
        overshoot_pct: ``100 * max(0, max((F - F*) / F*))`` over ``[t_s, t_end]``, % of
            the target.
        contact_losses: Number of contact losses (zero-force runs of at least
            ``CONTACT_LOSS_MIN_S``) after the first contact, whole episode.
        base_acc_rms_m_s2: RMS over ``[t_s, t_end]`` of the base-acceleration norm over
            its axes, m/s².
        peak_force_n: Largest contact force, whole episode, N.
        saturation_fraction: Fraction of control ticks with a saturated actuator,
            whole episode, dimensionless in [0, 1].
        constraint_violation_s: The episode's cost: time in violation of any constraint of the
            envs' cost signal (``fsmm_gym.tasks.force_step``: contact lost after the grace time, force above
            80 N, base acceleration above 1 m/s²; the defaults of ``ContactTask``), s — the sum of
            the per-step ``info["cost"]`` times the agent step. Diverged: plus the time from the
            divergence to ``episode_duration_s`` (a diverged step costs 1).
        oscillation_rms_n: Diagnostic: ``r_B`` of rule 2, N (0 if diverged).
        oscillation_ratio: Diagnostic: ``r_B / r_A`` of rule 2 (1 if diverged).
        base_acc_growth_ratio: Diagnostic: the RMS ratio B / A of rule 3 (1 if diverged).
        instability_reasons: Names of the rules 1-5 that failed; empty if stable.

    The last four fields and the ones not named "Diverged:" above are computed on the
    samples recorded before a divergence (0 for an empty trace).
    """

    stable: bool
    diverged: bool
    force_error_rms_n: float
    force_error_rel: float
    settled: bool
    settling_time_s: float
    overshoot_pct: float
    contact_losses: int
    base_acc_rms_m_s2: float
    peak_force_n: float
    saturation_fraction: float
    constraint_violation_s: float
    oscillation_rms_n: float
    oscillation_ratio: float
    base_acc_growth_ratio: float
    instability_reasons: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly dict (plain bools, ints, floats and a list of reasons)."""
        out = dataclasses.asdict(self)
        out["instability_reasons"] = list(self.instability_reasons)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EpisodeMetrics:
        """Inverse of ``to_dict`` (for example on a stored episode record)."""
        names = [f.name for f in dataclasses.fields(cls)]
        missing = [n for n in names if n not in data]
        if missing:
            raise TraceError(f"episode metrics dict lacks {missing}")
        values = {n: data[n] for n in names}
        values["instability_reasons"] = tuple(values["instability_reasons"])
        return cls(**values)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else 0.0


def _min_loss_samples(trace: EpisodeTrace) -> int:
    return max(1, int(round(CONTACT_LOSS_MIN_S / trace.control_dt_s)))


def contact_loss_starts(trace: EpisodeTrace) -> np.ndarray:
    """Sample indices at which a contact loss (see ``EpisodeMetrics.contact_losses``) starts."""
    in_contact = trace.contact_force > 0.0
    if not in_contact.any():
        return np.zeros(0, dtype=int)
    first = int(np.argmax(in_contact))
    gaps = runs(~in_contact)
    keep = (gaps[:, 0] > first) & (gaps[:, 1] - gaps[:, 0] >= _min_loss_samples(trace))
    return gaps[keep, 0]


def oscillation_residual(time_s: np.ndarray, force: np.ndarray, target: np.ndarray,
                         disturbance: np.ndarray | None = None) -> np.ndarray:
    """The residual of rule 2 (module docstring): ``force`` minus its least-squares fit on a cubic in
    time and on the regressors of every *driver* that varies over the window (``np.ptp > 0``): the
    target ``u`` adds ``u`` and ``du/dt``; the external disturbance ``d`` adds ``d``, ``dd/dt`` and
    both times the normalized time ``x`` in [-1, 1] (a response whose gain and phase drift linearly
    over the window, as a chirp's does through the base resonance).

    Args:
        time_s: Sample times of the window, s, shape ``(n,)``.
        force: Contact force, N, shape ``(n,)``.
        target: Target force, N, shape ``(n,)``.
        disturbance: External force on the base / tip along the wall normal, N, shape ``(n,)``; None: none.

    Returns:
        The residual, N, shape ``(n,)``.
    """
    x = np.linspace(-1.0, 1.0, force.size)
    drivers = []
    if np.ptp(target) > 0:
        drivers += [target, np.gradient(target, time_s)]
    if disturbance is not None and np.ptp(disturbance) > 0:
        rate = np.gradient(disturbance, time_s)
        drivers += [disturbance, rate, x * disturbance, x * rate]
    if not drivers:
        fit = np.polynomial.polynomial.polyfit(x, force, OSC_DETREND_ORDER)
        return force - np.polynomial.polynomial.polyval(x, fit)
    basis = np.column_stack([x ** k for k in range(OSC_DETREND_ORDER + 1)] + drivers)
    basis = basis / np.linalg.norm(basis, axis=0)  # unit columns: the rank cut-off of lstsq reads them alike
    coef, *_ = np.linalg.lstsq(basis, force, rcond=None)
    return force - basis @ coef


def _stability(trace: EpisodeTrace, losses: np.ndarray) -> tuple[tuple[str, ...], float, float, float]:
    """Rules 2-5 of the module docstring on a finite, long enough trace."""
    win = trace.last(FINAL_WINDOW_S)
    force = trace.contact_force[win]
    half = force.size // 2
    target = float(np.mean(trace.target_force[win]))
    resid = oscillation_residual(trace.time_s[win], force, trace.target_force[win], trace.disturbance_force_n[win])
    r_a, r_b = _rms(resid[:half]), _rms(resid[half:])
    osc_ratio = (r_b + _TINY) / (r_a + _TINY)
    acc = trace.base_acceleration[win]
    acc = acc - acc.mean(axis=0)
    a_a, a_b = _rms(acc[:half]), _rms(acc[half:])
    acc_ratio = (a_b + _TINY) / (a_a + _TINY)

    reasons = []
    sustained = r_b > max(OSC_RMS_REL * target, OSC_RMS_MIN_N) and osc_ratio >= OSC_DECAY_RATIO
    growing = r_b > max(OSC_GROWTH_MIN_REL * target, OSC_GROWTH_MIN_N) and osc_ratio > OSC_GROWTH_FACTOR
    if r_b > OSC_LARGE_REL * target or sustained or growing:
        reasons.append("force_oscillation")
    if a_b > BASE_GROWTH_MIN_M_S2 and acc_ratio > BASE_GROWTH_FACTOR:
        reasons.append("base_vibration_growth")
    after_step = losses[trace.since(trace.step_time_s)[losses]] if losses.size else losses
    if after_step.size > MAX_CONTACT_LOSSES_AFTER_STEP:
        reasons.append("repeated_contact_loss")
    gaps = runs(force <= 0.0)
    if gaps.size and int(np.max(gaps[:, 1] - gaps[:, 0])) >= _min_loss_samples(trace):
        reasons.append("contact_lost_in_final_window")
    return tuple(reasons), r_b, osc_ratio, acc_ratio


def _settling(trace: EpisodeTrace, post: np.ndarray) -> tuple[bool, float]:
    force, target, time = trace.contact_force[post], trace.target_force[post], trace.time_s[post]
    band = np.maximum(SETTLE_BAND_REL * np.abs(target), SETTLE_BAND_MIN_N)
    outside = np.flatnonzero(np.abs(force - target) > band)
    if outside.size == 0:
        return True, max(float(time[0]) - trace.step_time_s, 0.0)
    last = int(outside[-1])
    if last == force.size - 1:
        return False, float(time[-1]) - trace.step_time_s
    return True, float(time[last + 1]) - trace.step_time_s


def constraint_violation_s(trace: EpisodeTrace) -> float:
    """``EpisodeMetrics.constraint_violation_s`` of a (finite) trace, s."""
    consts = _default_task_constants(float(trace.control_dt_s))
    ticks = violating_ticks(consts, trace.contact_force, trace.base_acceleration)
    late = max(trace.episode_duration_s - trace.n_samples * trace.control_dt_s, 0.0) if trace.diverged else 0.0
    return float(ticks * trace.control_dt_s + late)


@lru_cache(maxsize=4)
def _default_task_constants(control_dt_s: float) -> np.ndarray:
    """The compiled per-tick constants of the default ``ContactTask`` (cost limits, grace time)."""
    from fsmm_gym.tasks.models import RigModel

    return ContactTask(RigModel()).constants(control_dt_s)


def episode_metrics(trace: EpisodeTrace) -> EpisodeMetrics:
    """Score one episode.

    Args:
        trace: The episode's true signals.

    Returns:
        The metrics, defined in ``EpisodeMetrics``.

    Raises:
        TraceError: A trace that did not diverge ends less than ``FINAL_WINDOW_S``
            after the step, or has a non-positive target force after the step.
    """
    trace = trace.finite_prefix()
    force, target = trace.contact_force, trace.target_force
    post = trace.since(trace.step_time_s)
    losses = contact_loss_starts(trace)
    acc_norm2 = np.sum(np.square(trace.base_acceleration[post]), axis=1)
    common = dict(
        contact_losses=int(losses.size),
        base_acc_rms_m_s2=float(np.sqrt(np.mean(acc_norm2))) if acc_norm2.size else 0.0,
        peak_force_n=float(np.max(force)) if force.size else 0.0,
        saturation_fraction=float(np.mean(trace.actuator_saturated)) if force.size else 0.0,
        constraint_violation_s=constraint_violation_s(trace),
    )
    if post.any() and np.any(target[post] <= 0.0):
        raise TraceError("target_force must be > 0 after the step for relative metrics")
    overshoot = float(100.0 * max(0.0, float(np.max((force[post] - target[post]) / target[post])))) if post.any() else 0.0
    if trace.diverged:
        return EpisodeMetrics(
            stable=False, diverged=True,
            force_error_rms_n=FORCE_ERROR_REL_WORST * (float(abs(target[-1])) if target.size else 0.0),
            force_error_rel=FORCE_ERROR_REL_WORST, settled=False,
            settling_time_s=max(trace.episode_duration_s - trace.step_time_s, 0.0),
            overshoot_pct=overshoot, oscillation_rms_n=0.0, oscillation_ratio=1.0,
            base_acc_growth_ratio=1.0, instability_reasons=("diverged",), **common)

    n_window = int(round(FINAL_WINDOW_S / trace.control_dt_s))
    if int(np.count_nonzero(post)) < n_window:
        raise TraceError(f"trace has {np.count_nonzero(post)} samples after the step at {trace.step_time_s} s; "
                         f"`stable` needs {n_window} ({FINAL_WINDOW_S} s)")
    reasons, r_b, osc_ratio, acc_ratio = _stability(trace, losses)
    err_win = trace.since(trace.step_time_s + FORCE_ERROR_DELAY_S)
    err = force[err_win] - target[err_win]
    settled, settling_time = _settling(trace, post)
    return EpisodeMetrics(
        stable=not reasons, diverged=False,
        force_error_rms_n=_rms(err),
        force_error_rel=min(_rms(err / target[err_win]), FORCE_ERROR_REL_WORST),
        settled=settled, settling_time_s=settling_time, overshoot_pct=overshoot,
        oscillation_rms_n=r_b, oscillation_ratio=osc_ratio, base_acc_growth_ratio=acc_ratio,
        instability_reasons=reasons, **common)
