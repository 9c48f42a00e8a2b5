"""The RFBI isolator: its parameters and the friction law (docs/model.md sections 4-5, 11).

This module is the one place the friction law lives. An isolator joins a lower and an
upper body through a linear spring k, a linear damper c and Coulomb friction of one
coefficient mu (static = kinetic). ``F`` is the friction term as it stands on the
left-hand side of the equation of the upper body (the force on that body is ``-F``).

Phases:

- ``STICK``: s' = s'' = 0, s keeps its value; F is the force the constraint needs;
  holds while ``|F| < mu N``.
- ``SLIP_POS`` / ``SLIP_NEG``: ``F = mu N sgn(s')``; ends when s' returns to zero, then
  sticks if ``|F_needed| < mu N`` and reverses otherwise.
- ``FREE``: no friction: ``mu = 0`` (a linear spring-damper), or uplift (N <= 0).

Switching functions (an event is one turning negative): ``slip_end`` (sgn(s') s' of a
sliding isolator), ``stick_limit+`` and ``stick_limit-`` (mu N - F and mu N + F of a
sticking one), ``uplift`` (N of either) and ``landing`` (-N of an isolator that lifted off).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ...units import G
from .base import FREE, PHASE_NAMES, SLIP_NEG, SLIP_POS, SLIPS, STICK, NeededForce, linearised

#: Relative margin of ``|F| = mu N`` inside which a phase changed at an instant is kept.
MARGIN = 1e-7


@dataclass(frozen=True)
class RFBI:
    """One RFBI between two bodies.

    Parameters
    ----------
    name : str
        ``"machine"`` or ``"building"``.
    stiffness, damping : float
        k_b [N/m] and c_b [N s/m] (from the period and damping ratio, paper Eq. 19).
    mu : float
        Friction coefficient.
    carried_mass : float
        The mass whose weight the isolator carries [kg] (m_R + m_bR, or M_t).

    Examples
    --------
    >>> iso = RFBI.from_period("machine", 4.0, 0.08, 0.1, 1000.0)
    >>> round(iso.stiffness, 3), round(iso.damping, 3)
    (2467.401, 251.327)
    """

    type_name: ClassVar[str] = "rfbi"
    phase_names: ClassVar[dict[int, str]] = PHASE_NAMES
    #: The config keys of ``isolators.<site>`` this type reads (besides ``type`` and the mat's mass).
    parameters: ClassVar[tuple[str, ...]] = ("period", "damping", "mu")
    #: The compiled event path implements this law (:func:`~.base.compiled_law`).
    compiled_law: ClassVar[str | None] = "coulomb"

    name: str
    stiffness: float
    damping: float
    mu: float
    carried_mass: float

    @classmethod
    def from_period(cls, name: str, period: float, damping_ratio: float, mu: float, mass: float) -> "RFBI":
        """``omega_b^2 = k_b / m`` and ``2 xi_b omega_b = c_b / m`` (paper Eq. 19)."""
        omega = 2.0 * np.pi / period
        return cls(name, omega**2 * mass, 2.0 * damping_ratio * omega * mass, mu, mass)

    @classmethod
    def from_params(cls, name: str, params: Mapping[str, Any], mass: float) -> "RFBI":
        """The isolator of the config keys :attr:`parameters` (``params``) carrying ``mass``."""
        return cls.from_period(name, params["period"], params["damping"], params["mu"], mass)

    @property
    def frictionless(self) -> bool:
        return self.mu == 0.0

    @property
    def switching(self) -> bool:
        return not self.frictionless

    # ------------------------------------------------------------------ phases
    def initial_phase(self) -> int:
        """Sticking at rest (free throughout when frictionless)."""
        return FREE if self.frictionless else STICK

    def linearised_phase(self, linearisation: str = "slide+") -> int:
        """The phase of ``linearisation``: ``slide+`` (the paper's: sliding with sgn = +1),
        ``slide-``, ``stick`` (held) or ``free`` (no friction); free whatever it is if mu = 0."""
        phase = linearised(linearisation)
        return FREE if self.frictionless else phase

    def sticks(self, phase: int) -> bool:
        return phase == STICK

    def rubbing(self, phase: int) -> bool:
        """Whether friction acts in ``phase`` (sliding, mu > 0)."""
        return phase in SLIPS and not self.frictionless

    #: No internal coordinate (:class:`~.base.IsolatorType`).
    internal_stiffness: ClassVar[float] = 0.0

    #: Its slider is in the load path (not a plate in series: :class:`~.base.IsolatorType`).
    series_plate: ClassVar[bool] = False

    def holds_internal(self, phase: int) -> bool:
        return False

    def moves_internal(self, phase: int) -> bool:
        return False

    def internal_value(self, phase: int, slip: float, internal: float, normal: float) -> float:
        return internal

    def strength(self) -> tuple[float, float]:
        return (self.mu, 0.0)

    def modify_phase(self, phase: int, M: np.ndarray, Bu: np.ndarray, row: int, normal: np.ndarray,
                     K: np.ndarray | None = None, C: np.ndarray | None = None, internal: int | None = None) -> None:
        """While sliding, ``F = mu sgn N`` with ``N = m (g + y_g'') + n . z''``: ``mu sgn n`` joins
        the mass row, ``-mu sgn m`` the ``y_g''`` input and ``-mu sgn m g`` the constant one."""
        if not self.rubbing(phase):
            return
        add_friction_terms(M, Bu, row, self.mu * phase, normal, self.carried_mass)

    # ------------------------------------------------------------------ switching
    def switching_functions(self, phase: int) -> tuple[str, ...]:
        if self.frictionless:
            return ()
        if phase in SLIPS:
            return ("slip_end", "uplift")
        if phase == STICK:
            return ("stick_limit+", "stick_limit-", "uplift")
        return ("landing",)

    def switching_row(self, kind: str, phase: int) -> dict[str, float]:
        normal = f"normal_{self.name}"
        if kind == "slip_end":
            return {f"slip_{self.name}_vel": phase}
        if kind.startswith("stick_limit"):
            return {normal: self.mu, f"stick_force_{self.name}": -1.0 if kind == "stick_limit+" else 1.0}
        if kind == "uplift":
            return {normal: 1.0}
        return {normal: -1.0}  # landing

    def event_phase(self, kind: str, phase: int, velocity: float, needed: NeededForce) -> tuple[int, float]:
        """A stick limit reached starts a slip in the direction of the force; a slip velocity
        back at zero (set to exactly zero, the located root) sticks or reverses by the
        friction law; N <= 0 frees it; a landing takes the phase of its velocity, or sticks
        or slips at zero velocity as the force says."""
        if kind == "slip_end":
            F, N = needed(STICK)
            return self.next_phase(phase, F, N, 0.0), 0.0
        if kind.startswith("stick_limit"):
            F, N = needed(phase)
            return (FREE if N <= 0.0 else slip_direction(F)), velocity
        if kind == "uplift":
            return FREE, velocity
        F, N = needed(STICK if velocity == 0.0 else phase)  # landing
        return self.next_phase(phase, F, max(N, np.finfo(float).tiny), velocity), velocity

    def next_phase(self, phase: int, force_needed: float, normal: float, velocity: float) -> int:
        """See :func:`next_phase`."""
        return next_phase(phase, self.mu, force_needed, normal, velocity)

    def law_parameters(self) -> tuple[float, float]:
        """``(mu, MARGIN)``: what the compiled event path needs of :meth:`next_phase`,
        :meth:`event_phase` and :meth:`marginal`."""
        return (self.mu, MARGIN)

    def marginal(self, force_needed: float, normal: float) -> bool:
        """``|F|`` within :data:`MARGIN` of ``mu N`` (and N > 0)."""
        return near_limit(force_needed, self.mu * normal) and normal > 0

    # ------------------------------------------------------------------ energy
    def dissipated_power(self, phase: int, velocity: np.ndarray, normal: np.ndarray) -> np.ndarray | None:
        """``s' F = s' mu sgn N`` while sliding (``mu N |s'|`` when sgn matches s')."""
        if not self.rubbing(phase):
            return None
        return velocity * self.mu * phase * normal


def add_friction_terms(M: np.ndarray, Bu: np.ndarray, row: int, ms: float, normal: np.ndarray, mass: float) -> None:
    """Sliding friction ``ms N`` (``ms = mu sgn``) with ``N = m (g + y_g'') + n . z''`` in a
    phase's ``row``: ``ms n`` joins the mass row, ``-ms m`` the ``y_g''`` input and ``-ms m g``
    the constant one."""
    M[row, :] += ms * normal
    Bu[row, 1] -= ms * mass
    Bu[row, 2] -= ms * mass * G


def near_limit(force_needed: float, limit: float) -> bool:
    """``|F|`` within :data:`MARGIN` of a limit (``mu N``, a yield force): an instant where the
    phase a law gives may be kept (the marginal rule).

    Examples
    --------
    >>> near_limit(100.0 * (1 + 1e-8), 100.0), near_limit(100.0 * (1 + 1e-6), 100.0)
    (True, False)
    """
    return abs(abs(force_needed) - limit) <= MARGIN * abs(limit)


def stick_holds(force_needed: float, mu: float, normal: float) -> bool:
    """Stick lasts while ``|F| < mu N`` (and N > 0: under uplift nothing holds)."""
    return normal > 0.0 and abs(force_needed) < mu * normal


def slip_direction(force_needed: float) -> int:
    """A slip starts with ``sgn(s') = sgn(F)`` (paper Eq. 18)."""
    return SLIP_POS if force_needed > 0.0 else SLIP_NEG


def next_phase(phase: int, mu: float, force_needed: float, normal: float, velocity: float) -> int:
    """The phase an isolator takes at an event, given the force sticking would need.

    ``velocity`` is the slip velocity at the event (zero after a stick or at the end of a
    slip). A frictionless isolator is always ``FREE``; uplift (N <= 0) makes any isolator
    free; at zero velocity the isolator sticks when friction can hold it and slips
    (starts, or reverses) in the direction of the needed force otherwise.

    Examples
    --------
    >>> next_phase(STICK, 0.1, 50.0, 1000.0, 0.0) == STICK
    True
    >>> next_phase(STICK, 0.1, -150.0, 1000.0, 0.0) == SLIP_NEG
    True
    >>> next_phase(SLIP_POS, 0.1, -150.0, 1000.0, 0.0) == SLIP_NEG   # a reversal
    True
    """
    if mu == 0.0 or normal <= 0.0:
        return FREE
    if velocity != 0.0:
        return SLIP_POS if velocity > 0.0 else SLIP_NEG
    if stick_holds(force_needed, mu, normal):
        return STICK
    return slip_direction(force_needed)
