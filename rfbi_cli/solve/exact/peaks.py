"""Peaks of an exact run: samples into the tracker, the sub-intervals whose bound could
beat a reported peak kept as candidates, and the final bounded search among them."""

from __future__ import annotations

import numpy as np

from .segment import Segment, State


class PeakCapture:
    """The peak methods of :class:`~.run.ExactRun` (a mixin on its state).

    The reported quantities are the refined channels (``refine`` on the output), the
    journal orbits and the isolators' least normal forces (as the largest ``-N``); quantity
    ``q`` reads the output rows ``self.quantities[q]`` (one, or a journal's x and y) and
    keeps its candidates in ``self.candidates[q]``: ``(upper bound, segment, lo, hi)``.
    """

    def take(self, seg: Segment, tau: np.ndarray, Y: np.ndarray) -> None:
        """Samples of a segment into the peaks, the normal-force minima and the history."""
        if len(tau) == 0:
            return
        self.tracker.update(seg.t0 + tau, Y)
        for name, i in zip(self.iso_names, self._normal_idx):
            nmin = float(Y[i].min())
            if nmin < self.min_normal[name]:
                self.min_normal[name] = nmin
        if self.history is not None:
            self.history.add(seg.t0 + tau, Y, seg.key)

    def quantity_peak(self, q: int) -> float:
        """The value quantity ``q``'s candidates must beat: its peak (minus the least normal force)."""
        n_ch, n_j = len(self._qrows), len(self._jx)
        if q < n_ch:
            return float(self.tracker.peak[self._qrows[q]])
        if q < n_ch + n_j:
            return float(self.tracker.journal_peak[q - n_ch])
        return -float(self.min_normal[self.iso_names[q - n_ch - n_j]])

    def is_minimum(self, q: int) -> bool:
        """Quantity ``q`` is an isolator's least normal force (a signed value, not a magnitude)."""
        return q >= len(self._qrows) + len(self._jx)

    def bound_peaks(self, seg: Segment, tau_a: np.ndarray, tau: np.ndarray, Y: np.ndarray, W: np.ndarray,
                    y_start: np.ndarray, cut: float | None = None) -> None:
        """The candidates among consecutive sub-intervals of a segment (from ``tau_a`` to
        the samples ``tau``, outputs ``Y`` there, the modes' weights ``W`` of
        :func:`.bounds.weights`, the outputs ``y_start`` at ``tau_a[0]``): those whose bound
        could beat the peak, their brackets ending at ``cut`` if given (an event)."""
        if len(tau) == 0 or not self.quantities:
            return
        Yall = np.column_stack([y_start, Y])
        good = np.isfinite(Yall).all(axis=0)
        for ix, iy, lim in self.limits:
            good &= (np.abs(Yall[ix]) <= lim) & (np.abs(Yall[iy]) <= lim)
        n_ok = len(good) if good.all() else int(np.argmin(good))
        if n_ok < len(good):  # a divergence: only the sub-intervals before its first sample
            if n_ok <= 1:
                return
            tau_a, tau, Y, W, Yall = tau_a[:n_ok - 1], tau[:n_ok - 1], Y[:, :n_ok - 1], W[:, :n_ok - 1], Yall[:, :n_ok]
        Bq = self.bound_maps(seg.key)[4] @ W
        if len(seg.m.integ):
            Bq = Bq + self.integral_bounds(seg, tau - tau_a, Yall, W)
        n_ch, n_j = len(self._qrows), len(self._jx)
        for q, rows in enumerate(self.quantities):
            if self.is_minimum(q):
                v, b = -Yall[rows[0]], Bq[q + n_j]
            elif len(rows) == 1:
                v, b = np.abs(Yall[rows[0]]), Bq[q]
            else:
                qq = q - n_ch
                v, b = np.hypot(Yall[rows[0]], Yall[rows[1]]), np.hypot(Bq[n_ch + qq], Bq[n_ch + n_j + qq])
            U = np.maximum(v[:-1], v[1:]) + b
            for j in np.nonzero(U > self.quantity_peak(q))[0]:
                hi = float(tau[j]) if cut is None else min(float(tau[j]), cut)
                self.candidates[q].append((float(U[j]), seg, float(tau_a[j]), hi))

    def integral_terms(self, key: tuple[int, ...], m) -> tuple:
        """Of a phase with integrated DOFs (cached): per reported channel, its coefficients on
        them where they need a bound (``|Ci|``, zero where none: a slip that is the whole
        channel and whose velocity is a switching function of the phase, so that it is
        monotone until the phase ends), and the output rows of their velocities."""
        cache = self._integral_terms
        if key not in cache:
            sel = self.ssel(key)
            vel = np.array([self.idx[f"slip_{iso.name}_vel"] for j in m.integ
                            for jj, iso in zip(self.sys.isolator_dofs, self.isos) if jj == j], dtype=np.int64)
            watched = [any(np.count_nonzero(r) == 1 and abs(r[v]) == 1.0 for r in sel) for v in vel]
            C = np.abs(m.Ci[self.quantity_rows])  # the journals read no slip: their rows are zero
            for q, r in enumerate(self.quantity_rows):
                pure = not np.any(m.Cm_red[r]) and not np.any(m.Du[r]) and np.count_nonzero(m.Ci[r]) == 1
                for i, w in enumerate(watched):
                    if w and pure:
                        C[q, i] = 0.0
            cache[key] = (np.ascontiguousarray(C), vel)
        return cache[key]

    def integral_bounds(self, seg: Segment, delta: np.ndarray, Yall: np.ndarray, W: np.ndarray) -> np.ndarray:
        """What the integrated DOFs add to the reported quantities' bounds on a segment's
        sub-intervals (lengths ``delta``; outputs ``Yall`` at their ends, the modes' weights
        ``W``): an integral ``s`` of a velocity bounded by ``V`` on a sub-interval leaves the
        chord of its end values by at most ``delta V / 2``, and ``V`` is the larger end value
        of ``|s'|`` plus the velocity's own bound."""
        C, vel = self.integral_terms(seg.key, seg.m)
        Yv = np.abs(Yall[vel])
        V = np.maximum(Yv[:, :-1], Yv[:, 1:]) + np.abs(seg.m.Cm_red[vel]) @ W
        return C @ (V * (0.5 * delta)[None, :])

    def integral_peak_search(self, seg: Segment, row: int, lo: float, hi: float, best: float,
                             rtol: float) -> tuple[float, float]:
        """The largest ``|y_row|`` on ``[lo, hi]`` of a segment whose channel reads integrated
        DOFs, to ``rtol`` (relative): bisection, pieces dropped whose bound (the channel's
        interpolation bound plus :meth:`integral_bounds`) cannot beat the best value found.
        Returns ``(value, segment time)``, the time -1 when nothing beats ``best``."""
        from .bounds import weights

        m = seg.m
        C, vel = self.integral_terms(seg.key, m)
        q = int(np.flatnonzero(self.quantity_rows == row)[0])
        absC = np.abs(m.Cm_red[row])

        def at(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            eta = seg.eta(x)
            Y = m.outputs(eta, seg.u0[:, None] + seg.slope[:, None] * x[None, :], seg.off)
            Y = Y + m.Ci @ m.drift(seg.eta0, seg.b0, seg.b1, x)
            return Y, eta[m.red]

        found, t_found = best, -1.0
        pieces = [(lo, hi)]
        for _ in range(200):
            if not pieces:
                break
            a = np.array([p[0] for p in pieces])
            b = np.array([p[1] for p in pieces])
            Ya, eta_a = at(a)
            Yb, _ = at(b)
            for Y, x in ((Ya, a), (Yb, b)):
                i = int(np.argmax(np.abs(Y[row])))
                if abs(Y[row, i]) > found:
                    found, t_found = float(abs(Y[row, i])), float(x[i])
            d = b - a
            W = weights(m.lam[m.red], eta_a, seg.b0[m.red], seg.b1[m.red], a, d)
            V = np.maximum(np.abs(Ya[vel]), np.abs(Yb[vel])) + np.abs(m.Cm_red[vel]) @ W
            U = np.maximum(np.abs(Ya[row]), np.abs(Yb[row])) + absC @ W + C[q] @ (V * 0.5 * d[None, :])
            keep = U > found * (1.0 + rtol)
            pieces = [x for k in np.flatnonzero(keep) for x in ((a[k], 0.5 * (a[k] + b[k])), (0.5 * (a[k] + b[k]), b[k]))]
            pieces = pieces[:4096]
        return found, t_found

    def take_point(self, t: float, y: np.ndarray) -> None:
        """One sample of the current phase (no history) into the peaks and the normal-force
        minima: :meth:`take` for a single instant, in compiled code."""
        self.peaks_point(t, y)
        for name, i in zip(self.iso_names, self._normal_idx):
            if y[i] < self.min_normal[name]:
                self.min_normal[name] = float(y[i])

    def peaks_point(self, t: float, y: np.ndarray) -> None:
        """One sample into the peak tracker (:func:`~rfbi_cli.solve.kernels.take_point`: the
        tracker's update for a single instant, which stops it at a sample beyond the limits)."""
        tr = self.tracker
        if tr.stopped:
            return
        from ..kernels import take_point

        if not take_point(y, t, tr.peak, tr.time, self._jx, self._jy, tr.journal_peak, tr.journal_time,
                          self._lim_idx, self._lim_val):
            tr.stopped = True

    def offer_point(self, m, st: State, y: np.ndarray) -> np.ndarray:
        """The outputs ``y`` of phase ``m`` at the full state ``st`` into the peaks and the
        history; returns them."""
        Y = y[:, None]
        if self.history is None and self.opts.compiled:
            self.peaks_point(st.t, Y[:, 0])
            return Y[:, 0]
        self.tracker.update(np.array([st.t]), Y)
        if self.history is not None:
            self.history.add(np.array([st.t]), Y, m.key)
        return Y[:, 0]

    def refine_peaks(self) -> None:
        """Every reported peak to the true maximum within ``tolerance`` (relative): the
        candidates searched (:func:`~rfbi_cli.solve.kernels.peak_search`) in order of their
        bounds, until no remaining bound can beat the peak found."""
        from ..kernels import peak_search, search_level

        rtol = self.opts.tolerance
        n_ch, n_j = len(self._qrows), len(self._jx)
        for q, cands in enumerate(self.candidates):
            rows = np.array(self.quantities[q])
            signed = self.is_minimum(q)
            sign = -1.0 if signed else 1.0  # a least normal force is the largest -N
            cands.sort(key=lambda c: -c[0])
            for U, seg, lo, hi in cands:
                best = self.quantity_peak(q)
                if U <= search_level(best, rtol, signed):
                    break
                seg = seg.closed()
                m, r = seg.m, seg.m.red
                if len(m.integ) and np.any(m.Ci[rows]):  # a channel with an integral: searched here
                    val, tb = self.integral_peak_search(seg, int(rows[0]), lo, hi, best, rtol)
                    if tb >= 0.0 and val > best:
                        self.tracker.offer(int(rows[0]), seg.t0 + tb, val)
                    continue
                val, tb = peak_search(lo, hi, m.lam[r], seg.eta0[r], seg.b0[r], seg.b1[r],
                                      np.ascontiguousarray(sign * m.Cm_red[rows]), np.ascontiguousarray(sign * m.Du[rows]),
                                      np.ascontiguousarray(sign * seg.off[rows]), seg.u0, seg.slope, best, -1.0, rtol,
                                      0.0, signed)
                if tb >= 0.0 and val > best:
                    if signed:
                        self.min_normal[self.iso_names[q - n_ch - n_j]] = -val
                    elif q < n_ch:
                        self.tracker.offer(int(rows[0]), seg.t0 + tb, val)
                    else:
                        self.tracker.journal_peak[q - n_ch] = val
                        self.tracker.journal_time[q - n_ch] = seg.t0 + tb
