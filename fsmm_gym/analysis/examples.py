"""The worked examples of report chapter 3 and a 1-D model of the chapter-4 lab rig.

Report examples (§3.5–3.6): m = 10 kg, m_d = 1 kg, K(s) = 1.4 s + 1,
Q(s) = (0.01 s + 1)/(0.1 s + 1). Fig 3.8 uses G_b = 1/(15 s² + 150 s + 37500) and
Figs 3.12–3.16 use G_b = 1/(15 s² + 300 s + 37500) (see NOTES.md).

Lab rig (§4.2, Table 4.1): task-space inertia m = 8.75 kg along the wall normal, a base
carrying 21.70 kg with its first mode at 7 Hz and damping ratio 0.02; force-based
m_d = 50, b_d = 439.8, k_d = 1974.0; position-based m_d = 25, b_d = 439.82,
k_d = 3947.8 with the PD servo G_s = 560.3 s + 25148.
"""

from __future__ import annotations

from dataclasses import dataclass

import control

from fsmm_gym.analysis.transfer import (
    base_transfer_function,
    force_based_admittance,
    impedance_gain,
    lag_filter,
    modal_base_transfer_function,
    pd_servo,
    position_based_admittance,
    servo_gain,
)

REPORT_M = 10.0  # kg
REPORT_M_D = 1.0  # kg
REPORT_B_D = 1.4  # N·s/m
REPORT_K_D = 1.0  # N/m
REPORT_TAU1 = 0.01  # s
REPORT_TAU2 = 0.1  # s
REPORT_ALPHA = 20.0

LAB_M = 8.75  # kg, task-space inertia along the wall normal
LAB_BASE_MASS = 21.70  # kg
LAB_BASE_FREQUENCY_HZ = 7.0
LAB_BASE_DAMPING_RATIO = 0.02


def report_gain() -> control.TransferFunction:
    """K(s) = 1.4 s + 1 (N/m)."""
    return impedance_gain(REPORT_B_D, REPORT_K_D)


def report_filter() -> control.TransferFunction:
    """Q(s) = (0.01 s + 1)/(0.1 s + 1)."""
    return lag_filter(REPORT_TAU1, REPORT_TAU2)


def report_base(b_b: float = 300.0) -> control.TransferFunction:
    """G_b = 1/(15 s² + b_b s + 37500); b_b = 150 for Fig 3.8, 300 for Figs 3.12–3.16."""
    return base_transfer_function(15.0, b_b, 37500.0)


def report_servo(alpha: float = REPORT_ALPHA) -> control.TransferFunction:
    """G_s = α (m/m_d) K (eq 3.57)."""
    return servo_gain(alpha, REPORT_M, REPORT_M_D, report_gain())


def lab_base() -> control.TransferFunction:
    """G_b of the lab base: 21.70 kg, 7 Hz, ζ = 0.02."""
    return modal_base_transfer_function(LAB_BASE_MASS, LAB_BASE_FREQUENCY_HZ, LAB_BASE_DAMPING_RATIO)


@dataclass(frozen=True)
class Example:
    """An admittance with and without the report's lag filter.

    Attributes:
        name: Short identifier (used on the command line).
        description: One line saying what it is.
        without_q: T(s) with Q = 1, m/N.
        with_q: T(s) with Q = (0.01 s + 1)/(0.1 s + 1), m/N.
    """

    name: str
    description: str
    without_q: control.TransferFunction
    with_q: control.TransferFunction


def _fb(m: float, m_d: float, K: control.TransferFunction, G_b: control.TransferFunction,
        name: str, desc: str) -> Example:
    return Example(name, desc, force_based_admittance(m, m_d, K, G_b),
                   force_based_admittance(m, m_d, K, G_b, report_filter()))


def _pb(m: float, m_d: float, K: control.TransferFunction, G_s: control.TransferFunction,
        G_b: control.TransferFunction, name: str, desc: str) -> Example:
    return Example(name, desc, position_based_admittance(m, m_d, K, G_s, G_b),
                   position_based_admittance(m, m_d, K, G_s, G_b, report_filter()))


def report_force_based_example() -> Example:
    """Fig 3.8: force-based, m = 10, m_d = 1, K = 1.4 s + 1, G_b = 1/(15 s² + 150 s + 37500)."""
    return _fb(REPORT_M, REPORT_M_D, report_gain(), report_base(150.0), "fig3.8",
               "report Fig 3.8, force-based, G_b = 1/(15s^2+150s+37500)")


def report_position_based_example(alpha: float = REPORT_ALPHA) -> Example:
    """Fig 3.15: position-based, G_s = α (m/m_d) K (α = 20), G_b = 1/(15 s² + 300 s + 37500)."""
    return _pb(REPORT_M, REPORT_M_D, report_gain(), report_servo(alpha), report_base(300.0), "fig3.15",
               f"report Fig 3.15, position-based, alpha={alpha:g}, G_b = 1/(15s^2+300s+37500)")


def lab_force_based_example() -> Example:
    """Lab rig, force-based: m_d = 50, b_d = 439.8, k_d = 1974.0 (1 Hz, ζ = 0.7)."""
    return _fb(LAB_M, 50.0, impedance_gain(439.8, 1974.0), lab_base(), "lab-force",
               "lab rig (1-D), force-based, m_d=50, b_d=439.8, k_d=1974.0")


def lab_position_based_example() -> Example:
    """Lab rig, position-based: m_d = 25, b_d = 439.82, k_d = 3947.8, G_s = 560.3 s + 25148."""
    return _pb(LAB_M, 25.0, impedance_gain(439.82, 3947.8), pd_servo(560.3, 25148.0), lab_base(), "lab-position",
               "lab rig (1-D), position-based, m_d=25, b_d=439.82, k_d=3947.8, G_s=560.3s+25148")


def all_examples() -> list[Example]:
    """The four examples, report first."""
    return [report_force_based_example(), report_position_based_example(),
            lab_force_based_example(), lab_position_based_example()]
