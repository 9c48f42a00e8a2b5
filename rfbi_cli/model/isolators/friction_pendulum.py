"""The friction pendulum (FPS): a spherical slider, restoring force ``N s / R`` plus ``mu N``.

``F = (N / R) s + mu N sgn(s')`` while sliding; sticking like the RFBI otherwise (its
friction law is the RFBI's, :mod:`.rfbi`). ``R`` is the radius of curvature, given or from
the period ``T_b = 2 pi sqrt(R / g)``. No viscous damper.

With vertical excitation ``N = M (g + y_g'') + n . z''`` varies, and ``N s / R`` is not
linear in the state. The piecewise-linear methods take the *static weight* in the
restoring term, ``k = M g / R`` (the friction term keeps the full N(t), as the RFBI's
does); the neglected force is ``(N - M g) s / R``, of relative size ``|y_g''| / g`` of the
restoring force. Its effect on the response is measured against a rigid block with the
exact ``N(t) s / R`` (tests/model/test_isolator_types.py, docs/model.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ...units import G
from .rfbi import RFBI


def radius_of_period(period: float) -> float:
    """``R = g (T / 2 pi)^2`` [m], the radius whose pendulum period is ``period``.

    Examples
    --------
    >>> round(radius_of_period(4.0), 4)
    3.9758
    """
    return G * (period / (2.0 * np.pi)) ** 2


@dataclass(frozen=True)
class FrictionPendulum(RFBI):
    """A friction pendulum of radius ``radius`` [m] and friction coefficient ``mu``.

    Examples
    --------
    >>> iso = FrictionPendulum.from_params("machine", {"period": 4.0, "radius": None, "mu": 0.05}, 1000.0)
    >>> round(iso.radius, 4), round(iso.stiffness, 3), iso.damping
    (3.9758, 2467.401, 0.0)
    """

    type_name: ClassVar[str] = "friction_pendulum"
    parameters: ClassVar[tuple[str, ...]] = ("period", "radius", "mu")

    radius: float = np.inf

    @classmethod
    def from_params(cls, name: str, params: Mapping[str, Any], mass: float) -> "FrictionPendulum":
        R = params.get("radius")
        R = radius_of_period(params["period"]) if R is None else float(R)
        return cls(name, mass * G / R, 0.0, params["mu"], mass, R)
