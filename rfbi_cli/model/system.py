"""The coupled machine-building-isolator equations (docs/model.md section 5).

Relative coordinates ``z = [s_s, u_1..u_p, s_R, q]``: the building mat's slip on the
ground, the floors relative to the mat, the machine mat's slip on floor N, the rotor
relative to its mat. Absolute velocities are ``T z' + b_x x_g' + b_y y_g'`` (bodies
ordered mat, floors, machine mat, rotor DOFs), so the kinetic energy gives

    M_z = T^T M_abs T,   P_x = T^T M_abs b_x,   P_y = T^T M_abs b_y,

and Lagrange's equations are ``M_z z'' + C_z z' + K_z z = -P_x x_g'' - P_y y_g'' - sum_j e_j F_j``
with the friction terms F_j of the isolators (see :mod:`rfbi_cli.model.isolators`). The normal
forces carry the rotor's vertical inertia: ``N_j = m_j (g + y_g'') + n^T z''`` with
``n^T z'' = r_y^T M^R q''``.

Every configuration is the same system: an isolator that the configuration does not
have is *locked*, its DOF removed for good; an isolator that sticks has its DOF removed
for the phase. A *phase* is the tuple of the active isolators' states. The configurations
are every choice of the isolator sites (:data:`ISOLATOR_NAMES`) that have an isolator.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg as sla

from ..units import G
from .building import Building
from .isolators import DEFAULT_TYPE, IsolatorType
from .rotor import UX, UY, Rotor, dof

#: The isolator sites, in the order of the per-isolator columns of a result row.
ISOLATOR_NAMES: tuple[str, ...] = ("machine", "building")
#: What each site's isolator carries, as the configuration ids name it (docs/model.md section 1).
SITE_BODIES: dict[str, str] = {"machine": "rotor", "building": "structure"}


def configuration_id(active: Sequence[bool]) -> str:
    """The id of the configuration with an isolator at the sites ``active`` (in the order
    of :data:`ISOLATOR_NAMES`): ``fixed`` without any, else each body followed by its
    isolator type, ``rotor-rfbi-structure`` say.

    Examples
    --------
    >>> configuration_id((False, True)), configuration_id((False, False))
    ('rotor-structure-rfbi', 'fixed')
    """
    if not any(active):
        return "fixed"
    return "-".join(SITE_BODIES[name] + (f"-{DEFAULT_TYPE}" if on else "") for name, on in zip(ISOLATOR_NAMES, active))


#: Configuration id -> whether each site of :data:`ISOLATOR_NAMES` has its isolator
#: (machine on its own RFBI, building on an RFBI) (docs/model.md section 1).
CONFIGURATIONS: dict[str, tuple[bool, ...]] = {
    configuration_id(active): active for active in itertools.product((False, True), repeat=len(ISOLATOR_NAMES))
}


@dataclass(frozen=True)
class Parts:
    """The physical parts of a case, independent of the configuration and the speed.

    ``rotor`` is None for a rigid machine, whose mass ``machine_mass`` then moves with its mat.
    """

    rotor: Rotor | None
    machine_mass: float
    machine_mat_mass: float
    building: Building
    base_mass: float
    machine_floor: int  # 0 = the building mat, 1..p = a floor
    isolators: Mapping[str, IsolatorType]  # site (each of ISOLATOR_NAMES) -> its isolator

    @property
    def total_mass(self) -> float:
        """M_t = m_R + m_bR + m_bs + sum m_i."""
        return self.machine_mass + self.machine_mat_mass + self.base_mass + float(self.building.floor_masses.sum())


@dataclass(frozen=True)
class Layout:
    """Indices of the coordinates in z: ``[s_s, u_1..u_p, s_R, w..., q]``, with one internal
    coordinate ``w`` for each site in ``internal`` (an isolator law with an internal state:
    :attr:`~.isolators.IsolatorType.internal_stiffness`), none for the RFBI's; the rotor's last."""

    storeys: int
    n_q: int
    internal: tuple[str, ...] = ()

    @property
    def s_s(self) -> int:
        return 0

    @property
    def floors(self) -> np.ndarray:
        return np.arange(1, 1 + self.storeys)

    @property
    def s_R(self) -> int:
        return 1 + self.storeys

    @property
    def q(self) -> np.ndarray:
        start = 2 + self.storeys + len(self.internal)
        return np.arange(start, start + self.n_q)

    @property
    def n(self) -> int:
        return 2 + self.storeys + len(self.internal) + self.n_q

    def internal_dof(self, site: str) -> int | None:
        """The internal coordinate of the isolator at ``site`` (None: its law has none)."""
        return 2 + self.storeys + self.internal.index(site) if site in self.internal else None

    def slip(self, site: str) -> int:
        """The slip coordinate of an isolator site: the building mat's s_s, the machine mat's s_R."""
        return {"building": self.s_s, "machine": self.s_R}[site]

    @property
    def sites(self) -> tuple[str, ...]:
        """The isolator sites in the order of their slips in z."""
        return tuple(sorted(ISOLATOR_NAMES, key=self.slip))


@dataclass
class Output:
    """A response quantity linear in ``(z, z', z'', u)``, ``u = [x_g'', y_g'', 1]``.

    ``refine``: a reported peak, which an integrator polishes to the true extremum
    between its samples.
    """

    name: str
    z: np.ndarray
    v: np.ndarray
    a: np.ndarray
    u: np.ndarray
    refine: bool = False


@dataclass
class CoupledSystem:
    """The coupled equations of one case at one spin speed, in full coordinates."""

    parts: Parts
    configuration: str
    omega: float
    layout: Layout
    T: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Px: np.ndarray
    Py: np.ndarray
    normal: np.ndarray  # n: N_j = m_j (g + y_g'') + n . z''
    isolator_dofs: tuple[int, ...]  # DOF of each active isolator, in the order of `isolators`
    isolators: tuple[IsolatorType, ...]  # the active isolators, in the order of their DOFs
    locked: tuple[int, ...]
    _phase_cache: dict = field(default_factory=dict, repr=False)
    #: :func:`phase_matrices` of phases :attr:`integrates` formed, until :meth:`phase` builds them.
    _matrices: dict = field(default_factory=dict, repr=False)
    #: An integrator's per-phase work (the exact method's modal decompositions), kept
    #: with the system: a cached system (a sweep's worker) keeps it across runs.
    modal_cache: dict = field(default_factory=dict, repr=False)

    @property
    def n(self) -> int:
        return self.layout.n

    # ------------------------------------------------------------------ outputs
    def abs_acc_row(self, body: int) -> tuple[np.ndarray, np.ndarray]:
        """(z'' coefficients, u coefficients) of the absolute x-acceleration of a body row."""
        bx = self.b_x
        return self.T[body].copy(), np.array([bx[body], 0.0, 0.0])

    @cached_property
    def b_x(self) -> np.ndarray:
        lay = self.layout
        b = np.ones(lay.n)
        if self.parts.rotor is not None:
            b[lay.q] = self.parts.rotor.r_x
        return b

    @cached_property
    def output_rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The :attr:`outputs`' rows stacked, ``(z, v, a, u)`` (read-only: the phases share them)."""
        rows = tuple(np.array([getattr(o, part) for o in self.outputs]) for part in ("z", "v", "a", "u"))
        for r in rows:
            r.flags.writeable = False
        return rows

    @cached_property
    def outputs(self) -> list[Output]:
        """Every output channel, by name: the result rows take their peaks and final values from these."""
        lay, p = self.layout, self.parts
        n = lay.n
        zero = np.zeros(n)
        out: list[Output] = []

        def add(name: str, z=None, v=None, a=None, u=None, refine: bool = False) -> None:
            out.append(Output(name, zero.copy() if z is None else z, zero.copy() if v is None else v,
                              zero.copy() if a is None else a, np.zeros(3) if u is None else u, refine))

        # disk: the heaviest disk's ux DOF, or the machine mat for a rigid machine
        body = lay.q[dof(p.rotor.disk_node, UX)] if (p.rotor is not None and p.rotor.disk_node is not None) else lay.s_R
        a_row, u_row = self.abs_acc_row(body)
        add("disk_acc", a=a_row, u=u_row, refine=True)
        add("machine_floor_acc", *((None, None) + self.abs_acc_row(self.floor_body(p.machine_floor))), refine=True)
        add("machine_mat_acc", *((None, None) + self.abs_acc_row(lay.s_R)))
        for i in range(1, lay.storeys + 1):
            add(f"floor_{i}_acc", *((None, None) + self.abs_acc_row(self.floor_body(i))))
        for site in lay.sites:
            e = zero.copy()
            e[lay.slip(site)] = 1.0
            add(f"slip_{site}", z=e, refine=True)
            add(f"slip_{site}_vel", v=e.copy())
        for i in range(1, lay.storeys + 1):
            e = zero.copy()
            e[lay.floors[i - 1]] = 1.0
            if i > 1:
                e[lay.floors[i - 2]] = -1.0
            add(f"drift_{i}", z=e, refine=True)
        if p.rotor is not None:
            for k, b in enumerate(p.rotor.bearings):
                for comp, c in (("x", UX), ("y", UY)):
                    e = zero.copy()
                    e[lay.q[dof(b.node, c)]] = 1.0
                    add(f"journal_{k}_{comp}", z=e)
            self._equipment_outputs(add)
        for j, iso in zip(self.isolator_dofs, self.isolators):
            add(f"normal_{iso.name}", a=self.normal.copy(), u=np.array([0.0, iso.carried_mass, iso.carried_mass * G]))
            e = zero.copy()
            w = lay.internal_dof(iso.name)
            if w is None:
                e[j] = -iso.stiffness
                add(f"stick_force_{iso.name}", z=e, a=-self.M[j].copy(), u=np.array([-self.Px[j], -self.Py[j], 0.0]))
                continue
            # a law with a slider in series with a spring: the slider's force k_h (s - w) (+ c_b s'
            # where the damper is in series too: the force the held plate takes), its strength a N + b
            e[j], e[w] = iso.internal_stiffness, -iso.internal_stiffness
            ev = zero.copy()
            if iso.series_plate:
                ev[j] = iso.damping
            add(f"stick_force_{iso.name}", z=e, v=ev)
            a, b = iso.strength()
            add(f"strength_{iso.name}", a=a * self.normal, u=np.array([0.0, a * iso.carried_mass, a * iso.carried_mass * G + b]))
        return out

    def _equipment_outputs(self, add) -> None:
        """Every disk's absolute x-acceleration (``disk_K_acc``, K = 0.. in the rotor's
        order; reported peaks, refined like ``disk_acc``) and every bearing's dynamic force
        on its journal, ``bearing_K_force_x`` / ``_y`` = the bearing's scaled ``K_b`` and
        ``C_b`` at the speed times the journal's displacement and velocity relative to the
        machine's mat (the peak tracker pairs them into the force's magnitude
        ``bearing_K_force``, as it pairs a journal's components into its eccentricity)."""
        lay, rotor = self.layout, self.parts.rotor
        zero = np.zeros(lay.n)
        for k, d in enumerate(rotor.disks):
            a_row, u_row = self.abs_acc_row(int(lay.q[dof(d.node, UX)]))
            add(f"disk_{k}_acc", a=a_row, u=u_row, refine=True)
        for k, b in enumerate(rotor.bearings):
            kb, cb = b.coefficients(self.omega)
            cols = [lay.q[dof(b.node, UX)], lay.q[dof(b.node, UY)]]
            for r, comp in enumerate(("x", "y")):
                ez, ev = zero.copy(), zero.copy()
                ez[cols] = rotor.bearing_stiffness_scale * np.asarray(kb)[r]
                ev[cols] = rotor.bearing_damping_scale * np.asarray(cb)[r]
                add(f"bearing_{k}_force_{comp}", z=ez, v=ev)

    def floor_body(self, floor: int) -> int:
        """Body row of floor ``floor`` (0 = the building mat)."""
        return self.layout.s_s if floor == 0 else int(self.layout.floors[floor - 1])

    # ------------------------------------------------------------------ phases
    def free_dofs(self, phases: Sequence[int]) -> np.ndarray:
        """DOFs that move in a phase: all but the locked, the sticking isolators and the
        internal coordinates (massless: held, or tied to their slip by the law) except those
        the phase moves (:meth:`moving_internal`)."""
        drop = set(self.locked)
        drop.update(self.internal_dofs)
        drop.difference_update(w for w, _ in self.moving_internal(phases))
        for j, ph, iso in zip(self.isolator_dofs, phases, self.isolators):
            if iso.sticks(ph):
                drop.add(j)
        keep = np.ones(self.n, dtype=bool)
        keep[list(drop)] = False
        return np.flatnonzero(keep)

    def stuck_dofs(self, phases: Sequence[int]) -> list[int]:
        """DOFs held in a phase, in the order of :attr:`isolators`: each sticking isolator's
        slip, then the internal coordinates held (each spring loading its isolator's DOF)."""
        out = [j for j, ph, iso in zip(self.isolator_dofs, phases, self.isolators) if iso.sticks(ph)]
        for ph, iso in zip(phases, self.isolators):
            w = self.layout.internal_dof(iso.name)
            if w is not None and iso.holds_internal(ph):
                out.append(w)
        return out

    def moving_internal(self, phases: Sequence[int]) -> list[tuple[int, int]]:
        """``(w, s)`` of each internal coordinate that is a moving state in a phase (the EDF's
        sliding plate) and its isolator's DOF: w is then a DOF of the phase whose *velocity*
        is the spring's deformation ``s - w`` (the coordinate's value is ``z_s - v_w``; its
        position is unobserved, nothing depends on it)."""
        out = []
        for j, ph, iso in zip(self.isolator_dofs, phases, self.isolators):
            w = self.layout.internal_dof(iso.name)
            if w is not None and iso.moves_internal(ph):
                out.append((w, j))
        return out

    def carry_internal(self, phases: Sequence[int], z: np.ndarray, v: np.ndarray) -> None:
        """The moving internal coordinates' values ``z_s - v_w`` into ``z`` (in place): so that z
        holds every internal coordinate in every phase."""
        for w, j in self.moving_internal(phases):
            z[w] = z[j] - v[w]

    @property
    def internal_dofs(self) -> list[int]:
        """Every internal coordinate of z (of active and locked sites)."""
        return [self.layout.internal_dof(site) for site in self.layout.internal]

    def switch_internal(self, j: int, old: int, new: int, z: np.ndarray, normal: float,
                        v: np.ndarray | None = None) -> None:
        """Isolator ``j`` goes from phase ``old`` to ``new``: its internal coordinate in ``z``
        (in place) brought up to date in ``old`` (where the law ties it to the slip), then
        set as ``new`` takes it (:meth:`~.isolators.IsolatorType.internal_value`). Where it
        starts or stops moving (:meth:`moving_internal`) its value passes between ``z`` and
        the slot's velocity in ``v``, the deformation ``z_s - z_w`` (in place; needed then),
        which is zero while held."""
        iso = self.isolators[j]
        w = self.layout.internal_dof(iso.name)
        if w is None:
            return
        was, moves = iso.moves_internal(old), iso.moves_internal(new)
        if was != moves:
            if v is None:
                raise ValueError("an internal coordinate that starts or stops moving needs the velocities")
            s = self.isolator_dofs[j]
            if was:
                z[w], v[w] = z[s] - v[w], 0.0
            else:
                v[w] = z[s] - z[w]
        s = float(z[self.isolator_dofs[j]])
        z[w] = iso.internal_value(new, s, iso.internal_value(old, s, float(z[w]), normal), normal)

    def sync_internal(self, phases: Sequence[int], z: np.ndarray, normals: Sequence[float]) -> None:
        """Every internal coordinate in ``z`` (in place) as the phases tie it to its slip."""
        for j, (ph, iso) in enumerate(zip(phases, self.isolators)):
            w = self.layout.internal_dof(iso.name)
            if w is not None:
                z[w] = iso.internal_value(ph, float(z[self.isolator_dofs[j]]), float(z[w]), float(normals[j]))

    @cached_property
    def integrates(self) -> bool:
        """Whether some phase has an integrated DOF (:func:`integrated_dofs`): each isolator
        in each of its phases, the others in their initial ones (an isolator's phase changes
        only its own row and column)."""
        rest = [iso.initial_phase() for iso in self.isolators]
        for j, iso in enumerate(self.isolators):
            for code in iso.phase_names:
                key = list(rest)
                key[j] = code
                key = tuple(int(p) for p in key)
                if key in self._phase_cache:
                    found = self._phase_cache[key].integrated
                else:  # its matrices kept for :meth:`phase`, which builds most of them next
                    if key not in self._matrices:
                        self._matrices[key] = phase_matrices(self, key)
                    f, _, C, K, _ = self._matrices[key]
                    found = integrated_dofs(self, f, K, C)
                if len(found):
                    return True
        return False

    def phase(self, phases: Sequence[int]) -> "Phase":
        """The linear time-invariant system of one phase (cached)."""
        key = tuple(int(p) for p in phases)
        if key not in self._phase_cache:
            self._phase_cache[key] = Phase.build(self, key)
        return self._phase_cache[key]


@dataclass
class Phase:
    """One phase: ``M_P z_f'' + C_f z_f' + K_f z_f = B_u u`` on the free DOFs.

    In the first-order form ``x = [z_f, z_f']``: ``x' = A x + B u``, and ``z_f'' = Ax x + Au u``.
    """

    phases: tuple[int, ...]
    free: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Bu: np.ndarray
    Ax: np.ndarray
    Au: np.ndarray
    #: ``z_f''`` per unit of each held DOF (:meth:`CoupledSystem.stuck_dofs`): the held internal
    #: coordinates' springs, ``M^-1 (-K[free, held])``; None when they load nothing (every RFBI).
    As: np.ndarray | None = None
    #: The isolator DOFs of the phase on which no force depends, of position nor velocity
    #: (:func:`integrated_dofs`: a pure-friction slider sliding): their positions are not
    #: states of the exact method's first-order form (:meth:`first_order`), but integrals.
    integrated: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    _maps: tuple | None = field(default=None, repr=False)

    @classmethod
    def build(cls, sys: CoupledSystem, phases: tuple[int, ...]) -> "Phase":
        known = sys._matrices.pop(phases, None)  # formed already (:attr:`CoupledSystem.integrates`)
        f, M, C, K, Bu = known if known is not None else phase_matrices(sys, phases)
        solve = _lu_solver(M)
        Ax = -solve(np.hstack([K, C]))
        Au = solve(Bu)
        held = sys.stuck_dofs(phases)
        load = -sys.K[np.ix_(f, held)] if held else None
        As = solve(load) if load is not None and np.any(load) else None
        return cls(phases, f, M, C, K, Bu, Ax, Au, As, integrated_dofs(sys, f, K, C))

    @property
    def n(self) -> int:
        return len(self.free)

    @cached_property
    def A(self) -> np.ndarray:
        n = self.n
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :] = self.Ax
        return A

    @cached_property
    def B(self) -> np.ndarray:
        return np.vstack([np.zeros((self.n, 3)), self.Au])

    def output_maps(self, sys: CoupledSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Cx, Du, Cs): ``y = Cx x + Du u + Cs z_stuck`` for every output of ``sys`` (cached:
        a phase belongs to one system)."""
        if self._maps is not None:
            return self._maps
        f, n = self.free, self.n
        outs = sys.outputs
        Z, V, Aa, U = sys.output_rows
        moving = sys.moving_internal(self.phases)
        if moving:
            Z, V = Z.copy(), V.copy()
        for w, j in moving:  # its value z_s - v_w (its slot's position unobserved)
            Z[:, j] += Z[:, w]
            V[:, w] -= Z[:, w]
            Z[:, w] = 0.0
        Cx = np.hstack([Z[:, f], V[:, f]]) + Aa[:, f] @ self.Ax
        Du = U + Aa[:, f] @ self.Au
        stuck = sys.stuck_dofs(self.phases)
        Cs = Z[:, stuck] if stuck else np.zeros((len(outs), 0))
        if self.As is not None:  # the held springs' load moves the accelerations too
            Cs = Cs + Aa[:, f] @ self.As
        self._maps = (Cx, Du, Cs)
        return self._maps

    @cached_property
    def state(self) -> np.ndarray:
        """The exact method's first-order state ``x = [z_p, z_f']`` as indices into ``[z_f, z_f']``:
        every free DOF's velocity, the positions of all but the :attr:`integrated` DOFs."""
        n = self.n
        keep = np.ones(2 * n, dtype=bool)
        keep[np.searchsorted(self.free, self.integrated)] = False
        return np.flatnonzero(keep)

    @cached_property
    def positions(self) -> np.ndarray:
        """The DOFs whose positions are in :attr:`state` (:attr:`free` but the integrated)."""
        return self.free[np.isin(self.free, self.integrated, invert=True)]

    def first_order(self, sys: CoupledSystem) -> tuple[np.ndarray, ...]:
        """``(A, B, Cx, Du, Cs, Ci)``: ``x' = A x + B u`` and ``y = Cx x + Du u + Cs z_stuck +
        Ci z_integrated`` on the state :attr:`state`. Without integrated DOFs these are
        :attr:`A`, :attr:`B` and :meth:`output_maps` themselves (Ci empty). With them, their
        position columns (zero in A: no force depends on them) leave A for Ci, so that a
        slider's rigid sliding mode is one simple zero eigenvalue, not a Jordan block."""
        Cx, Du, Cs = self.output_maps(sys)
        if not len(self.integrated):
            return self.A, self.B, Cx, Du, Cs, np.zeros((Cx.shape[0], 0))
        x = self.state
        drop = np.searchsorted(self.free, self.integrated)
        A = self.A
        if np.any(A[:, drop]):
            raise FloatingPointError(f"the phase {self.phases}: a force depends on an integrated DOF")
        return (np.ascontiguousarray(A[np.ix_(x, x)]), np.ascontiguousarray(self.B[x]), np.ascontiguousarray(Cx[:, x]),
                Du, Cs, np.ascontiguousarray(Cx[:, drop]))


def integrated_dofs(sys: CoupledSystem, free: np.ndarray, K: np.ndarray, C: np.ndarray) -> np.ndarray:
    """The isolator DOFs among a phase's ``free`` DOFs (its matrices ``K``, ``C`` on them)
    whose columns and rows of K and C are zero: no force depends on their position nor
    velocity (a pure-friction slider sliding or lifted off, a lead-rubber bearing with
    neither post-yield spring nor damper while yielding, a friction pendulum of infinite
    radius). Their (s, s') form a Jordan block of the state matrix (a double zero
    eigenvalue with one eigenvector), which the modal form cannot represent; with a
    damper (C nonzero) the block is diagonalisable, and kept."""
    pos = {d: i for i, d in enumerate(free)}
    out = [j for j in sys.isolator_dofs if j in pos
           and not (K[:, pos[j]].any() or K[pos[j], :].any() or C[:, pos[j]].any() or C[pos[j], :].any())]
    return np.array(sorted(out), dtype=int)


#: LAPACK's getrf and getrs for each dtype met (:func:`_lu_solver`).
_GETRF_GETRS: dict[str, tuple] = {}


def _lu_solver(M: np.ndarray):
    """``b -> M^-1 b`` by LAPACK's LU (``getrf``, ``getrs``), called as ``scipy.linalg.lu_factor``
    and ``lu_solve`` call them (the same results to the last bit) without their per-call
    wrappers, which cost more than the factorisation of a phase's small mass matrix."""
    if M.size == 0:  # no free DOF: nothing to solve for
        return lambda b: np.zeros((0,) + np.shape(b)[1:])
    if not np.isfinite(M).all():
        raise FloatingPointError("a phase's mass matrix is not finite")
    if M.dtype.char not in _GETRF_GETRS:  # the lookup costs more than a small factorisation
        _GETRF_GETRS[M.dtype.char] = sla.get_lapack_funcs(("getrf", "getrs"), (M,))
    getrf, getrs = _GETRF_GETRS[M.dtype.char]
    lu, piv, info = getrf(M, overwrite_a=False)
    if info != 0:
        raise FloatingPointError(f"a phase's mass matrix is singular (getrf info {info})")

    def solve(b: np.ndarray) -> np.ndarray:
        x, info = getrs(lu, piv, b, trans=0, overwrite_b=False)
        if info != 0:
            raise FloatingPointError(f"getrs info {info}")
        return x

    return solve


def phase_matrices(sys: CoupledSystem, phases: Sequence[int]) -> tuple[np.ndarray, ...]:
    """``(free, M, C, K, Bu)`` of one phase (:class:`Phase`): the equations on its free DOFs
    with the isolators' terms (:meth:`~.isolators.IsolatorType.modify_phase`) added; new arrays."""
    f = sys.free_dofs(phases)
    M = sys.M[np.ix_(f, f)].copy()
    C = sys.C[np.ix_(f, f)]
    K = sys.K[np.ix_(f, f)]
    Bu = np.column_stack([-sys.Px[f], -sys.Py[f], np.zeros(len(f))])
    pos = {d: i for i, d in enumerate(f.tolist())}
    normal = sys.normal[f]
    for j, ph, iso in zip(sys.isolator_dofs, phases, sys.isolators):
        if j in pos:
            iso.modify_phase(ph, M, Bu, pos[j], normal, K, C, pos.get(sys.layout.internal_dof(iso.name)))
    return f, M, C, K, Bu


def assemble(parts: Parts, configuration: str, omega: float) -> CoupledSystem:
    """The coupled system of ``configuration`` at spin speed ``omega`` [rad/s]."""
    if configuration not in CONFIGURATIONS:
        raise ValueError(f"unknown configuration {configuration!r}")
    active = dict(zip(ISOLATOR_NAMES, CONFIGURATIONS[configuration]))
    rotor = parts.rotor
    n_q = rotor.n_dof if rotor is not None else 0
    p = parts.building.storeys
    internal = tuple(site for site in sorted(ISOLATOR_NAMES, key=lambda s: {"building": 0, "machine": 1}[s])
                     if parts.isolators[site].internal_stiffness > 0)
    lay = Layout(p, n_q, internal)
    n = lay.n
    N = parts.machine_floor

    T = np.eye(n)  # row: a body's absolute x-velocity; column: a coordinate
    T[lay.floors, lay.s_s] = 1.0  # floors ride on the building mat
    T[lay.s_R, lay.s_s] = 1.0  # the machine mat rides on the building mat ...
    if N >= 1:
        T[lay.s_R, lay.floors[N - 1]] = 1.0  # ... and on floor N
    b_x = np.ones(n)
    b_y = np.zeros(n)
    m_abs = np.zeros((n, n))
    m_abs[lay.s_s, lay.s_s] = parts.base_mass
    for i in range(p):
        m_abs[lay.floors[i], lay.floors[i]] = parts.building.floor_masses[i]
    if rotor is None:
        m_abs[lay.s_R, lay.s_R] = parts.machine_mat_mass + parts.machine_mass
    else:
        m_abs[lay.s_R, lay.s_R] = parts.machine_mat_mass
        q = lay.q
        rx = rotor.r_x
        T[q, lay.s_s] = rx
        T[q, lay.s_R] = rx
        if N >= 1:
            T[q, lay.floors[N - 1]] = rx
        b_x[q] = rx
        b_y[q] = rotor.r_y
        m_abs[np.ix_(q, q)] = rotor.mass_matrix
    M = T.T @ m_abs @ T
    Px = T.T @ m_abs @ b_x
    Py = T.T @ m_abs @ b_y

    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for site in lay.sites:
        j, iso = lay.slip(site), parts.isolators[site]
        K[j, j], C[j, j] = iso.stiffness, iso.damping
        w = lay.internal_dof(site)
        if w is not None:  # the spring between the slip and the internal coordinate
            K[w, w] = iso.internal_stiffness
            K[j, w] = K[w, j] = -iso.internal_stiffness
    if p:
        fl = np.ix_(lay.floors, lay.floors)
        K[fl] = parts.building.stiffness_matrix
        C[fl] = parts.building.damping_matrix
    normal = np.zeros(n)
    if rotor is not None:
        _, CR, KR = rotor.matrices(omega)
        qq = np.ix_(lay.q, lay.q)
        K[qq] = KR
        C[qq] = CR
        normal[lay.q] = rotor.r_y @ rotor.mass_matrix

    dofs, isos, locked = [], [], []
    for site in lay.sites:
        j = lay.slip(site)
        if active[site]:
            dofs.append(j)
            isos.append(parts.isolators[site])
        else:
            locked.append(j)
    return CoupledSystem(parts, configuration, omega, lay, T, M, C, K, Px, Py, normal,
                         tuple(dofs), tuple(isos), tuple(locked))


def linearised_phase(sys: CoupledSystem, linearisation: str = "slide+") -> tuple[int, ...]:
    """The phases of the eigen linearisation: by default the paper's, every isolator sliding
    with sgn = +1 (free if mu = 0); or all held (``stick``), sliding the other way
    (``slide-``), or sliding without friction (``free``)."""
    return tuple(iso.linearised_phase(linearisation) for iso in sys.isolators)


def linearised_matrices(sys: CoupledSystem, linearisation: str = "slide+") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(M, C, K)`` of the linearisation ``linearisation`` of the full system ``sys`` at its
    speed: those :func:`eigen_model`'s ``matrices(sys.omega)`` gives, bit for bit."""
    _, M, C, K, _ = phase_matrices(sys, linearised_phase(sys, linearisation))
    return M, C, K


def eigen_model(parts: Parts, configuration: str, linearisation: str = "slide+"):  # -> EigenModel
    """The linearised coupled system of docs/model.md section 9 as an :class:`~rfbi_cli.model.eigen.EigenModel`.

    The isolators take the phase ``linearisation`` names (:data:`~.isolators.LINEARISATIONS`).
    The paper's (``slide+``): they slide with sgn = +1, their friction's dependence on the
    rotor's vertical accelerations kept in the (non-symmetric) mass matrix; the constant
    part of friction is a load, not a stiffness, and drops out. ``stick`` holds their
    DOFs, ``free`` drops friction (spring and damper alone).

    The system is assembled once; per speed only the rotor's block of C and K (the
    gyroscopic term and the bearings' K(omega), C(omega)) is rebuilt, written over the
    same entries :func:`assemble` writes, so the matrices are those of a full assembly
    at that speed bit for bit. M is the same (read-only) array at every speed.
    """
    from .eigen import EigenModel

    if parts.rotor is None:
        raise ValueError("eigen analysis needs the rotor model")
    rotor = parts.rotor
    probe = assemble(parts, configuration, 1.0)
    ph = probe.phase(linearised_phase(probe, linearisation))
    label = linearisation if any(iso.switching for iso in probe.isolators) else ""
    pos = {d: i for i, d in enumerate(ph.free)}
    q = probe.layout.q
    orbit = [(pos[q[dof(i, UX)]], pos[q[dof(i, UY)]]) for i in range(rotor.n_nodes)]
    rotor_block = np.ix_(*([[pos[d] for d in q]] * 2))  # the rotor's DOFs (all free) in the phase's order
    M = ph.M
    M.flags.writeable = False
    C0, K0 = ph.C.copy(), ph.K.copy()  # the speed-independent part (the rotor block is overwritten per speed)

    def matrices(omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        _, CR, KR = rotor.matrices(omega)
        C, K = C0.copy(), K0.copy()
        C[rotor_block] = CR
        K[rotor_block] = KR
        return M, C, K

    return EigenModel(matrices, orbit, rotor.disk_node, configuration, label, rotor_dofs=[pos[d] for d in q])
