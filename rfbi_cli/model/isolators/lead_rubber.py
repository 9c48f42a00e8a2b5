"""The lead-rubber bearing (NZ): bilinear hysteresis plus viscous damping.

``F = alpha k_0 s + (1 - alpha) k_0 z + c s'``, with ``z`` the elastic-perfectly-plastic part:
``|z| <= z_y = F_y / k_0``, ``z' = s'`` while elastic, ``z' = 0`` while yielding. As a
mechanism: a spring ``alpha k_0`` and the damper ``c`` in parallel with a spring
``k_h = (1 - alpha) k_0`` in series with a slider of strength ``Q = k_h z_y = (1 - alpha) F_y``
(the characteristic strength). The junction of the series spring and the slider is the
isolator's *internal coordinate* ``w`` (the plastic offset, ``z = s - w``).

Phases (codes of :mod:`.base`; the DOF always moves):

- ``STICK`` (*elastic*): the slider holds, ``w`` is held; ``F = k_0 s - k_h w + c s'``;
  ends when the slider's force ``k_h (s - w)`` reaches ``+Q`` or ``-Q`` (switching functions
  ``stick_limit+`` = Q - k_h (s - w), ``stick_limit-`` = Q + k_h (s - w)).
- ``SLIP_POS`` / ``SLIP_NEG`` (*yielding*): ``F = alpha k_0 s + sgn Q + c s'``, ``w = s - sgn z_y``;
  ends when s' returns to zero (``slip_end``), the bearing then unloads elastically.

Every phase is linear and the events are zero crossings of linear combinations of the
outputs, so the exact method applies as it stands. With ``F_y = 0`` the bearing is the
linear spring ``alpha k_0`` and the damper (it is yielding from the start and never
switches); with ``F_y`` too large to reach it is the linear bearing ``k_0, c`` (an LRB).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ...units import G
from .base import FREE, SLIP_NEG, SLIP_POS, SLIPS, STICK, NeededForce, linearised
from .rfbi import MARGIN, near_limit

#: Defaults of the parameters a config leaves out: post-yield stiffness ratio alpha, F_y / (M g).
DEFAULT_POST_YIELD_RATIO, DEFAULT_YIELD_RATIO = 0.1, 0.05


@dataclass(frozen=True)
class LeadRubber:
    """A lead-rubber bearing between two bodies.

    Parameters
    ----------
    name : str
        ``"machine"`` or ``"building"``.
    stiffness : float
        k_0, the initial (elastic) stiffness [N/m].
    damping : float
        c [N s/m].
    post_yield_ratio : float
        alpha = k_post / k_0.
    yield_force : float
        F_y [N], the force at first yield of the bilinear loop.
    carried_mass : float
        [kg].

    Examples
    --------
    >>> iso = LeadRubber.from_params("machine", {"period": 1.0, "damping": 0.0, "post_yield_ratio": 0.1,
    ...                                          "yield_ratio": 0.05}, 1000.0)
    >>> round(iso.stiffness), round(iso.internal_stiffness), round(iso.strength()[1], 3)
    (39478, 35531, 441.45)
    """

    type_name: ClassVar[str] = "lead_rubber"
    phase_names: ClassVar[dict[int, str]] = {STICK: "elastic", SLIP_POS: "yield+", SLIP_NEG: "yield-"}
    parameters: ClassVar[tuple[str, ...]] = ("period", "damping", "post_yield_ratio", "yield_ratio")
    #: Its series-slider law is not compiled: its runs handle their events in Python.
    compiled_law: ClassVar[str | None] = None

    name: str
    stiffness: float
    damping: float
    post_yield_ratio: float
    yield_force: float
    carried_mass: float

    @classmethod
    def from_params(cls, name: str, params: Mapping[str, Any], mass: float) -> "LeadRubber":
        """``omega_0^2 = k_0 / M`` from ``period`` (the elastic period T_0), ``c = 2 xi omega_0 M``,
        ``F_y = yield_ratio M g``."""
        omega = 2.0 * np.pi / params["period"]
        alpha = params.get("post_yield_ratio")
        ratio = params.get("yield_ratio")
        alpha = DEFAULT_POST_YIELD_RATIO if alpha is None else alpha
        ratio = DEFAULT_YIELD_RATIO if ratio is None else ratio
        return cls(name, omega**2 * mass, 2.0 * params["damping"] * omega * mass, alpha, ratio * mass * G, mass)

    # ------------------------------------------------------------------ the law's constants
    @property
    def internal_stiffness(self) -> float:
        """k_h = (1 - alpha) k_0."""
        return (1.0 - self.post_yield_ratio) * self.stiffness

    @property
    def yield_deformation(self) -> float:
        """z_y = F_y / k_0 [m]."""
        return self.yield_force / self.stiffness

    def strength(self) -> tuple[float, float]:
        """The slider's strength: the constant ``Q = (1 - alpha) F_y``."""
        return (0.0, (1.0 - self.post_yield_ratio) * self.yield_force)

    @property
    def switching(self) -> bool:
        """False when ``Q = 0`` (no yield force, or alpha = 1): a linear spring-damper."""
        return self.strength()[1] > 0.0

    # ------------------------------------------------------------------ phases
    def initial_phase(self) -> int:
        """Elastic at rest (yielding for good when Q = 0: only alpha k_0 acts)."""
        return STICK if self.switching else SLIP_POS

    def linearised_phase(self, linearisation: str = "slide+") -> int:
        """``stick``: elastic (k_0); ``slide+``/``slide-``: yielding (alpha k_0, the slider's
        constant force a load); ``free``: the slider removed, the same matrices as yielding."""
        phase = linearised(linearisation)
        if not self.switching:
            return SLIP_POS
        return SLIP_POS if phase == FREE else phase

    def sticks(self, phase: int) -> bool:
        """Never: the bearing's DOF moves in every phase."""
        return False

    series_plate: ClassVar[bool] = False

    def holds_internal(self, phase: int) -> bool:
        return phase == STICK

    def moves_internal(self, phase: int) -> bool:
        """Never: held while elastic, tied to the slip while yielding."""
        return False

    def internal_value(self, phase: int, slip: float, internal: float, normal: float) -> float:
        """Held while elastic; ``w = s - sgn z_y`` while yielding."""
        return internal if phase == STICK else slip - phase * self.yield_deformation

    def modify_phase(self, phase: int, M: np.ndarray, Bu: np.ndarray, row: int, normal: np.ndarray,
                     K: np.ndarray | None = None, C: np.ndarray | None = None, internal: int | None = None) -> None:
        """Yielding: the series spring drops out of K (``k_0 -> alpha k_0``) and the slider's
        ``sgn Q`` becomes a constant load. Elastic: nothing (the held w loads through K)."""
        if phase in SLIPS:
            K[row, row] = self.post_yield_stiffness
            Bu[row, 2] -= phase * self.strength()[1]

    @property
    def post_yield_stiffness(self) -> float:
        """``alpha k_0`` (where it and the damper are both zero, the yielding bearing's slip is
        an integrated DOF of the exact method, as a pure-friction slider's)."""
        return self.post_yield_ratio * self.stiffness

    # ------------------------------------------------------------------ switching
    def switching_functions(self, phase: int) -> tuple[str, ...]:
        if not self.switching:
            return ()
        return ("stick_limit+", "stick_limit-") if phase == STICK else ("slip_end",)

    def switching_row(self, kind: str, phase: int) -> dict[str, float]:
        """``stick_limit+-``: ``Q -+ k_h (s - w)`` (channels ``strength_`` and ``stick_force_``,
        the slider's force); ``slip_end``: ``sgn s'``."""
        if kind == "slip_end":
            return {f"slip_{self.name}_vel": phase}
        return {f"strength_{self.name}": 1.0, f"stick_force_{self.name}": -1.0 if kind == "stick_limit+" else 1.0}

    def event_phase(self, kind: str, phase: int, velocity: float, needed: NeededForce) -> tuple[int, float]:
        """The slider's strength reached: yielding in that direction; the velocity back at
        zero: elastic unloading. The velocity is continuous (the DOF keeps moving)."""
        if kind == "slip_end":
            return STICK, velocity
        return (SLIP_POS if kind == "stick_limit+" else SLIP_NEG), velocity

    def next_phase(self, phase: int, force_needed: float, normal: float, velocity: float) -> int:
        """``force_needed`` is the slider's force ``k_h (s - w)``: elastic until it passes ``+-Q``
        by more than the margin of a decision (:data:`~.rfbi.MARGIN`: the force is ``Q`` to
        round-off just after an unloading, and the exact method's event has already put
        the bearing in yield when it reaches ``Q``); yielding until the velocity is zero
        or turns against the yield."""
        if not self.switching:
            return phase
        Q = self.strength()[1] * (1.0 + MARGIN)
        if phase == STICK:
            return SLIP_POS if force_needed > Q else SLIP_NEG if force_needed < -Q else STICK
        return STICK if velocity == 0.0 or velocity * phase < 0.0 else phase

    def marginal(self, force_needed: float, normal: float) -> bool:
        return near_limit(force_needed, self.strength()[1])

    # ------------------------------------------------------------------ energy
    def dissipated_power(self, phase: int, velocity: np.ndarray, normal: np.ndarray) -> np.ndarray | None:
        """``Q |s'|`` while yielding (the slider's work; the series spring's energy is strain)."""
        if phase not in SLIPS or not self.switching:
            return None
        return velocity * phase * self.strength()[1]
