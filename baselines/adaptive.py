"""An adaptive analytical rival (issue 19): online wall-stiffness estimation, the impedance scheduled on it.

``adaptive_robust_force`` (``configs/entries/adaptive_robust_force.yaml``) runs the report's robust
force-based law in the variable-impedance action mode (``fsmm_gym.control.impedance``: this policy
sets the law's ``b_d`` and ``k_d`` within the analysed box, under its rate bounds) and sees only
what every controller sees: the encoders and the F/T sensor of the observation. In the spirit of
Roveda et al. (2016) and Lee & Buss (2008), per episode:

**Estimate.** The wall stiffness ``k̂`` is the slope of an exponentially weighted least-squares
fit of the measured normal force ``F`` (``-f_x`` of the F/T sensor) on the tip's position along
the wall normal ``x`` (the encoders through the arm's kinematics, ``RigSpec.tip_position``, in the
base frame: the base's motion enters as noise), over the agent steps in contact (``F >
CONTACT_FORCE_N``), with forgetting time ``forgetting_s``:
``k̂ = (S_w S_xF - S_x S_F) / (S_w S_xx - S_x²)``, ``S_·`` the sums of ``λ^(n-i) ·``,
``λ = exp(-dt / forgetting_s)`` — recursive least squares with forgetting for ``F = k x + c``,
solved exactly. The estimate is used where the weighted variance of ``x`` exceeds
``min_excitation_m`` squared (else the last one is held) and is clipped to
``[MIN_ESTIMATE, MAX_ESTIMATE]``.

**Schedule.** ``k_d`` goes to the box's lowest stiffness (a soft set-point: the static force error
is ``k_d / (k_d + k_w)`` of the target); ``b_d`` to
``clip(min(2 ζ sqrt(m_d k), k / ω_c), b_low, b_high)``, ``k = k̂ + k_d``: on a stiff wall the
contact mode ``sqrt(k / m_d)`` gets the damping ratio ``ζ`` (``damping_ratio``), on a soft one the
force's first-order pole ``k / b_d`` is held at ``ω_c`` (``bandwidth_hz``); before the first
estimate, the law's own ``b_d``. The env applies the targets under its rate bounds
(``impedance_bounds``), so the impedance moves smoothly.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fsmm_gym.errors import InvalidParameterError

CONTACT_FORCE_N = 1.0  # N, a sample counts as in contact above this measured force
MIN_ESTIMATE, MAX_ESTIMATE = 1e2, 1e7  # N/m, the range the estimate is clipped to
DEFAULTS = {"damping_ratio": 0.7, "bandwidth_hz": 2.0, "forgetting_s": 0.2, "min_excitation_m": 2e-6,
            "stiffness_n_per_m": 100.0}


def _positive(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InvalidParameterError(name, value, "must be a finite number > 0")
    return float(value)


class AdaptiveImpedance:
    """Stiffness estimation and impedance scheduling (module docstring), SB3's batched ``predict``.

    Args:
        env: A single env of the task made with ``action_mode="variable_impedance"`` and a force-based law.
        damping_ratio: ``ζ``, > 0.
        bandwidth_hz: ``ω_c / 2π``, Hz, > 0.
        forgetting_s: Forgetting time of the estimate, s, > 0.
        min_excitation_m: Weighted standard deviation of ``x`` below which the estimate is held, m, > 0.

    Raises:
        InvalidParameterError: A non-positive or non-finite setting, or an env not in the
            variable-impedance mode.
    """

    def __init__(self, env: Any, damping_ratio: float = DEFAULTS["damping_ratio"],
                 bandwidth_hz: float = DEFAULTS["bandwidth_hz"], forgetting_s: float = DEFAULTS["forgetting_s"],
                 min_excitation_m: float = DEFAULTS["min_excitation_m"],
                 stiffness_n_per_m: float = DEFAULTS["stiffness_n_per_m"]) -> None:
        u = env.unwrapped
        bounds = u.core.impedance_bounds
        if bounds is None:
            raise InvalidParameterError("action_mode", "residual", "the adaptive law needs action_mode="
                                        "'variable_impedance' (it sets b_d and k_d)")
        self.zeta = _positive("damping_ratio", damping_ratio)
        self.omega = 2.0 * math.pi * _positive("bandwidth_hz", bandwidth_hz)
        self.forget = math.exp(-float(u.dt) / _positive("forgetting_s", forgetting_s))
        self.min_var = _positive("min_excitation_m", min_excitation_m) ** 2
        self.k_target = _positive("stiffness_n_per_m", stiffness_n_per_m)
        self.spec, self.layout = u.rig_spec, u.rig_spec.observation_layout
        self.m_d, self.b_law = float(u.core.law.m_d), float(u.core.law.b_d)
        (self.b_low, self.b_high), (self.k_low, self.k_high) = bounds.damping_n_s_per_m, bounds.stiffness_n_per_m
        self.sums = np.zeros((0, 5))  # per row: S_w, S_x, S_F, S_xx, S_xF
        self.estimate = np.zeros(0)  # N/m, 0 before the first
        self.x_ref = np.zeros(0)  # m, x at the first contact (the fit's origin; NaN before it)

    def _reset_rows(self, n: int, episode_start: Any) -> None:
        if len(self.estimate) != n:
            self.sums, self.estimate, self.x_ref = np.zeros((n, 5)), np.zeros(n), np.full(n, np.nan)
        if episode_start is not None:
            start = np.broadcast_to(np.asarray(episode_start, bool), (n,))
            self.sums[start], self.estimate[start], self.x_ref[start] = 0.0, 0.0, np.nan

    def update(self, obs: np.ndarray) -> np.ndarray:
        """Fold one agent step of a batch of observations into the estimates; return them (N/m, 0: none yet)."""
        m = self.layout.decode_batch(obs)
        n_q = self.layout.n_joints
        x = np.array([self.spec.tip_position(tuple(q))[0] for q in m[:, :n_q]])
        force = -m[:, 2 * n_q]
        contact = force > CONTACT_FORCE_N
        first = contact & np.isnan(self.x_ref)
        self.x_ref[first] = x[first]
        x = x - np.where(np.isnan(self.x_ref), x, self.x_ref)  # a constant shift per episode keeps the fit exact
        new = np.stack([np.ones_like(x), x, force, x * x, x * force], axis=1)
        self.sums = np.where(contact[:, None], self.forget * self.sums + new, self.sums)
        s_w, s_x, s_f, s_xx, s_xf = self.sums.T
        with np.errstate(divide="ignore", invalid="ignore"):
            var = s_xx / s_w - (s_x / s_w) ** 2
            slope = (s_w * s_xf - s_x * s_f) / (s_w * s_xx - s_x ** 2)
        valid = contact & (s_w > 1.5) & (var > self.min_var) & np.isfinite(slope)
        self.estimate = np.where(valid, np.clip(slope, MIN_ESTIMATE, MAX_ESTIMATE), self.estimate)
        return self.estimate

    def impedance(self, estimate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(b_d N·s/m, k_d N/m)`` targets for stiffness estimates (0: none yet)."""
        k_d = np.full(estimate.shape, np.clip(self.k_target, self.k_low, self.k_high))
        k = estimate + k_d
        b_d = np.clip(np.minimum(2.0 * self.zeta * np.sqrt(self.m_d * k), k / self.omega), self.b_low, self.b_high)
        return np.where(estimate > 0, b_d, self.b_law), k_d

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """Actions (n, 2) in [-1, 1]: the normalized ``(b_d, k_d)`` targets, for a batch (or one observation)."""
        obs = np.atleast_2d(np.asarray(observation))
        self._reset_rows(len(obs), episode_start)
        b_d, k_d = self.impedance(self.update(obs))
        action = np.stack([2.0 * (b_d - self.b_low) / (self.b_high - self.b_low) - 1.0,
                           2.0 * (k_d - self.k_low) / (self.k_high - self.k_low) - 1.0], axis=1)
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        return (action[0] if np.asarray(observation).ndim == 1 else action), state


def make(env: Any, **settings: float) -> AdaptiveImpedance:
    """The factory of a ``kind: policy`` entry: ``factory(env, **policy_kwargs)`` (an entry's ``per_task``
    settings already applied: ``fsmm_gym.evaluation.entries.Entry.for_task``)."""
    return AdaptiveImpedance(env, **settings)
