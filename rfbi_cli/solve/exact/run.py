"""One exact integration: the loop over input intervals and events (docs/model.md section 8)."""

from __future__ import annotations

import time

import numpy as np

from ..base import Excitation, SolveResult
from ..skeleton import MAX_SWITCHES as MAX_EVENTS_AT_ONE_TIME
from ..skeleton import Run
from .bounds import subintervals, weights
from .compiled import CompiledMarch
from .energy import EnergyAccount, NoEnergy
from .events import EventHandling
from .modal import ModalPhase, interval_inputs, phi_functions, segment_taus
from .peaks import PeakCapture
from .segment import DIVERGED, DONE, EVENT, Segment, State

#: The representation error's safety factor (:meth:`ExactRun.enter`): the error of the modal
#: state evolves with the modes over a phase; it is rounding, so a small factor covers it.
FLOOR_SAFETY = 4.0


class ExactRun(CompiledMarch, EventHandling, PeakCapture, Run):
    """One integration: the loop over input intervals and events.

    Any :class:`FloatingPointError` (phases not consistent, chattering, a phase that cannot
    be diagonalised) ends the run with its verdict.
    """

    failure = FloatingPointError
    #: The representation error's safety factor (the compiled event path reads it here).
    floor_safety = FLOOR_SAFETY
    #: The compiled event path (:mod:`.event_loop`) where the isolators support it; False: the
    #: compiled sampling with the events handled in Python.
    event_loop = True
    #: Events to record as ``(time, phases before, switching row, phases after)`` in
    #: :attr:`event_log` (tests; 0: none).
    log_events = 0

    def __init__(self, system, excitation: Excitation, method):
        super().__init__(system, excitation, method.options)
        self.method = method
        self.modal: dict[tuple[int, ...], ModalPhase] = system.modal_cache
        self._ssel: dict[tuple[int, ...], np.ndarray] = {}
        self._direct: dict[tuple[int, ...], tuple] = {}
        self._bounds: dict[tuple[int, ...], tuple] = {}
        self._integral_terms: dict[tuple[int, ...], tuple] = {}  # :meth:`.peaks.PeakCapture.integral_terms`
        self._cand: tuple | None = None  # the compiled loop's candidate buffers
        self._normal_idx = np.array([self.idx[f"normal_{n}"] for n in self.iso_names], dtype=np.int64)
        #: reported quantities, bounded between samples: the refined channels, the journal orbits,
        #: then the isolators' least normal forces (the peaks of -N)
        self._qrows = np.array([i for i, o in enumerate(system.outputs) if o.refine], dtype=np.int64)
        self._jx = np.array([ix for _, ix, _ in self.tracker.journals], dtype=np.int64)
        self._jy = np.array([iy for _, _, iy in self.tracker.journals], dtype=np.int64)
        self.quantities = ([(int(c),) for c in self._qrows] + [(int(x), int(y)) for x, y in zip(self._jx, self._jy)]
                           + [(int(n),) for n in self._normal_idx])
        #: the output rows of the bounds' |C| (:meth:`bound_maps`): refined channels, journal x, journal y,
        #: normal forces
        self.quantity_rows = np.concatenate([self._qrows, self._jx, self._jy, self._normal_idx]).astype(np.int64)
        self.candidates: list[list] = [[] for _ in self.quantities]
        self.quiet = False  # the first sub-interval after a marginal event: samples only
        self.floor = np.zeros(0)  # the current phase's representation error per switching function
        self._force_normal_idx = [(self.idx[f"stick_force_{n}"], self.idx[f"normal_{n}"]) for n in self.iso_names]
        self._lim_idx = np.array([[ix, iy] for ix, iy, _ in self.limits], dtype=np.int64).reshape(-1, 2)
        self._lim_val = np.array([lim for _, _, lim in self.limits], dtype=float)
        self.energy = EnergyAccount(system) if self.opts.energy else NoEnergy()
        self.y_entry = np.zeros(len(self.names))  # the outputs at the last entry into a phase (:meth:`enter`)
        self._force_maps: dict[tuple[int, ...], tuple] = {}
        self.event_log: list | None = [] if self.log_events else None

    def sample_points(self, h: float) -> int:
        """Sub-grid points of an input interval of length ``h``: the history's where the run
        records one (or the energy account), else ``check_points``."""
        return self.method.points_per_interval(h, self.history is not None or self.energy.active)

    def mp(self, key: tuple[int, ...]) -> ModalPhase:
        if key not in self.modal:
            self.modal[key] = ModalPhase.build(self.sys, key, self.method.shared_phases)
        return self.modal[key]

    def eta_of(self, m: ModalPhase, st: State) -> np.ndarray:
        """The modal state of a full state: the reduced modes, the conjugates filled in."""
        x = np.concatenate([st.z[m.positions], st.v[m.free]])
        return m.expand(m.Vinv_red @ x)

    def offset(self, m: ModalPhase, st: State) -> np.ndarray:
        """The outputs' offset: from the stuck slips, and from the integrated DOFs' values."""
        stuck = self.direct_maps(m.key)[4]
        off = m.Cs @ st.z[stuck] if len(stuck) else np.zeros(len(self.names))
        if len(m.integ):
            off = off + m.Ci @ st.z[m.integ]
        return off

    def drift(self, seg: Segment, tau) -> np.ndarray | None:
        """The integrated DOFs' motion since the segment's start at its times ``tau`` (None
        when the phase has none): :meth:`.modal.ModalPhase.drift`."""
        if not len(seg.m.integ):
            return None
        return seg.m.drift(seg.eta0, seg.b0, seg.b1, tau)

    def move_integrated(self, m: ModalPhase, D: np.ndarray) -> None:
        """The integrated DOFs moved on by ``D`` (their drift over the segment that ends here):
        the template coordinates and the outputs' offset, which start the next segment."""
        self.z = self.z.copy()
        self.z[m.integ] += D
        self.off = self.off + m.Ci @ D

    def state_from(self, m: ModalPhase, eta: np.ndarray, t: float, template: State) -> State:
        x = (m.V_red @ eta[m.red]).real  # a pair's two modes give twice the real part of one
        n = len(m.positions)
        z = template.z.copy()  # and the integrated DOFs' values, which the caller brought up to date
        v = np.zeros_like(template.v)
        z[m.positions] = x[:n]
        v[m.free] = x[n:]
        if self.sys.internal_dofs:  # a moving internal coordinate's value is its slot's velocity
            self.sys.carry_internal(m.key, z, v)
        return State(t, z, v)

    def outputs_now(self, key: tuple[int, ...], st: State, u: np.ndarray) -> np.ndarray:
        """Every output at a state, from the phase's real output maps: no decomposition is
        needed, so a phase that is only tried at an event is never diagonalised."""
        free, Cx, Du, Cs, stuck = self.direct_maps(key)
        y = Cx @ np.concatenate([st.z[free], st.v[free]]) + Du @ u
        if len(stuck):
            y += Cs @ st.z[stuck]
        return y

    def force_maps(self, key: tuple[int, ...]) -> tuple:
        """:meth:`direct_maps` on the rows ``stick_force``, ``normal`` of every isolator in turn
        (cached): what the phase resolution reads."""
        if key not in self._force_maps:
            free, Cx, Du, Cs, stuck = self.direct_maps(key)
            rows = np.array([i for pair in self._force_normal_idx for i in pair], dtype=int)
            self._force_maps[key] = (free, np.ascontiguousarray(Cx[rows]), np.ascontiguousarray(Du[rows]),
                                     np.ascontiguousarray(Cs[rows]), stuck)
        return self._force_maps[key]

    def direct_maps(self, key: tuple[int, ...]) -> tuple:
        """(free DOFs, Cx, Du, Cs, stuck DOFs) of a phase (cached)."""
        if key not in self._direct:
            ph = self.sys.phase(key)
            stuck = np.array(self.sys.stuck_dofs(key), dtype=int)
            self._direct[key] = (ph.free, *ph.output_maps(self.sys), stuck)
        return self._direct[key]

    def enter(self, key: tuple[int, ...], st: State, u: np.ndarray) -> None:
        """Make ``key`` the current phase, starting from the full state ``st`` (inputs ``u``).

        Also the phase's representation error (:attr:`floor`): per switching function,
        :data:`FLOOR_SAFETY` times what the modal state makes of its value at entry
        against the direct state (the round trip through the eigenvectors, their
        conditioning). A value within it of zero is rounding, not a sign change: a slip
        that starts at the friction limit has, in its modes, a velocity of that size
        (slightly negative as often as not) before it grows."""
        self.key = key
        m = self.mp(key)
        As = self.sys.phase(key).As
        if As is not None:  # held internal coordinates load the phase: a constant input
            m = m.with_load(As @ st.z[self.direct_maps(key)[4]])
        self.m = m
        if len(m.integ) and np.any(self.ssel(key) @ m.Ci):
            raise FloatingPointError(f"the phase {key}: a switching function depends on an integrated DOF")
        self.eta = self.eta_of(m, st)
        self.z = st.z.copy()  # keeps the stuck slips (and the locked zeros)
        self.off = self.offset(m, st)
        self.t = st.t
        S = self.ssel(key)
        self.y_entry = self.outputs_now(key, st, u)  # the outputs there, for the right limit's peaks
        if len(S):
            y_modal = m.outputs(self.eta[:, None], u[:, None], self.off)[:, 0]
            self.floor = FLOOR_SAFETY * np.abs(S @ (y_modal - self.y_entry))
        else:
            self.floor = np.zeros(0)

    def current_state(self) -> State:
        st = self.state_from(self.m, self.eta, self.t, State(self.t, self.z, self.z))
        if self.sys.internal_dofs:  # the internal coordinates a phase ties to their slips
            self.sys.sync_internal(self.key, st.z, self.last_Y[self._normal_idx])
        return st

    def _start(self) -> None:
        """From rest, every isolator in its initial phase, the phases made consistent."""
        exc, sys = self.exc, self.sys
        n = sys.n
        st = State(float(exc.t[0]), np.zeros(n), np.zeros(n))
        key = self.initial_phases()
        u_start = exc.input_at(exc.t[0])
        key, st = self.resolve(key, st, u_start, None)
        self.enter(key, st, u_start)
        self.last_Y = self.offer_point(self.m, st, self.y_entry)

    def _march(self) -> None:
        """The input intervals in turn: in compiled code up to the next event where it can
        (the whole event path too where the isolators allow: :mod:`.event_loop`)."""
        started = time.perf_counter()
        compiled = self.opts.compiled and self.history is None and not self.energy.active
        loop = None
        if compiled and self.event_loop:
            from .event_loop import EventLoop, supported

            if supported(self):
                loop = EventLoop(self, self.log_events)
        try:
            self._march_with(loop, compiled, started)
        finally:
            if loop is not None:
                loop.to_python()

    def _diverged(self) -> None:
        self.status = "diverged"
        self.message = f"the journal left {self.opts.divergence_ratio:g} clearances at t = {self.t:.3f} s"

    def _march_with(self, loop, compiled: bool, started: float) -> None:
        """:meth:`_march` with its compiled event path ``loop`` (or None)."""
        exc = self.exc
        t, ax, ay = exc.t, exc.ax, exc.ay
        K = len(t) - 1
        k = 0
        event_interval, events_here = -1, 0
        while k < K:
            if self.opts.time_limit is not None and time.perf_counter() - started > self.opts.time_limit:
                if loop is not None:
                    loop.to_python()
                self.status, self.message = "timeout", f"the case exceeded its time limit of {self.opts.time_limit:g} s at t = {self.t:.3f} s"
                return
            if compiled and not len(self.m.integ):  # an integrating phase: the Python interval below
                if loop is not None:  # events and all; IRREGULAR hands the run's state back
                    code, k = loop.run_block(k, min(K, k + 512))
                else:
                    code, k = self.advance_compiled(k, min(K, k + 512))
                if code == DIVERGED:
                    self._diverged()
                    return
                if code == DONE:
                    continue
                if code == EVENT:  # handled; go on from the event, in the same interval
                    events_here = events_here + 1 if k == event_interval else 1
                    event_interval = k
                    if events_here > 10 * MAX_EVENTS_AT_ONE_TIME:
                        raise FloatingPointError(f"too many events in one interval at t = {self.t:.6f} s (chattering)")
                    if self.t >= float(t[k + 1]):
                        self.t = float(t[k + 1])
                        k += 1
                    continue
            h = float(t[k + 1] - t[k])
            if h > 0:
                u_k = np.array([ax[k], ay[k], 1.0])
                slope = np.array([(ax[k + 1] - ax[k]) / h, (ay[k + 1] - ay[k]) / h, 0.0])
                self.interval(float(t[k]), h, u_k, slope)
                if not self.within_limits(self.last_Y):
                    self._diverged()
                    return
            k += 1

    def _finish(self) -> SolveResult:
        """Every reported peak polished; the outputs at the last instant reached."""
        self.refine_peaks()
        return self.result(self.last_Y, self.t, self.energy.balance(self.current_state()))

    def _inputs(self, k: int, h: float) -> tuple[np.ndarray, np.ndarray]:
        return interval_inputs(self.exc, k, h)

    def within_limits(self, y: np.ndarray) -> bool:
        """Finite, and every journal within ``divergence_ratio`` clearances of its centre."""
        if not np.all(np.isfinite(y)):
            return False
        return all(abs(y[ix]) <= lim and abs(y[iy]) <= lim for ix, iy, lim in self.limits)

    def interval(self, t_k: float, h: float, u_k: np.ndarray, slope: np.ndarray) -> None:
        """Integrate over one input interval [t_k, t_k + h], handling every event in it.

        The same algorithm as the compiled loop in numpy: the samples, the bounds of every
        sub-interval (:mod:`.bounds`), the first sign change searched where a switching
        function's bound fails, the candidates for the peaks."""
        t_end = t_k + h
        n_sub = self.sample_points(h)
        events_here = 0
        while True:
            self.steps += 1
            m, key, eta0, off, t0 = self.m, self.key, self.eta, self.off, self.t
            u0 = u_k + slope * (t0 - t_k)
            seg = Segment.at(m, key, t0, eta0, u0, slope, off)
            b0, b1 = seg.b0, seg.b1
            tau = m.grid(h, n_sub)[0] if t0 == t_k else segment_taus(t_k, h, n_sub, t0)
            if self.opts.compiled:
                from ..kernels import sample

                Y, eta_red = sample(tau, m.lam[m.red], eta0[m.red], b0[m.red], b1[m.red], m.Cm_red, m.Du, off, u0, slope)
                eta_end = lambda: m.expand(eta_red[:, -1])  # noqa: E731
            else:
                if t0 == t_k:
                    _, e, p1, p2 = m.grid(h, n_sub)
                else:
                    e, p1, p2 = phi_functions(m.lam[:, None], tau[None, :])
                eta = e * eta0[:, None] + p1 * b0[:, None] + p2 * b1[:, None]
                Y = m.outputs(eta, u0[:, None] + slope[:, None] * tau[None, :], off)
                eta_red = eta[m.red]
                eta_end = lambda: eta[:, -1]  # noqa: E731
            D = None
            if len(m.integ):  # the integrated DOFs' outputs: their values at the start plus the integral
                D = m.drift_grid(eta0, b0, b1, h, n_sub) if t0 == t_k else self.drift(seg, tau)
                Y = Y + m.Ci @ D
            tau_a, delta = subintervals(tau)
            W = weights(m.lam[m.red], np.column_stack([eta0[m.red], eta_red[:, :-1]]), b0[m.red], b1[m.red],
                        tau_a, delta)
            hit = self.first_event(seg, tau, Y, W, float(tau[-1]) if len(tau) else 0.0)
            if hit is None:
                self.energy.add(seg, self.z, tau)
                self.take(seg, tau, Y)
                self.bound_peaks(seg, tau_a, tau, Y, W, self.last_Y)
                self.eta, self.t, self.last_Y = eta_end(), t_end, Y[:, -1]
                if D is not None and len(tau):
                    self.move_integrated(m, D[:, -1])
                return
            j, row, lo, hi = hit
            tau_e = self.locate(seg, row, lo, hi, float(tau[-1]))
            self.energy.add(seg, self.z, tau[:j], end=tau_e)
            self.take(seg, tau[:j], Y[:, :j])  # the samples before the event
            self.bound_peaks(seg, tau_a[:j], tau[:j], Y[:, :j], W[:, :j], self.last_Y)
            # the sub-interval the event cuts short, bounded on [tau_a[j], hi] (its samples' weights)
            u_hi = u0 + slope * hi
            Y_hi = m.outputs(seg.eta(hi), u_hi[:, None], off)
            if D is not None:
                Y_hi = Y_hi + m.Ci @ self.drift(seg, hi)
            self.bound_peaks(seg, tau_a[j:j + 1], np.array([hi]), Y_hi, W[:, j:j + 1],
                             Y[:, j - 1] if j > 0 else self.last_Y, cut=tau_e)
            self.switch(seg, row, tau_e)
            events_here += 1
            if events_here > 10 * MAX_EVENTS_AT_ONE_TIME:
                raise FloatingPointError(f"too many events in one interval at t = {t0:.6f} s (chattering)")
            if t_end - self.t <= 1e-12 * h:
                self.t = t_end
                return

    def first_event(self, seg: Segment, tau: np.ndarray, Y: np.ndarray, W: np.ndarray,
                    span: float) -> tuple[int, int, float, float] | None:
        """The first sign change of a switching function among a segment's sub-intervals:
        ``(sample j, row, lo, hi)`` (the change in ``[lo, hi]``, before sample ``j``) or None.
        A sub-interval whose ends both exceed its bound holds none; the others are searched."""
        S = self.ssel(seg.key) @ Y
        if S.size == 0:
            return None
        G = np.column_stack([self.ssel(seg.key) @ self.last_Y, S])
        B = self.bound_maps(seg.key)[2] @ W
        tau_a = subintervals(tau)[0]
        fails = np.minimum(G[:, :-1], G[:, 1:]) <= B
        if self.quiet and seg.t0 != self.exc.t[np.searchsorted(self.exc.t, seg.t0)]:
            fails[:, 0] = G[:, 1] < 0  # after a marginal event: the first sample only
        self.quiet = False
        for j in np.nonzero(fails.any(axis=0))[0]:
            found_here = []
            for row in np.nonzero(fails[:, j])[0]:
                found, lo, hi = self.first_sign_change(seg, int(row), float(tau_a[j]), float(tau[j]),
                                                       float(G[row, j]), float(G[row, j + 1]), span)
                if found:
                    found_here.append((int(j), int(row), lo, hi))
            if found_here:
                return self.earliest(seg, found_here, span)
        return None

    def earliest(self, seg: Segment, found: list[tuple[int, int, float, float]], span: float) -> tuple:
        """Of the first sign changes of several switching functions in one sub-interval, the
        earliest: by their brackets where these are disjoint, by their roots where they overlap
        (:func:`~rfbi_cli.solve.kernels.bracket_root`; as the compiled loop does)."""
        from ..kernels import bracket_root

        best, best_x = found[0], None
        xtol = max(self.opts.tolerance * span, 1e-15)
        for cand in found[1:]:
            if cand[2] < best[3] and cand[3] > best[2]:
                x_new = bracket_root(cand[2], cand[3], xtol, *self.switching_function(seg, cand[1])[1])
                if best_x is None:
                    best_x = bracket_root(best[2], best[3], xtol, *self.switching_function(seg, best[1])[1])
                if x_new < best_x:
                    best, best_x = cand, x_new
            elif cand[3] <= best[2]:
                best, best_x = cand, None
        return best
        return None
