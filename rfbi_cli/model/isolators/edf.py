"""The EDF bearing (Electricite de France): an elastomer in series with a friction plate.

The elastomer's spring ``k_b`` stands in series with a plate that sticks while the spring's
force is below the plate's strength and slides at that strength otherwise; the plate's
slip ``p`` is the isolator's internal coordinate (the elastomer's deformation is ``s - p``).
``k_b`` and ``c_b`` come from the period and damping ratio as for the RFBI.

Two choices make every phase linear and second order (docs/model.md):

- the plate's strength is ``mu M g``, friction at the *static* weight of the carried mass.
  With vertical input (or the rotor's vertical inertia) the plate's true strength
  ``mu N(t)`` varies; the plate's stop is then ``p' = 0`` with ``p = s - sgn mu N / k_b``, which
  involves N' (the jerk) and is not a linear event. The neglected force is
  ``mu (N - M g)``; a test measures its effect against a rigid block with the exact N(t).
- the elastomer's viscous damping ``c_b`` acts across the bearing (on ``s'``, in parallel
  with the spring-plate chain): with ``c_b`` in series a sliding plate makes the
  elastomer's deformation a first-order state. With ``c_b = 0`` both models agree.

The law is then the lead-rubber's bilinear loop (:mod:`.lead_rubber`) with no post-yield
stiffness, ``k_0 = k_b`` and ``Q = F_y = mu M g``: phases ``STICK`` (the plate sticks,
``F = k_b (s - p) + c_b s'``) and ``SLIP_POS`` / ``SLIP_NEG`` (the plate slides,
``F = sgn mu M g + c_b s'``), the events the plate's force reaching ``+-mu M g`` and the
bearing's velocity returning to zero. With ``k_b -> infinity`` (a rigid elastomer) it is a
pure-friction slider at ``mu M g``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ...units import G
from .base import SLIP_NEG, SLIP_POS, STICK
from .lead_rubber import LeadRubber


@dataclass(frozen=True)
class EDF(LeadRubber):
    """An EDF bearing: ``stiffness`` k_b [N/m], ``damping`` c_b [N s/m], plate friction ``mu``.

    Examples
    --------
    >>> iso = EDF.from_params("machine", {"period": 4.0, "damping": 0.08, "mu": 0.1}, 1000.0)
    >>> round(iso.internal_stiffness, 3), round(iso.strength()[1], 3), iso.post_yield_ratio
    (2467.401, 981.0, 0.0)
    """

    type_name: ClassVar[str] = "edf"
    phase_names: ClassVar[dict[int, str]] = {STICK: "stick", SLIP_POS: "slip+", SLIP_NEG: "slip-"}
    parameters: ClassVar[tuple[str, ...]] = ("period", "damping", "mu")

    mu: float = 0.0

    @classmethod
    def from_params(cls, name: str, params: Mapping[str, Any], mass: float) -> "EDF":
        """``k_b = omega_b^2 M``, ``c_b = 2 xi_b omega_b M``, the plate's strength ``mu M g``."""
        omega = 2.0 * np.pi / params["period"]
        mu = params["mu"]
        return cls(name, omega**2 * mass, 2.0 * params["damping"] * omega * mass, 0.0, mu * mass * G, mass, mu)
