"""Isolator types behind one interface (:class:`~.base.IsolatorType`), by type name.

A new type (a friction pendulum, a lead-rubber bearing...) is one module here and one
line in :data:`ISOLATOR_TYPES`.
"""

from __future__ import annotations

from .base import FREE, LINEARISATIONS, PHASE_NAMES, SLIP_NEG, SLIP_POS, SLIPS, STICK, IsolatorType, NeededForce
from .edf import EDF
from .friction_pendulum import FrictionPendulum
from .lead_rubber import LeadRubber
from .lrb import LRB
from .pure_friction import PureFriction
from .rfbi import RFBI

#: Isolator type name -> class.
ISOLATOR_TYPES: dict[str, type] = {
    RFBI.type_name: RFBI,
    PureFriction.type_name: PureFriction,
    LRB.type_name: LRB,
    LeadRubber.type_name: LeadRubber,
    EDF.type_name: EDF,
    FrictionPendulum.type_name: FrictionPendulum,
}
#: The type of every isolator until the config names one.
DEFAULT_TYPE = RFBI.type_name

__all__ = ["DEFAULT_TYPE", "EDF", "FREE", "FrictionPendulum", "LRB", "LeadRubber", "PureFriction", "ISOLATOR_TYPES", "IsolatorType", "LINEARISATIONS", "NeededForce", "PHASE_NAMES", "RFBI",
           "SLIPS", "SLIP_NEG", "SLIP_POS", "STICK"]
