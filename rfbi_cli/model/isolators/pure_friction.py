"""The pure-friction isolator (P-F): Coulomb friction ``mu N`` alone, no spring, no damper.

The friction law is the RFBI's (:mod:`.rfbi`: stick while ``|F| < mu N``, slide at
``mu N sgn(s')``, stick or reverse when the slip velocity returns to zero), with k = c = 0.

Without a spring and a damper the sliding phase's state matrix has a double zero
eigenvalue with one eigenvector (the slip and its velocity form a Jordan block: nothing
depends on s, and nothing on s' either), which the exact method's modal solution
``e^{lambda t}`` cannot represent. The isolator therefore carries a *centring spring*
of period :data:`CENTRING_PERIOD` (1e5 s), ``k_c = M (2 pi / T_c)^2``, which splits the
block into a pair ``+-i omega_c`` that diagonalises with a condition number near
``1 / omega_c`` (about 1.6e4). Its force is ``k_c |s| = M omega_c^2 |s|``; an acceleration
error bounded by ``omega_c^2 max|s|`` acting over a record of length T moves a slip by at
most ``omega_c^2 max|s| T^2 / 2``: ``8e-7 max|s|`` for T = 20 s, ``2e-5 max|s|`` for T = 100 s,
and it changes a friction-force comparison by ``omega_c^2 |s| / (mu g)`` relative to
``mu N`` (4e-10 for |s| = 0.1 m, mu = 0.1: far inside the 1e-7 margin of a decision). A
test compares the exact method with a rigid block with no spring at all (to the
reference's accuracy, 1e-5), and holds the effect of a spring 100 times stiffer (where
it is measurable above the event location's round-off) within this bound
(tests/model/test_isolator_types.py). The estimate is that of the sliding motion; a
stick-slip decision it could flip lies within ``omega_c^2 |s| / (mu g)`` of its limit. The
energy account counts the spring's strain energy, below ``M omega_c^2 max|s|^2 / 2``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .rfbi import RFBI

#: Period of the centring spring that keeps the sliding phase diagonalisable [s].
CENTRING_PERIOD = 1e5


def centring_bound(max_slip: float, duration: float) -> float:
    """The largest change of a slip the centring spring can cause: ``omega_c^2 max|s| T^2 / 2`` [m].

    Examples
    --------
    >>> f"{centring_bound(0.1, 20.0):.1e}"
    '7.9e-08'
    """
    omega = 2.0 * np.pi / CENTRING_PERIOD
    return 0.5 * omega**2 * max_slip * duration**2


def centring_stiffness(mass: float) -> float:
    """``k_c = M (2 pi / T_c)^2`` [N/m] of the centring spring for a carried mass ``mass``."""
    return mass * (2.0 * np.pi / CENTRING_PERIOD) ** 2


@dataclass(frozen=True)
class PureFriction(RFBI):
    """A pure-friction slider (the RFBI's friction law with only the centring spring).

    Examples
    --------
    >>> iso = PureFriction.from_params("building", {"mu": 0.1}, 1000.0)
    >>> iso.damping, iso.mu, f"{iso.stiffness / 1000.0:.2e}"
    (0.0, 0.1, '3.95e-09')
    """

    type_name: ClassVar[str] = "pure_friction"
    parameters: ClassVar[tuple[str, ...]] = ("mu",)

    @classmethod
    def from_params(cls, name: str, params: Mapping[str, Any], mass: float) -> "PureFriction":
        return cls(name, centring_stiffness(mass), 0.0, params["mu"], mass)
