"""Events of an exact run: the switching functions, their location, the friction law's
phase resolution at an event and the entry into the new phase (docs/model.md section 11)."""

from __future__ import annotations

import numpy as np

from ...model.isolators import STICK
from .segment import Segment, State


class EventHandling:
    """The event methods of :class:`~.run.ExactRun` (a mixin on its state)."""

    def switch_rows(self, key: tuple[int, ...]) -> list[tuple[int, str]]:
        """What each switching function of a phase watches: ``(isolator, kind)``, the kinds
        of :meth:`~rfbi_cli.model.isolators.IsolatorType.switching_functions`. An event is a
        row turning negative."""
        return [(j, kind) for j, (iso, ph) in enumerate(zip(self.isos, key)) for kind in iso.switching_functions(ph)]

    def ssel(self, key: tuple[int, ...]) -> np.ndarray:
        """Switching functions of a phase as a matrix on the outputs (cached)."""
        if key not in self._ssel:
            rows = []
            for j, kind in self.switch_rows(key):
                r = np.zeros(len(self.names))
                for channel, coefficient in self.isos[j].switching_row(kind, key[j]).items():
                    r[self.idx[channel]] = coefficient
                rows.append(r)
            self._ssel[key] = np.array(rows) if rows else np.zeros((0, len(self.names)))
        return self._ssel[key]

    def locate(self, seg: Segment, row: int, lo: float, hi: float, span: float) -> float:
        """The event time in ``(lo, hi]`` of segment ``seg`` where switching function ``row``
        turns negative (``g(lo) >= 0 > g(hi)``, nothing negative before ``lo``: the bracket
        of :func:`~rfbi_cli.solve.kernels.first_negative`); ``span`` is the segment's length.

        The function is evaluated in closed form on the reduced modes (one of each
        conjugate pair) by :func:`~rfbi_cli.solve.kernels.locate_root`, which the compiled
        loop calls itself: Brent's method, the time returned on the violated side of the
        root (g <= 0 there), so the phase change it triggers never depends on a tolerance
        in the force comparison; a function that starts at zero (a slip that just began) is
        stepped back from ``hi`` first.
        """
        from ..kernels import locate_root

        return float(locate_root(lo, hi, max(self.opts.tolerance * span, 1e-15), *self.switching_function(seg, row)[1]))

    def switching_function(self, seg: Segment, row: int):
        """Switching function ``row`` of a segment as a function of segment time, and the
        arguments of :func:`~rfbi_cli.solve.kernels.switch_at` that evaluate it."""
        m = seg.m
        sel = self.ssel(m.key)[row]
        sm = np.ascontiguousarray(sel @ m.Cm_red)
        su = np.ascontiguousarray(sel @ m.Du)
        so = float(sel @ seg.off)
        args = (m.lam[m.red], seg.eta0[m.red], seg.b0[m.red], seg.b1[m.red], sm, su, so, seg.u0, seg.slope)
        from ..kernels import switch_at

        def g(x: float) -> float:
            return switch_at(x, *args)

        return g, args

    def first_sign_change(self, seg: Segment, row: int, a: float, b: float, ga: float, gb: float,
                          span: float) -> tuple[bool, float, float]:
        """:func:`~rfbi_cli.solve.kernels.first_negative` on switching function ``row`` in
        ``[a, b]`` of a segment (its length ``span``)."""
        from ..kernels import first_negative

        _, (lam, e0, c0, c1, sm, su, so, u0, slope) = self.switching_function(seg, row)
        absS = self.bound_maps(seg.key)[2][row]
        return first_negative(a, b, ga, gb, lam, e0, c0, c1, sm, su, so, absS, u0, slope,
                              max(self.opts.tolerance * span, 1e-15), float(self.floor[row]))

    def bound_maps(self, key: tuple[int, ...]) -> tuple:
        """The bounds' maps of a phase (cached): the switching functions on the reduced modes
        (``Sm``) and on the inputs (``Su``), ``|Sm|`` and its row maxima, and ``|C|`` of the
        reported quantities' rows (:attr:`quantity_rows`) with its row maxima."""
        if key not in self._bounds:
            m = self.mp(key)
            S = self.ssel(key)
            Sm = np.ascontiguousarray(S @ m.Cm_red)
            Su = np.ascontiguousarray(S @ m.Du)
            absS = np.ascontiguousarray(np.abs(Sm))
            absB = np.ascontiguousarray(np.abs(m.Cm_red[self.quantity_rows]))
            self._bounds[key] = (Sm, Su, absS, absS.max(axis=1, initial=0.0), absB, absB.max(axis=1, initial=0.0))
        return self._bounds[key]

    def switch(self, seg: Segment, row: int, tau_e: float) -> None:
        """At an event of segment ``seg`` (its time ``tau_e``, switching function ``row``):
        the left limit into the peaks, the new phases, the right limit."""
        m, key, t0, eta0, b0, b1, u0, slope, off = seg.m, seg.key, seg.t0, seg.eta0, seg.b0, seg.b1, seg.u0, seg.slope, seg.off
        u_e = u0 + slope * tau_e
        if self.opts.compiled:
            from ..kernels import sample

            Y_e, er = sample(np.array([tau_e]), m.lam[m.red], eta0[m.red], b0[m.red], b1[m.red],
                             m.Cm_red, m.Du, off, u0, slope)
            eta_e = m.expand(er[:, 0])
        else:
            eta_e = m.eta_at(eta0, b0, b1, tau_e)[:, 0]
            Y_e = m.outputs(eta_e[:, None], u_e[:, None], off)
        D = self.drift(seg, tau_e)
        if D is not None:  # the integrated DOFs at the event: their outputs, the state's coordinates
            Y_e = Y_e + m.Ci @ D
            self.move_integrated(m, D[:, 0])
        self.take(seg, np.array([tau_e]), Y_e)
        self.after_event(row, eta_e, t0 + tau_e, u_e)

    def after_event(self, row: int, eta_e: np.ndarray, t_e: float, u_e: np.ndarray) -> None:
        """After the left limit at an event of the current phase (its modal state ``eta_e``
        at time ``t_e``, inputs ``u_e``, switching function ``row``): the new phases, the
        right limit."""
        m, key = self.m, self.key
        st = self.state_from(m, eta_e, t_e, State(t_e, self.z, self.z))
        new_key, st = self.resolve(key, st, u_e, self.switch_rows(key)[row])
        # a marginal event that leaves the phases as they were: the next sub-interval is checked
        # at its sample only (else the same rounding-level sign change is found again at once)
        self.quiet = new_key == key
        self.events += 1
        self.enter(new_key, st, u_e)
        self.last_Y = self.offer_point(self.m, st, self.y_entry)  # the right limit
        if self.event_log is not None:
            self.event_log.append((t_e, key, row, new_key))

    def resolve(self, key: tuple[int, ...], st: State, u: np.ndarray,
                event: tuple[int, str] | None) -> tuple[tuple[int, ...], State]:
        """The consistent phases at an event (docs/model.md section 11), and the state in them.

        The isolator whose switching function fired changes as the event says
        (:meth:`~rfbi_cli.model.isolators.IsolatorType.event_phase`: for the RFBI a stick
        limit reached starts a slip in the direction of the force; a slip velocity back
        at zero sticks or reverses by the friction law; N <= 0 frees it). Then every
        isolator in turn is given the phase its ``next_phase`` assigns it, with the force
        that sticking would need computed in the phases of the moment, until none
        changes. An isolator that already changed at this instant changes again only by
        a clear margin (its ``marginal``: 1e-7 of mu N), so round-off cannot make the
        phases flicker, and not after two changes: where no phase is consistent (near
        N = 0 the normal force itself depends on the phase) the last choice stands.
        """
        key = list(key)
        changes = [0] * len(key)
        if event is not None:
            j, kind = event
            iso, dofj, cur = self.isos[j], self.sys.isolator_dofs[j], key[j]

            def needed(phase: int) -> tuple[float, float]:
                trial = list(key)
                trial[j] = phase
                return self.force_and_normal(tuple(trial), j, st, u)

            new, st.v[dofj] = iso.event_phase(kind, cur, float(st.v[dofj]), needed)
            self.change(key, j, new, st, changes, u)

        def wants(j: int, k: tuple[int, ...]) -> tuple[int, bool]:
            iso, cur = self.isos[j], k[j]
            if not iso.switching:
                return cur, False
            vel = 0.0 if iso.sticks(cur) else float(st.v[self.sys.isolator_dofs[j]])
            trial = list(k)
            if vel == 0.0:
                trial[j] = STICK
            F, N = self.force_and_normal(tuple(trial), j, st, u)
            new = iso.next_phase(cur, F, N, vel)
            if new != cur and changes[j] and iso.marginal(F, N):
                new = cur  # a marginal case already decided at this instant
            return new, False

        self.settle_phases(key, changes, st.t, wants, lambda j, new, _: self.change(key, j, new, st, changes, u))
        return tuple(key), st

    def change(self, key: list[int], j: int, new: int, st: State, changes: list[int], u: np.ndarray) -> None:
        """Put isolator ``j`` in phase ``new`` (a sticking isolator keeps its slip, stops; an
        internal coordinate is set as the isolator's law says)."""
        if new == key[j]:
            return
        old = key[j]
        if self.sys.internal_dofs:
            self.sys.switch_internal(j, old, new, st.z, self.force_and_normal(tuple(key), j, st, u)[1], st.v)
        self.record_switch(key, j, new, changes)
        if self.isos[j].sticks(new):
            st.v[self.sys.isolator_dofs[j]] = 0.0

    def force_and_normal(self, key: tuple[int, ...], j: int, st: State, u: np.ndarray) -> tuple[float, float]:
        """The force that holding isolator ``j`` needs and its normal force, in phases ``key``
        (the two output rows of :meth:`force_maps` alone)."""
        free, Cx, Du, Cs, stuck = self.force_maps(key)
        r = slice(2 * j, 2 * j + 2)
        y = Cx[r] @ np.concatenate([st.z[free], st.v[free]]) + Du[r] @ u
        if len(stuck):
            y += Cs[r] @ st.z[stuck]
        return float(y[0]), float(y[1])
