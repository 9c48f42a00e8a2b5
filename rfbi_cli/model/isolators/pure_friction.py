"""The pure-friction isolator (P-F): Coulomb friction ``mu N`` alone, no spring, no damper.

The friction law is the RFBI's (:mod:`.rfbi`: stick while ``|F| < mu N``, slide at
``mu N sgn(s')``, stick or reverse when the slip velocity returns to zero), with k = c = 0.

While it slides (or is lifted off) no force depends on its slip s nor on s': (s, s') form a
Jordan block of the phase's state matrix, which the exact method's modal form
``e^{lambda t}`` cannot represent. The exact method therefore keeps s out of the phase's
first-order state (:attr:`~rfbi_cli.model.system.Phase.integrated`): its velocity is a
state (the rigid sliding mode, one simple zero eigenvalue) and s its integral in closed
form (docs/model.md, "Pure friction without a spring"). No spring is added: the law is exact.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from .rfbi import RFBI


@dataclass(frozen=True)
class PureFriction(RFBI):
    """A pure-friction slider (the RFBI's friction law with k = c = 0).

    Examples
    --------
    >>> iso = PureFriction.from_params("building", {"mu": 0.1}, 1000.0)
    >>> iso.stiffness, iso.damping, iso.mu
    (0.0, 0.0, 0.1)
    """

    type_name: ClassVar[str] = "pure_friction"
    parameters: ClassVar[tuple[str, ...]] = ("mu",)

    @classmethod
    def from_params(cls, name: str, params: Mapping[str, Any], mass: float) -> "PureFriction":
        return cls(name, 0.0, 0.0, params["mu"], mass)
