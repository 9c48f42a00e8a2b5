"""What an isolator type provides to the coupled equations and to the integrators.

An isolator joins a lower and an upper body through its one slip coordinate ``s`` (a DOF
of :class:`~rfbi_cli.model.system.CoupledSystem`). Its behaviour is piecewise linear: in
each *phase* the coupled equations are linear, and the isolator says

- how the phase changes the equations: whether its DOF is held (:meth:`~IsolatorType.sticks`)
  and the terms it adds to its row of the mass matrix and of the input matrix
  (:meth:`~IsolatorType.modify_phase`);
- which *switching functions* end the phase (:meth:`~IsolatorType.switching_functions`),
  each a linear combination of output channels (:meth:`~IsolatorType.switching_row`); an
  event is one of them turning negative;
- the phase it takes at an event (:meth:`~IsolatorType.event_phase`), when the phases are
  made consistent (:meth:`~IsolatorType.next_phase`) and the margin inside which a decision
  already taken at an instant stands (:meth:`~IsolatorType.marginal`);
- the power it dissipates, for the energy account (:meth:`~IsolatorType.dissipated_power`);
- an *internal coordinate* where its law has one (a plastic offset, the slip of a friction
  plate in series with a spring: :attr:`~IsolatorType.internal_stiffness` > 0). It is a
  coordinate of z with no mass that never moves on its own: held, like a sticking slip,
  in the phases where :meth:`~IsolatorType.holds_internal` says so (its spring then
  loads the isolator's DOF with a constant force), and set by the isolator at each of its
  phase changes (:meth:`~IsolatorType.internal_value`). Where the law makes it a state
  (:meth:`~IsolatorType.moves_internal`: the EDF's plate sliding against a damped elastomer,
  a first-order motion) it is a DOF of the phase whose *velocity* carries its value (its
  position is unobserved; the system keeps the coordinate's value in z as well).

A phase is a small integer; the codes below are shared by every type, so that the
transition counters and the phase columns of a history read alike.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import ClassVar, Protocol

import numpy as np

#: Phase codes: held, sliding with s' > 0, sliding with s' < 0, without friction.
STICK, SLIP_POS, SLIP_NEG, FREE = 0, 1, -1, 2
#: How the eigen analysis may linearise an isolator: held (``stick``), sliding for good in one
#: direction (``slide+``, the paper's sgn = +1; ``slide-``), or sliding without friction
#: (``free``: the spring and damper alone).
LINEARISATIONS: tuple[str, ...] = ("stick", "slide+", "slide-", "free")
#: The sliding phases; a sliding phase's code is the sign of its slip velocity.
SLIPS = (SLIP_POS, SLIP_NEG)
#: The phase names of a history's ``phase_<isolator>`` columns.
PHASE_NAMES: dict[int, str] = {STICK: "stick", SLIP_POS: "slip+", SLIP_NEG: "slip-", FREE: "free"}
#: The phase each linearisation puts a switching isolator in (a type may map one elsewhere).
LINEARISED_PHASES: dict[str, int] = {"stick": STICK, "slide+": SLIP_POS, "slide-": SLIP_NEG, "free": FREE}


def linearised(linearisation: str) -> int:
    """The phase of ``linearisation`` (:data:`LINEARISED_PHASES`), checked against :data:`LINEARISATIONS`.

    Examples
    --------
    >>> linearised("slide-") == SLIP_NEG
    True
    """
    if linearisation not in LINEARISATIONS:
        raise ValueError(f"expected one of {', '.join(LINEARISATIONS)}, got {linearisation!r}")
    return LINEARISED_PHASES[linearisation]

#: ``needed(phase) -> (F, N)``: the force the isolator's constraint needs and its normal
#: force, with the isolator put in ``phase`` and every other isolator kept as it is.
NeededForce = Callable[[int], tuple[float, float]]


def compiled_law(iso) -> str | None:
    """The friction law an isolator's type declares for the exact solver's compiled event
    path: its optional class attribute ``compiled_law`` (``"coulomb"``: the RFBI's law,
    :func:`~rfbi_cli.model.isolators.rfbi.next_phase`, with the friction coefficient and
    the marginal rule's margin of its ``law_parameters()``), None where it declares none
    (a run with it handles its events in Python). Optional, so that a type written
    without the compiled path in mind stays a complete :class:`IsolatorType`.

    Examples
    --------
    >>> from rfbi_cli.model.isolators import RFBI, LeadRubber
    >>> compiled_law(RFBI), compiled_law(LeadRubber), compiled_law(object())
    ('coulomb', None, None)
    """
    return getattr(iso, "compiled_law", None)


class IsolatorType(Protocol):
    """The interface of an isolator type (see :data:`rfbi_cli.model.isolators.ISOLATOR_TYPES`).

    Attributes
    ----------
    name : str
        The site (``"machine"`` or ``"building"``); output channels ``normal_<name>``,
        ``stick_force_<name>``, ``slip_<name>`` and ``slip_<name>_vel`` are its own.
    stiffness, damping : float
        The linear spring and damper on its DOF [N/m, N s/m].
    carried_mass : float
        The mass whose weight it carries [kg].
    phase_names : mapping of int to str
        The names of its phases.
    """

    type_name: ClassVar[str]
    phase_names: ClassVar[Mapping[int, str]]
    name: str
    stiffness: float
    damping: float
    carried_mass: float

    @property
    def switching(self) -> bool:
        """False for an isolator that keeps one phase throughout (a linear spring-damper)."""
        ...

    def initial_phase(self) -> int:
        """Its phase at rest, when a run starts."""
        ...

    def linearised_phase(self, linearisation: str = "slide+") -> int:
        """Its phase in the eigen analysis's linearisation (one of :data:`LINEARISATIONS`)."""
        ...

    def sticks(self, phase: int) -> bool:
        """Whether its DOF is held (removed from the equations) in ``phase``."""
        ...

    def modify_phase(self, phase: int, M: np.ndarray, Bu: np.ndarray, row: int, normal: np.ndarray,
                     K: np.ndarray | None = None, C: np.ndarray | None = None, internal: int | None = None) -> None:
        """Add its terms to its ``row`` of a phase's mass matrix ``M``, input matrix ``Bu``
        (columns ``x_g''``, ``y_g''``, 1), stiffness matrix ``K`` and damping matrix ``C``, in
        place (and to the row ``internal`` of its internal coordinate where that moves in
        ``phase``). ``normal`` is the normal-force row ``n`` on the phase's free DOFs
        (``N = m (g + y_g'') + n . z''``)."""
        ...

    # ------------------------------------------------------------------ internal coordinate
    internal_stiffness: float
    """k_h of the spring between its DOF and its internal coordinate w (0: it has none):
    the coupled K gets ``k_h`` on (w, w) and ``-k_h`` on (s, w), (w, s)."""

    def holds_internal(self, phase: int) -> bool:
        """Whether its internal coordinate is held (its spring acting) in ``phase``."""
        ...

    def moves_internal(self, phase: int) -> bool:
        """Whether its internal coordinate is a moving state in ``phase`` (a free DOF whose
        velocity carries the coordinate's value; False for every type but the EDF)."""
        ...

    series_plate: bool
    """True where its slider is a plate in series with a damped spring (the EDF): the
    slider's velocity is an internal state, the DOF's velocity never jumps at its events,
    and its phase follows from the plate's force (``stick_force``) and strength alone."""

    def internal_value(self, phase: int, slip: float, internal: float, normal: float) -> float:
        """The internal coordinate in ``phase`` at slip ``slip`` (normal force ``normal``):
        the held value where it is held, else the value its law ties to the slip."""
        ...

    def strength(self) -> tuple[float, float]:
        """Its slider's strength as ``(a, b)``: ``a N + b`` (the RFBI: ``(mu, 0)``); the channel
        ``strength_<name>`` of an isolator with an internal coordinate."""
        ...

    def switching_functions(self, phase: int) -> tuple[str, ...]:
        """The kinds of switching function that watch it in ``phase``."""
        ...

    def switching_row(self, kind: str, phase: int) -> dict[str, float]:
        """Switching function ``kind`` in ``phase`` as coefficients of output channels."""
        ...

    def event_phase(self, kind: str, phase: int, velocity: float, needed: NeededForce) -> tuple[int, float]:
        """The phase after its switching function ``kind`` fired, and its slip velocity then."""
        ...

    def next_phase(self, phase: int, force_needed: float, normal: float, velocity: float) -> int:
        """The phase it takes given the force holding it would need, its normal force and
        its slip velocity (zero when held or at the end of a slip)."""
        ...

    def marginal(self, force_needed: float, normal: float) -> bool:
        """Whether the force is so close to its limit that a phase already changed at this
        instant is kept (round-off must not make the phases flicker)."""
        ...

    def dissipated_power(self, phase: int, velocity: np.ndarray, normal: np.ndarray) -> np.ndarray | None:
        """The power its friction takes out, ``s' F`` (None: no friction acts in ``phase``)."""
        ...
