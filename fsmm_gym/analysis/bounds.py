"""Frequency responses and the uncertainty bound g(ω) of report eqs 3.30–3.34.

Both admittances have the form T = (1/(m s²))·(1 + U)/(Â + U): force-based
Â = A (eq 3.28, or eq 3.36 with Q) and U = K G_b; position-based Â = A Q and
U = B A Q G_b (eq 3.59). T(jω) is real and negative exactly when (Â + U)/(1 + U) is
real and positive (eq 3.29), i.e. when the point −U lies on the straight line through Â
and 1 but outside the segment between them. The bound g(ω) is the radius of the largest
disc |U| < g around the origin that misses those two rays (eq 3.31).

Reading of the angle θ. The report defines θ = −∠A(jω) − ∠(1 − A(jω)). Taken
literally that does not reproduce its own cases: for A just below the real axis between
0 and 1 (A → m_d/m as ω → ∞) it gives θ → 0, while the text says θ goes to 180° there
and the bound |A| sin θ must vanish (the origin itself then lies on a forbidden ray).
The reading that makes eqs 3.32–3.34 exact is the interior angle at the vertex A of the
triangle (0, A, 1): the angle between the vectors from A to 0 and from A to 1,
θ = |arg((1 − A)/(−A))| ∈ [0°, 180°]. Since the triangle's angles at 0 and 1 are |∠A|
and |∠(1 − A)|, this is θ = 180° − |∠A| − |∠(1 − A)| (A off the real axis): the
report's two angles, by magnitude, taken from 180°. With that θ:

* case 1, Re A <= 1 and θ <= 90°: g = min(|A|, 1)          (eq 3.32)
* case 2, Re A <= 1 and θ > 90°:  g = |A| sin θ            (eq 3.33)
* case 3, Re A > 1:               g = |A| sin θ            (eq 3.34)

and g equals the exact distance from the origin to the forbidden rays (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsmm_gym.analysis.responses import frequency_response


@dataclass(frozen=True)
class UncertaintyBound:
    """The bound g(ω) on |U(jω)| that guarantees no crossing of the negative real axis.

    Attributes:
        omega: Frequencies, rad/s.
        A: Â(jω), dimensionless.
        theta: Interior angle θ(ω) at Â of the triangle (0, Â, 1), rad (see module doc).
        case: 1, 2 or 3 per frequency (eqs 3.32–3.34).
        g: The bound g(ω), dimensionless like U = K G_b.
        label: Legend text.
    """

    omega: NDArray[np.float64]
    A: NDArray[np.complex128]
    theta: NDArray[np.float64]
    case: NDArray[np.int64]
    g: NDArray[np.float64]
    label: str = ""

    @property
    def theta_deg(self) -> NDArray[np.float64]:
        """θ(ω) in degrees."""
        return np.degrees(self.theta)


def bound_from_values(a: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    """(θ, case, g) of eqs 3.32–3.34 for complex values Â(jω).

    Args:
        a: Complex values of Â, dimensionless.

    Returns:
        θ in rad, the case number (1, 2, 3) and the bound g.
    """
    a = np.asarray(a, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        theta = np.abs(np.angle((1.0 - a) / (-a)))
    theta = np.where(np.abs(a) == 0.0, np.pi, theta)
    case = np.where(a.real > 1.0, 3, np.where(theta <= np.pi / 2, 1, 2)).astype(np.int64)
    g = np.where(case == 1, np.minimum(np.abs(a), 1.0), np.abs(a) * np.sin(theta))
    return theta, case, g


def uncertainty_bound(A: control.TransferFunction, omega: ArrayLike, label: str = "") -> UncertaintyBound:
    """g(ω) for a given Â(s) (report eqs 3.30–3.34).

    Args:
        A: Â(s): :func:`~fsmm_gym.analysis.transfer.impedance_ratio` (force-based, with or
            without Q) or its ``scheme="position-based"`` form A·Q.
        omega: Frequencies, rad/s, > 0.
        label: Legend text for plots.

    Returns:
        An :class:`UncertaintyBound`; |U(jω)| < g(ω) for every ω guarantees that the
        Nyquist plot of T never crosses the negative real axis.
    """
    resp = frequency_response(A, omega)
    theta, case, g = bound_from_values(resp.values)
    return UncertaintyBound(resp.omega, resp.values, theta, case, g, label)


def forbidden_ray_distance(a: complex) -> float:
    """Distance from 0 to the rays {Â + t(Â − 1)} ∪ {1 + t(1 − Â)}, t >= 0 (the exact g).

    Points −U on these rays make (Â + U)/(1 + U) real and positive (eq 3.29).
    """
    a = complex(a)

    def ray(p: complex, d: complex) -> float:
        if d == 0:
            return abs(p)
        t = max(0.0, -(p * d.conjugate()).real / abs(d) ** 2)
        return abs(p + t * d)

    return min(ray(a, a - 1.0), ray(1.0 + 0j, 1.0 - a))
