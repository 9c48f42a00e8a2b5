"""The EDF bearing (Electricite de France): a damped elastomer in series with a friction plate.

The elastomer (spring ``k_b``, damper ``c_b``, from the period and damping ratio as for the
RFBI) joins the isolator's DOF ``s`` to a friction plate whose slip ``p`` is the isolator's
internal coordinate; the elastomer's deformation is ``e = s - p`` and its force, the force
of the bearing,

    F = k_b (s - p) + c_b (s' - p').

The plate holds while ``|F| < mu N(t)`` and slides at ``F = mu N(t) sgn(p')`` otherwise, ``N``
the bearing's normal force with the vertical excitation and the rotor's vertical inertia
(``N = M (g + y_g'') + n . z''``, as for the RFBI). Phases (codes of :mod:`.base`; the DOF
``s`` moves in all of them and its velocity never jumps):

- ``STICK``: ``p' = 0``, p held; ``F = k_b (s - p) + c_b s'`` (the held p loads s through
  the spring). Ends when the force the plate must hold, ``F_h = k_b (s - p) + c_b s'``
  (channel ``stick_force_<site>``), reaches ``+-mu N`` (``stick_limit+-``), or at uplift.
- ``SLIP_POS`` / ``SLIP_NEG``: ``F = +-mu N`` acts on s (the RFBI's sliding friction, with no
  spring or damper of its own there), and the plate moves by the first-order law
  ``c_b p' = k_b (s - p) + c_b s' -+ mu N``, i.e. ``c_b p' = F_h -+ mu N``: p is a state.
  Ends when ``p'`` returns to zero, ``sgn F_h - mu N`` turning negative (``slip_end``),
  or at uplift. At that instant ``|F_h| = mu N`` and F_h is decreasing, so the plate sticks
  (a reversal needs ``F_h`` to reach the opposite limit: from ``STICK``, with the RFBI's
  decision margin, :data:`~.rfbi.MARGIN`).
- ``FREE``: uplift (``N <= 0``): no friction, the plate follows ``c_b p' = F_h``, ``F = 0``;
  landing (``-N`` negative) sticks or slides as ``F_h`` against ``mu N`` says.

While the plate moves, the elastomer's deformation ``e = s - p`` obeys ``c_b e' + k_b e = F``
with ``F = +-mu N`` (0 when free): a first-order law that does not involve s. It enters the
second-order coupled equations through a DOF ``Q`` on the internal coordinate's slot with
``Q' = e`` (:meth:`EDF.modify_phase`): ``c_b Q'' + k_b Q' = +-mu N`` (mass ``c_b``, damping
``k_b``, nothing depends on Q itself), so the slot's velocity carries e, ``p = s - Q'`` and
``p' = s' - Q''``. (A slot carrying p itself, ``c_b P'' + k_b P' = k_b s + c_b s' -+ mu N``,
makes the slip's centring pair near zero and the unobserved position of P nearly
parallel modes: an ill-conditioned decomposition that cost 3e-5 of the energy balance.)
The system moves the coordinate's outputs to ``z_s - v_w`` in these phases and keeps p in z
(:meth:`~rfbi_cli.model.system.CoupledSystem.carry_internal`); at a phase change the
value passes between the held coordinate and the slot's velocity
(:meth:`~rfbi_cli.model.system.CoupledSystem.switch_internal`). In the sliding phases s
has no spring or damper: as a pure-friction slider's, its slip is then an integrated DOF of
the exact method (no force depends on it; docs/model.md, "Pure friction without a spring"),
not monotone (s' is not a switching function of these phases), so its peak between samples
is bounded and searched.

``c_b = 0`` (``damping: 0``) is refused: the plate's law then ties ``p = s - sgn mu N / k_b``
and its stop ``p' = 0`` involves the jerk of N. With ``mu -> infinity`` the plate never
slides (an LRB of ``k_b, c_b``); with ``k_b -> infinity`` (a rigid elastomer) it is the
pure-friction slider at ``mu N(t)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .base import FREE, PHASE_NAMES, SLIP_NEG, SLIP_POS, SLIPS, STICK, NeededForce, linearised
from .rfbi import MARGIN, add_friction_terms, near_limit, slip_direction


@dataclass(frozen=True)
class EDF:
    """An EDF bearing between two bodies.

    Parameters
    ----------
    name : str
        ``"machine"`` or ``"building"``.
    stiffness, damping : float
        The elastomer's k_b [N/m] and c_b [N s/m] (c_b > 0).
    mu : float
        The plate's friction coefficient (> 0).
    carried_mass : float
        [kg].

    Examples
    --------
    >>> iso = EDF.from_params("machine", {"period": 4.0, "damping": 0.08, "mu": 0.1}, 1000.0)
    >>> round(iso.internal_stiffness, 3), round(iso.damping, 3), iso.strength()
    (2467.401, 251.327, (0.1, 0.0))
    """

    type_name: ClassVar[str] = "edf"
    phase_names: ClassVar[dict[int, str]] = PHASE_NAMES
    parameters: ClassVar[tuple[str, ...]] = ("period", "damping", "mu")
    series_plate: ClassVar[bool] = True

    name: str
    stiffness: float
    damping: float
    mu: float
    carried_mass: float

    @classmethod
    def from_params(cls, name: str, params: Mapping[str, Any], mass: float) -> "EDF":
        """``k_b = omega_b^2 M``, ``c_b = 2 xi_b omega_b M`` (the RFBI's Eq. 19), the plate's ``mu``."""
        omega = 2.0 * np.pi / params["period"]
        return cls(name, omega**2 * mass, 2.0 * params["damping"] * omega * mass, params["mu"], mass)

    # ------------------------------------------------------------------ the law's constants
    @property
    def internal_stiffness(self) -> float:
        """The elastomer's k_b, between the DOF and the plate."""
        return self.stiffness

    def strength(self) -> tuple[float, float]:
        """The plate's strength ``mu N``."""
        return (self.mu, 0.0)

    @property
    def switching(self) -> bool:
        return True

    # ------------------------------------------------------------------ phases
    def initial_phase(self) -> int:
        return STICK

    def linearised_phase(self, linearisation: str = "slide+") -> int:
        """``stick``: the plate held (the elastomer, an LRB); ``slide+-``: sliding that way;
        ``free``: sliding without friction."""
        return linearised(linearisation)

    def sticks(self, phase: int) -> bool:
        """Never: the bearing's DOF moves in every phase."""
        return False

    def holds_internal(self, phase: int) -> bool:
        return phase == STICK

    def moves_internal(self, phase: int) -> bool:
        """The plate moves (a first-order state) while sliding or free."""
        return phase != STICK

    def internal_value(self, phase: int, slip: float, internal: float, normal: float) -> float:
        """The plate's slip: a state in every phase (held, or moving on its own law)."""
        return internal

    def modify_phase(self, phase: int, M: np.ndarray, Bu: np.ndarray, row: int, normal: np.ndarray,
                     K: np.ndarray | None = None, C: np.ndarray | None = None, internal: int | None = None) -> None:
        """Stuck: nothing (the elastomer's k_b and c_b on s, the held p's load through K).
        Sliding (free: without the friction terms): on s the elastomer is replaced by
        ``F = sgn mu N`` (the RFBI's friction terms, no spring); on the slot ``Q``
        (``Q' = e = s - p``), ``c_b Q'' + k_b Q' = sgn mu N``."""
        if phase == STICK:
            return
        w, kb, cb = internal, self.stiffness, self.damping
        K[row, row] = 0.0
        K[row, w] = K[w, w] = K[w, row] = 0.0
        C[row, row] -= cb
        C[w, w] = kb
        M[w, w] += cb
        if phase in SLIPS:
            ms = self.mu * phase
            for r, sign in ((row, 1.0), (w, -1.0)):
                add_friction_terms(M, Bu, r, sign * ms, normal, self.carried_mass)

    # ------------------------------------------------------------------ switching
    def switching_functions(self, phase: int) -> tuple[str, ...]:
        if phase == STICK:
            return ("stick_limit+", "stick_limit-", "uplift")
        if phase in SLIPS:
            return ("slip_end", "uplift")
        return ("landing",)

    def switching_row(self, kind: str, phase: int) -> dict[str, float]:
        """``stick_limit+-``: ``mu N -+ F_h``; ``slip_end``: ``sgn F_h - mu N`` (= ``sgn c_b p'``);
        ``uplift``: N; ``landing``: -N."""
        force, strength, normal = f"stick_force_{self.name}", f"strength_{self.name}", f"normal_{self.name}"
        if kind == "slip_end":
            return {force: float(phase), strength: -1.0}
        if kind.startswith("stick_limit"):
            return {strength: 1.0, force: -1.0 if kind == "stick_limit+" else 1.0}
        return {normal: 1.0 if kind == "uplift" else -1.0}

    def event_phase(self, kind: str, phase: int, velocity: float, needed: NeededForce) -> tuple[int, float]:
        """A stick limit reached: the plate slides that way; ``p'`` back at zero: it sticks;
        uplift: free; landing: as the plate's force says. The DOF's velocity is kept."""
        if kind == "slip_end":
            return STICK, velocity
        if kind.startswith("stick_limit"):
            return (SLIP_POS if kind == "stick_limit+" else SLIP_NEG), velocity
        if kind == "uplift":
            return FREE, velocity
        F, N = needed(phase)  # landing
        return self.next_phase(STICK, F, max(N, np.finfo(float).tiny), velocity), velocity

    def next_phase(self, phase: int, force_needed: float, normal: float, velocity: float) -> int:
        """From the plate's force ``F_h`` (``force_needed``) and strength ``mu N`` alone: free
        under uplift; sliding while ``sgn F_h >= mu N`` (to the margin), else stuck; stuck
        until ``|F_h|`` passes ``mu N`` by the margin, then sliding in its direction."""
        if normal <= 0.0:
            return FREE
        limit = self.mu * normal
        if phase in SLIPS:
            return phase if phase * force_needed >= limit * (1.0 - MARGIN) else STICK
        return slip_direction(force_needed) if abs(force_needed) > limit * (1.0 + MARGIN) else STICK

    def marginal(self, force_needed: float, normal: float) -> bool:
        return normal > 0 and near_limit(force_needed, self.mu * normal)

    # ------------------------------------------------------------------ energy
    def dissipated_power(self, phase: int, velocity: np.ndarray, normal: np.ndarray) -> np.ndarray | None:
        """``p' F = p' mu sgn N`` while sliding, ``velocity`` the plate's ``p'`` (the energy
        account passes it: the elastomer's damper works on ``e' = s' - p'``)."""
        if phase not in SLIPS:
            return None
        return velocity * self.mu * phase * normal
