"""The laminated rubber bearing (LRB): a linear spring and a viscous damper, no friction.

``F = k_b s + c_b s'`` with ``omega_b^2 = k_b / M`` and ``2 xi_b omega_b = c_b / M`` (M the
carried mass, as for the RFBI). It has one phase, ``FREE``, and never switches: it is the
RFBI's law at mu = 0 (docs/model.md, "Other isolator types").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from .base import FREE
from .rfbi import RFBI


@dataclass(frozen=True)
class LRB(RFBI):
    """A laminated rubber bearing: the RFBI's spring and damper without its friction.

    Examples
    --------
    >>> iso = LRB.from_params("machine", {"period": 4.0, "damping": 0.08}, 1000.0)
    >>> round(iso.stiffness, 3), iso.mu, iso.switching, iso.initial_phase() == FREE
    (2467.401, 0.0, False, True)
    """

    type_name: ClassVar[str] = "lrb"
    phase_names: ClassVar[dict[int, str]] = {FREE: "elastic"}
    parameters: ClassVar[tuple[str, ...]] = ("period", "damping")

    @classmethod
    def from_params(cls, name: str, params: Mapping[str, Any], mass: float) -> "LRB":
        return cls.from_period(name, params["period"], params["damping"], 0.0, mass)
