"""The compiled march of an exact run: :func:`..kernels.advance` from an instant to the
next event or the end of a block of intervals, and the event it stopped at."""

from __future__ import annotations

import numpy as np

from .bounds import mode_factors
from .modal import segment_taus
from .segment import DIVERGED, EVENT, IRREGULAR, Segment


class CompiledMarch:
    """The compiled-loop methods of :class:`~.run.ExactRun` (a mixin on its state)."""

    def fgrid(self, m, h: float, n_sub: int) -> np.ndarray:
        """The reduced modes' bound factors for the regular sub-step ``h / n_sub`` (cached)."""
        key = ("bound", round(h, 12), n_sub)
        if key not in m.grids:
            m.grids[key] = np.ascontiguousarray(mode_factors(m.lam[m.red], h / n_sub))
        return m.grids[key]

    def advance_compiled(self, k: int, k_stop: int) -> tuple[int, int]:
        """From ``self.t`` (in interval ``k``) in compiled code (:func:`.kernels.advance`),
        up to ``t[k_stop]`` or the first event, which is then handled here."""
        exc, m = self.exc, self.m
        t, ax, ay = exc.t, exc.ax, exc.ay
        h = float(t[k + 1] - t[k])
        if h <= 0:
            return IRREGULAR, k
        n_sub = self.method._substeps(h)
        factors = m.grid_red(h, n_sub)
        Sm, Su, absS, maxS, absB, maxB = self.bound_maps(self.key)
        mr = len(m.red)
        cap = max(1024, 2 * n_sub * len(self.quantities))
        if self._cand is None or self._cand[0].shape[0] < cap or self._cand[-2].shape[1] < mr:
            width = max(mr, 2 * self.sys.n)  # room for the state of any phase
            self._cand = (np.empty(cap, dtype=np.int64), np.empty(cap, dtype=np.int64), np.empty(cap),
                          np.empty(cap), np.empty(cap), np.empty(cap), np.empty((cap, width), dtype=complex),
                          np.zeros(1, dtype=np.int64))
        cand = self._cand[:-2] + (self._cand[-2][:, :mr], self._cand[-1])
        cand[-1][0] = 0
        t0 = self.t
        eta = np.ascontiguousarray(self.eta[m.red])
        mins = np.array([self.min_normal[n] for n in self.iso_names])
        last = self.last_Y.copy()
        stop = np.zeros(5)
        from ..kernels import advance

        code, kr = advance(k, t0, k_stop, t, ax, ay, h, *factors, self.fgrid(m, h, n_sub), m.lam[m.red], m.Bm_red,
                           m.Cm_red_re, m.Cm_red_im, m.Du, self.off, self.ssel(self.key), Sm, Su, absS, maxS,
                           eta, self.tracker.peak, self.tracker.time, self._qrows, absB, maxB, self._jx, self._jy,
                           self.tracker.journal_peak, self.tracker.journal_time, self._normal_idx, mins,
                           self._lim_idx, self._lim_val, last, stop, self.opts.tolerance, self.quiet, self.floor, *cand)
        self.quiet = False
        done = kr
        self.steps += done - k
        for name, v in zip(self.iso_names, mins):
            self.min_normal[name] = float(v)
        tau_e = None
        eta_full = m.expand(eta)
        if code == EVENT:  # the event first: it cuts the candidates' brackets that reach past it
            seg_e, row, tau_e = self.locate_in_segment(kr, h, n_sub, stop, eta_full)
        self.collect(cand, m, h, exc, tau_e, kr, float(stop[0]))
        if done > k or (code in (EVENT, DIVERGED) and float(stop[0]) != t0):
            self.eta = eta_full
            self.t = float(t[done]) if code not in (EVENT, DIVERGED) else float(stop[0])
            self.last_Y = last
        if code == EVENT:
            self.steps += 1
            self.switch(seg_e, row, tau_e)
            if float(t[kr]) + h - self.t <= 1e-12 * h:
                self.t = float(t[kr + 1])
        return code, kr

    def collect(self, cand: tuple, m, h: float, exc, tau_e: float | None, k_e: int, ts_e: float) -> None:
        """The compiled loop's candidates into :attr:`candidates` (those that can still beat
        their peak), a bracket that reaches past the event (``tau_e`` in the segment of
        interval ``k_e`` starting at ``ts_e``) cut there."""
        cq, ck, cts, clo, chi, cu, ceta, nc = cand
        n = int(nc[0])
        if n == 0:
            return
        peaks = np.array([self.quantity_peak(q) for q in range(len(self.quantities))])
        alive = np.nonzero(cu[:n] > peaks[cq[:n]])[0]
        segments: dict[tuple[int, float], Segment] = {}
        for c in alive:
            kk, ts, hi = int(ck[c]), float(cts[c]), float(chi[c])
            seg = segments.get((kk, ts))
            if seg is None:
                seg = segments[(kk, ts)] = Segment.deferred(m, ts, ceta[c].copy(), kk, h, exc, self.off)
            if tau_e is not None and kk == k_e and ts == ts_e:
                hi = min(hi, tau_e)
            self.candidates[int(cq[c])].append((float(cu[c]), seg, float(clo[c]), hi))

    def locate_in_segment(self, k: int, h: float, n_sub: int, stop: np.ndarray, eta0: np.ndarray) -> tuple:
        """The event the compiled loop stopped at: in the segment of interval ``k`` that starts
        at ``stop[0]`` (modal state ``eta0``), switching function ``stop[2]`` has its first
        sign change in ``[stop[3], stop[4]]``, before sample ``stop[1]``. Returns the
        segment, the row and the event's segment time."""
        m, key, off = self.m, self.key, self.off
        t0 = float(stop[0])
        t_k = float(self.exc.t[k])
        u_k, slope = self._inputs(k, h)
        u0 = u_k + slope * (t0 - t_k)
        seg = Segment.at(m, key, t0, eta0, u0, slope, off)
        tau = segment_taus(t_k, h, n_sub, t0)
        row = int(stop[2])
        return seg, row, self.locate(seg, row, float(stop[3]), float(stop[4]), float(tau[-1]))
