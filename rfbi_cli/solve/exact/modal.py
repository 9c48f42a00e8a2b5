"""Modal forms of a phase: the phi functions, the decomposition, the sub-grid.

Inside a phase, with ``A = V diag(lambda) V^-1`` and ``u(tau) = u0 + s tau`` on an input
interval, the modal coordinates obey
``eta(tau) = e^{lambda tau} eta0 + phi1(lambda, tau) Bm u0 + phi2(lambda, tau) Bm s``.
"""

from __future__ import annotations

from collections.abc import MutableMapping
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ...digest import arrays_digest, evict_oldest
from ..base import Excitation

#: Below this |lambda tau| the phi functions use their Taylor series (no cancellation).
SERIES_LIMIT = 1e-4


def phi_functions(lam: np.ndarray, tau: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``e^{lambda tau}``, phi1 and phi2 (broadcast over ``lam`` and ``tau``).

    Examples
    --------
    >>> e, p1, p2 = phi_functions(np.array([-2.0 + 0j]), 0.5)
    >>> bool(np.isclose(p1[0], (np.exp(-1.0) - 1) / -2.0)), bool(np.isclose(p2[0], (np.exp(-1.0) - 1 + 1.0) / 4.0))
    (True, True)
    """
    z = lam * tau
    e = np.exp(z)
    small = np.abs(z) < SERIES_LIMIT
    with np.errstate(divide="ignore", invalid="ignore"):
        p1 = np.where(small, tau * (1 + z / 2 + z * z / 6), (e - 1) / np.where(small, 1, lam))
        p2 = np.where(small, tau * tau * (0.5 + z / 6 + z * z / 24), (e - 1 - z) / np.where(small, 1, lam * lam))
    return e, p1, p2


#: Below this |lambda tau| the integrals' phi functions (:func:`phi_integrals`) use their series
#: (above it the closed form's cancellation costs at most 1e-12 of phi3, relative).
INTEGRAL_SERIES_LIMIT = 0.1
#: Terms of that series: the first left out is below 1e-17 of the sum at |lambda tau| = 0.1.
INTEGRAL_SERIES_TERMS = 12
_INVERSE_FACTORIALS = 1.0 / np.cumprod(np.concatenate([[1.0], np.arange(1.0, INTEGRAL_SERIES_TERMS + 4)]))


def phi_integrals(lam: np.ndarray, tau: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """phi1, phi2 and ``phi3 = (e^{lambda tau} - 1 - lambda tau - lambda^2 tau^2 / 2) / lambda^3``:
    ``int_0^tau eta = phi1 eta0 + phi2 b0 + phi3 b1`` of the modal form (broadcast over ``lam``
    and ``tau``). ``phi_m = tau^m sum_k z^k / (k + m)!`` (``z = lambda tau``) below
    :data:`INTEGRAL_SERIES_LIMIT`, where the closed form would cancel (phi3's numerator is
    ``z^3 / 6`` at small z), and the closed form above it.

    Examples
    --------
    >>> p1, p2, p3 = phi_integrals(np.array([0j, -2.0 + 0j]), 0.5)
    >>> [round(float(x), 12) for x in p3.real]  # tau^3 / 6, and (e^-1 - 1 + 1 - 1/2) / -8
    [0.020833333333, 0.016515069854]
    """
    lam, tau = np.broadcast_arrays(np.asarray(lam, dtype=complex), np.asarray(tau, dtype=float))
    z = lam * tau
    small = np.abs(z) < INTEGRAL_SERIES_LIMIT
    e = np.exp(z)
    with np.errstate(divide="ignore", invalid="ignore"):
        L = np.where(small, 1.0, lam)
        out = ((e - 1) / L, (e - 1 - z) / (L * L), (e - 1 - z - z * z / 2) / (L * L * L))
    if small.any():
        zs, ts = z[small], tau[small]
        for m, p in zip((1, 2, 3), out):  # Horner: sum_k z^k / (k + m)!
            acc = np.full(zs.shape, _INVERSE_FACTORIALS[INTEGRAL_SERIES_TERMS - 1 + m], dtype=complex)
            for k in range(INTEGRAL_SERIES_TERMS - 2, -1, -1):
                acc = acc * zs + _INVERSE_FACTORIALS[k + m]
            p[small] = acc * ts**m
    return out


def conjugate_pairs(upper: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """For each eigenvalue of ``upper`` (positive imaginary parts), the index in ``lower``
    (negative ones) of its conjugate: the nearest to its conjugate not yet taken, in turn.

    Examples
    --------
    >>> conjugate_pairs(np.array([-1 + 2j, -1 + 5j]), np.array([-1 - 5j, -1 - 2j])).tolist()
    [1, 0]
    """
    if len(upper) == 0:
        return np.zeros(0, dtype=int)
    d = np.abs(lower[None, :] - np.conj(upper)[:, None])
    first = np.argmin(d, axis=1)
    if len(np.unique(first)) == len(first):  # every nearest one distinct: what the turns give
        return first
    out = np.empty(len(upper), dtype=int)
    taken = np.zeros(len(lower), dtype=bool)
    for i in range(len(upper)):
        row = np.where(taken, np.inf, d[i])
        out[i] = int(np.argmin(row))
        taken[out[i]] = True
    return out


#: LAPACK dgeev and its optimal workspace by matrix size (the query costs a call of its own).
_GEEV_LWORK: dict[int, tuple] = {}


def eig_right(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and right eigenvectors of a real square matrix: ``scipy.linalg.eig``'s
    LAPACK call and result (the same workspace, the same complex vectors), without its
    per-call checks and workspace query.

    Examples
    --------
    >>> A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    >>> lam, V = eig_right(A)
    >>> bool(np.allclose(A @ V, V * lam))
    True
    """
    from scipy.linalg import lapack

    n = A.shape[0]
    if n not in _GEEV_LWORK:
        geev, geev_lwork = lapack.get_lapack_funcs(("geev", "geev_lwork"), (A,))
        _GEEV_LWORK[n] = (geev, lapack._compute_lwork(geev_lwork, n, compute_vl=0, compute_vr=1))
    geev, lwork = _GEEV_LWORK[n]
    wr, wi, _, vr, info = geev(A, compute_vl=0, compute_vr=1, lwork=lwork)
    if info != 0:
        raise FloatingPointError(f"the eigenvalue algorithm (geev) did not converge (info {info})")
    w = wr + 1j * wi
    if np.all(wi == 0.0):
        return w, vr.astype(complex)
    v = vr.astype(complex)
    m = wi > 0
    m[:-1] |= wi[1:] < 0  # as scipy: a LAPACK quirk (scipy ticket 709)
    first = np.flatnonzero(m)  # each pair's first column: v = vr[:, i] +- i vr[:, i + 1]
    if len(first) > 1 and np.any(np.diff(first) == 1):  # pairs that overlap: scipy's order, one by one
        for i in first:
            v.imag[:, i] = vr[:, i + 1]
            np.conj(v[:, i], v[:, i + 1])
        return w, v
    v.imag[:, first] = vr[:, first + 1]
    v[:, first + 1] = np.conj(v[:, first])
    return w, v


_PROBES: dict[int, np.ndarray] = {}


def _probes(n: int) -> np.ndarray:
    """The two fixed probe vectors of :func:`decomposition_error` (n x 2; kept by size)."""
    if n not in _PROBES:
        i = np.arange(n)
        _PROBES[n] = np.column_stack([np.cos(1.0 + 0.7 * i), np.sin(0.3 + 1.9 * i)])
    return _PROBES[n]


def decomposition_error(A: np.ndarray, lam: np.ndarray, V: np.ndarray, Vinv: np.ndarray) -> float:
    """Relative residual of ``A = V diag(lam) V^-1`` on two fixed probe vectors.

    ``max |V lam V^-1 x - A x| / (||A||_inf ||x||_inf)``: O(n^2), where forming the
    product in full would cost as much as a quarter of the decomposition itself.
    """
    if A.size == 0:
        return 0.0
    X = _probes(A.shape[0])
    R = (V @ (lam[:, None] * (Vinv @ X))).real - A @ X
    scale = max(float(np.abs(A).sum(axis=1).max()), 1.0) * float(np.abs(X).max())
    return float(np.abs(R).max()) / scale


def segment_taus(t_k: float, h: float, n_sub: int, t0: float) -> np.ndarray:
    """Sample times, relative to ``t0``, of the rest of the interval ``[t_k, t_k + h]``:
    the sub-grid points ``t_k + j h / n_sub`` after ``t0``, and the interval's end.

    Examples
    --------
    >>> segment_taus(0.0, 1.0, 4, 0.3).round(12).tolist()
    [0.2, 0.45, 0.7]
    """
    j0 = int(np.floor((t0 - t_k) / h * n_sub + 1e-9)) + 1
    tau = np.append(t_k + h * np.arange(j0, n_sub) / n_sub - t0, (t_k + h) - t0)
    return tau[tau > 0]


@dataclass
class ModalPhase:
    """A phase in modal form, with its output maps and cached sub-grid factors."""

    key: tuple[int, ...]
    free: np.ndarray
    lam: np.ndarray
    V: np.ndarray
    Vinv: np.ndarray
    Bm: np.ndarray
    Cm: np.ndarray  # outputs from eta (complex; take the real part)
    Du: np.ndarray  # outputs from u
    Cs: np.ndarray  # outputs from the stuck slips
    Ax: np.ndarray
    Au: np.ndarray
    grids: dict = field(default_factory=dict)
    red: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # one mode of each conjugate pair
    partner: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # for red, the conjugate's index (-1: real)
    Cm_red: np.ndarray | None = None  # Cm on the reduced modes, doubled for the pairs
    #: The DOFs whose positions are states (``x = [z_pos, z_free']``), the integrated DOFs
    #: (:attr:`~rfbi_cli.model.system.Phase.integrated`) and the outputs per unit of them.
    pos: np.ndarray | None = None
    integ: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    Ci: np.ndarray | None = None

    def reduce(self) -> None:
        """Pick one mode of each conjugate pair: outputs are then 2 Re(C eta) for a pair."""
        lam = self.lam
        im = lam.imag
        tol = 1e-9 * max(1.0, float(np.abs(lam).max(initial=0.0)))
        pos = np.flatnonzero(im > tol)
        real = np.flatnonzero(np.abs(im) <= tol)
        neg = np.flatnonzero(im < -tol)
        partner = np.full(len(lam), -1)
        partner[pos] = neg[conjugate_pairs(lam[pos], lam[neg])]
        red = self.red = np.concatenate([pos, real])
        self.partner = partner[red]
        pair = self.partner >= 0
        self._pair_src = np.flatnonzero(pair)  # reduced modes with a conjugate ...
        self._pair_dst = self.partner[pair]  # ... and where it goes in the full state
        w = np.where(pair, 2.0, 1.0)
        # (rows picked by fancy indexing come out C-contiguous, columns in Fortran order)
        self.Cm_red = np.ascontiguousarray(self.Cm[:, red] * w)
        self.Cm_red_re = self.Cm_red.real.copy()
        self.Cm_red_im = self.Cm_red.imag.copy()
        self.CmT_re = np.ascontiguousarray(self.Cm_red_re.T)  # modes by outputs: the compiled sampling's order
        self.CmT_im = np.ascontiguousarray(self.Cm_red_im.T)
        self.Vinv_red = self.Vinv[red]
        self.V_red = np.ascontiguousarray(self.V[:, red] * w)
        self.Bm_red = self.Bm[red]
        rows = len(self.positions) + np.searchsorted(self.free, self.integ)  # the integrated DOFs' velocities in x
        self.Vi_red = self.V_red[rows]

    def with_load(self, acc: np.ndarray) -> "ModalPhase":
        """This phase with the constant extra acceleration ``acc`` of its free DOFs (the load
        of the held internal coordinates' springs) added to its constant input (u[2] = 1):
        a copy sharing the decomposition and the sub-grid factors."""
        import copy

        out = copy.copy(self)
        out.Bm = self.Bm.copy()
        out.Bm[:, 2] += self.Vinv @ np.concatenate([np.zeros(len(self.positions)), acc])
        out.Au = self.Au.copy()
        out.Au[:, 2] += acc
        out.Bm_red = np.ascontiguousarray(out.Bm[out.red])
        return out

    @property
    def positions(self) -> np.ndarray:
        """The DOFs whose positions are in the first-order state (all free ones but the integrated)."""
        return self.free if self.pos is None else self.pos

    def drift(self, eta0: np.ndarray, b0: np.ndarray, b1: np.ndarray, tau) -> np.ndarray:
        """How far each integrated DOF has moved since the segment's start (integrated DOFs x
        len(tau)): ``Re(V_v int_0^tau eta)`` on the reduced modes, with
        ``int_0^tau eta = phi1 eta0 + phi2 b0 + phi3 b1`` (:func:`phi_integrals`)."""
        return self._drift(phi_integrals(self.lam[self.red][:, None], np.atleast_1d(tau)[None, :]), eta0, b0, b1)

    def drift_grid(self, eta0: np.ndarray, b0: np.ndarray, b1: np.ndarray, h: float, n: int) -> np.ndarray:
        """:meth:`drift` at the sub-grid times of :meth:`grid` (their phi factors cached)."""
        key = ("integral", round(h, 12), n)
        if key not in self.grids:
            self.grids[key] = phi_integrals(self.lam[self.red][:, None], self.grid(h, n)[0][None, :])
        return self._drift(self.grids[key], eta0, b0, b1)

    def _drift(self, phis: tuple, eta0: np.ndarray, b0: np.ndarray, b1: np.ndarray) -> np.ndarray:
        """``Re(V_v (phi1 eta0 + phi2 b0 + phi3 b1))`` on the reduced modes, from the integrals'
        phi factors ``phis`` (reduced modes x times)."""
        p1, p2, p3 = phis
        r = self.red
        return (self.Vi_red @ (p1 * eta0[r][:, None] + p2 * b0[r][:, None] + p3 * b1[r][:, None])).real

    def expand(self, eta_red: np.ndarray) -> np.ndarray:
        """The full modal state from the reduced one (conjugates filled in)."""
        eta = np.zeros(len(self.lam), dtype=complex)
        eta[self.red] = eta_red
        eta[self._pair_dst] = np.conj(eta_red[self._pair_src])
        return eta

    def grid_red(self, h: float, n: int):
        """The sub-grid factors on the reduced modes for the compiled loop: real and
        imaginary parts of ``e``, ``phi1``, ``phi2``, one row per sub-grid point."""
        key = ("red", round(h, 12), n)
        if key not in self.grids:
            tau = h * np.arange(1, n + 1) / n
            parts = []
            for a in phi_functions(self.lam[self.red][:, None], tau[None, :]):
                a = a.T
                parts += [np.ascontiguousarray(a.real), np.ascontiguousarray(a.imag)]
            self.grids[key] = tuple(parts)
        return self.grids[key]

    @classmethod
    def build(cls, system, key: tuple[int, ...], shared: "MutableMapping | None" = None) -> "ModalPhase":
        """Diagonalise a phase. ``shared`` (keyed by the phase's matrices) lends the
        decomposition of an identical phase met in another case: the all-stick phase of
        every friction coefficient, say."""
        ph = system.phase(key)
        content = None
        if shared is not None:
            A, B, Cx, Du, Cs, Ci = ph.first_order(system)
            content = arrays_digest(A, B, Cx, Du, Cs, ph.free, *((Ci, ph.integrated) if len(ph.integrated) else ()))
            if content in shared:
                return shared[content]
        out = cls._decompose(system, key, ph)
        if shared is not None:
            shared[content] = out
            evict_oldest(shared, 64)
        return out

    @classmethod
    def _decompose(cls, system, key: tuple[int, ...], ph) -> "ModalPhase":
        A, B, Cx, Du, Cs, Ci = ph.first_order(system)  # ph.A, ph.B, its output maps unless it integrates
        if A.size == 0:  # nothing moves relative to the ground in this phase
            lam, V, Vinv = np.zeros(0, complex), np.zeros((0, 0), complex), np.zeros((0, 0), complex)
        else:
            # inv(V), not dgeev's left eigenvectors scaled by w^H v: those are cheaper but
            # lose accuracy where eigenvalues are close, and a stick-slip run amplifies it
            # (a friction-study case chattered with them; see tests/test_time_response.py)
            lam, V = eig_right(A)
            Vinv = np.linalg.inv(V)
        err = decomposition_error(A, lam, V, Vinv)
        if not np.isfinite(err) or err > 1e-6:
            raise FloatingPointError(f"the phase {key} state matrix is not diagonalisable accurately ({err:.1e})")
        Ax = ph.Ax if A is ph.A else np.ascontiguousarray(ph.Ax[:, ph.state])
        out = cls(key, ph.free, lam, V, Vinv, Vinv @ B, Cx @ V, Du, Cs, Ax, ph.Au)
        if len(ph.integrated):
            out.pos, out.integ, out.Ci = ph.positions, ph.integrated, Ci
        out.reduce()
        return out

    def grid(self, h: float, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Sub-grid times ``tau_j = j h / n`` (j = 1..n) and their phi factors (cached)."""
        key = (round(h, 12), n)
        if key not in self.grids:
            tau = h * np.arange(1, n + 1) / n
            e, p1, p2 = phi_functions(self.lam[:, None], tau[None, :])
            self.grids[key] = (tau, e, p1, p2)
        return self.grids[key]

    def eta_at(self, eta0: np.ndarray, b0: np.ndarray, b1: np.ndarray, tau) -> np.ndarray:
        e, p1, p2 = phi_functions(self.lam[:, None], np.atleast_1d(tau)[None, :])
        return e * eta0[:, None] + p1 * b0[:, None] + p2 * b1[:, None]

    def outputs(self, eta: np.ndarray, u: np.ndarray, offset: np.ndarray) -> np.ndarray:
        """Outputs (channels x samples) from modal states (modes x samples) and inputs (3 x samples)."""
        return (self.Cm @ eta).real + self.Du @ u + offset[:, None]


def interval_inputs(exc: Excitation, k: int, h: float) -> tuple[np.ndarray, np.ndarray]:
    """``u = [x_g'', y_g'', 1]`` at the start of input interval ``k`` and its slope."""
    ax, ay = exc.ax, exc.ay
    return (np.array([ax[k], ay[k], 1.0]),
            np.array([(ax[k + 1] - ax[k]) / h, (ay[k + 1] - ay[k]) / h, 0.0]))

