"""The compiled march of an exact run: :func:`..kernels.advance` from an instant to the
next event (located in the kernel, with its left limit) or the end of a block of
intervals, and the phase change at the event it stopped at."""

from __future__ import annotations

import numpy as np

from .bounds import mode_factors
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
        n_sub = self.sample_points(h)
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
        stop = np.zeros(6)
        ev_y = np.empty(len(self.names))
        ev_eta = np.empty(mr, dtype=complex)
        from ..kernels import advance

        code, kr = advance(k, t0, k_stop, t, ax, ay, h, *factors, self.fgrid(m, h, n_sub), m.lam[m.red], m.Bm_red,
                           m.Cm_red_re, m.Cm_red_im, m.CmT_re, m.CmT_im, m.Du, self.off, self.ssel(self.key), Sm, Su, absS, maxS,
                           eta, self.tracker.peak, self.tracker.time, self._qrows, absB, maxB, self._jx, self._jy,
                           self.tracker.journal_peak, self.tracker.journal_time, self._normal_idx, mins,
                           self._lim_idx, self._lim_val, last, stop, self.opts.tolerance, self.quiet, self.floor, *cand, ev_y, ev_eta)
        self.quiet = False
        done = kr
        self.steps += done - k
        for name, v in zip(self.iso_names, mins):
            self.min_normal[name] = float(v)
        tau_e = None
        eta_full = m.expand(eta)
        if code == EVENT:  # located in the kernel: it cuts the candidates' brackets that reach past it
            tau_e = float(stop[5])
        self.collect(cand, m, h, exc, tau_e, kr, float(stop[0]))
        if done > k or (code in (EVENT, DIVERGED) and float(stop[0]) != t0):
            self.eta = eta_full
            self.t = float(t[done]) if code not in (EVENT, DIVERGED) else float(stop[0])
            self.last_Y = last
        if code == EVENT:
            self.steps += 1
            t_s = float(stop[0])
            u_k, slope = self._inputs(kr, h)
            u_e = (u_k + slope * (t_s - float(t[kr]))) + slope * tau_e
            self.take_point(t_s + tau_e, ev_y)  # the left limit
            self.after_event(int(stop[2]), m.expand(ev_eta), t_s + tau_e, u_e)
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
