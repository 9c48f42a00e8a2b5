"""The compiled event path of an exact run (:func:`..event_kernels.march`): its data and
its state, packed from the run and handed back to it.

Used where every isolator declares a law the compiled resolution knows
(:func:`~rfbi_cli.model.isolators.base.compiled_law`; the RFBI's Coulomb law and those
that share it) and no
isolator has an internal coordinate; the run then goes from event to event in compiled
code and returns here only to decompose a phase it enters for the first time (or to pack
the force rows of one it only tries), to empty the candidate store, at the end of a block
of intervals, or at an interval of another length (which the Python path takes). The
numpy path (``SolverOptions(compiled=False)``) is the reference a test holds it to.
"""

from __future__ import annotations

import numpy as np

from ...model.isolators.base import compiled_law
from ..base import TransitionCounter
from ..skeleton import PhasesInconsistent
from .segment import DIVERGED, DONE, Segment

#: The value of :func:`~rfbi_cli.model.isolators.base.compiled_law` the compiled resolution implements.
COULOMB_LAW = "coulomb"


def supported(run) -> bool:
    """Whether the compiled event path can run ``run``: every isolator's law compiled, no
    internal coordinate, no phase with an integrated DOF (a slider without spring or
    damper: :attr:`~rfbi_cli.model.system.CoupledSystem.integrates`), a record of more
    than one instant."""
    t = run.exc.t
    if len(t) < 2 or not t[1] > t[0] or run.sys.internal_dofs or run.sys.integrates:
        return False
    return all(compiled_law(iso) == COULOMB_LAW for iso in run.isos)


class FlatPhases:
    """Per-phase arrays in flat buffers, one per dtype (complex ``c``, float ``f``, integer
    ``i``), with each field's offset and shape per phase (``lo``, ``sh``): what
    :func:`..event_kernels._v1` and ``_v2`` read views of. The buffers grow by doubling."""

    def __init__(self, n_phase: int, kinds: tuple[str, ...]):
        self.kinds = kinds
        # (read only where a phase's fields were written: left uninitialised)
        self.bufs = {"c": np.empty(32768, complex), "f": np.empty(65536), "i": np.empty(4096, np.int64)}
        self.used = {"c": 0, "f": 0, "i": 0}
        self.fields = {d: [i for i, k in enumerate(kinds) if k[0] == d] for d in "cfi"}
        self.lo = np.zeros((n_phase, len(kinds)), np.int64)
        self.sh = np.zeros((n_phase, len(kinds), 2), np.int64)
        self.has = np.zeros(n_phase, np.uint8)

    def put(self, p: int, fields: tuple) -> None:
        """Phase ``p``'s fields (in the order of :attr:`kinds`) copied in: each dtype's fields
        one after another in that order, each array flattened (C order)."""
        kinds = self.kinds
        if len(fields) != len(kinds):
            raise ValueError(f"expected {len(kinds)} fields, got {len(fields)}")
        arrays = []
        need = dict.fromkeys(self.bufs, 0)
        for kind, a in zip(kinds, fields):
            a = np.asarray(a, dtype=_DTYPES[kind[0]])
            if a.ndim != int(kind[1]):
                raise ValueError(f"a field of kind {kind} has the shape {a.shape}")
            arrays.append(a)
            need[kind[0]] += a.size
        for d, n in need.items():
            at, buf = self.used[d], self.bufs[d]
            if at + n > len(buf):
                grown = np.empty(max(2 * len(buf), 2 * (at + n)), buf.dtype)
                grown[:at] = buf[:at]
                self.bufs[d] = grown
        lo, sh = self.lo[p], self.sh[p]
        for i, (kind, a) in enumerate(zip(kinds, arrays)):
            d = kind[0]
            at = self.used[d]
            end = at + a.size
            self.bufs[d][at:end] = a.reshape(-1)
            self.used[d] = end
            lo[i] = at
            sh[i, 0] = a.shape[0]
            sh[i, 1] = a.shape[1] if a.ndim == 2 else 0
        self.has[p] = 1


_DTYPES = {"c": np.complex128, "f": np.float64, "i": np.int64}


class EventLoop:
    """The compiled event path's arrays for one run (``run``, an :class:`~.run.ExactRun`).

    :attr:`stale` is True while the run's own attributes (phase, modal state, time...)
    are the current ones: :meth:`run_block` then packs them first; :meth:`to_python`
    hands the loop's state back.
    """

    #: The candidate store's size in units of the per-call scratch buffer, and the number of
    #: phase entries it keeps (the loop returns to have them emptied when full).
    store_factor = 4
    entries = 512

    def __init__(self, run, log_capacity: int = 0):
        from .. import event_kernels as ek

        self.ek = ek
        self.run = run
        sys, exc = run.sys, run.exc
        self.n_iso = len(run.isos)
        self.n_phase = 4 ** self.n_iso
        self.h = float(exc.t[1] - exc.t[0])
        self.n_sub = run.sample_points(self.h)
        n_out, N = len(run.names), sys.n
        self.law = np.array([ek.COULOMB if iso.switching else ek.LINEAR for iso in run.isos], dtype=np.int64)
        self.mu = np.array([iso.law_parameters()[0] for iso in run.isos], dtype=float)
        self.margin = np.array([iso.law_parameters()[1] for iso in run.isos], dtype=float)
        self.iso_dof = np.array(sys.isolator_dofs, dtype=np.int64)
        self.si = np.zeros(ek.N_SI, dtype=np.int64)
        self.sf = np.zeros(2)
        self.eta_buf = np.zeros(2 * N, dtype=complex)
        self.floor_buf = np.zeros(8 * max(self.n_iso, 1))
        self.z, self.v = np.zeros(N), np.zeros(N)
        self.off, self.last_y, self.y_entry = np.zeros(n_out), np.zeros(n_out), np.zeros(n_out)
        self.pend_z, self.pend_v, self.pend_u = np.zeros(N), np.zeros(N), np.zeros(3)
        self.mins = np.zeros(self.n_iso)
        cap = max(1024, 2 * self.n_sub * len(run.quantities))
        self.scratch = (np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap), np.empty(cap),
                        np.empty(cap), np.empty(cap), np.empty((cap, 2 * N), complex), np.zeros(1, np.int64))
        cs = self.store_factor * cap
        self.store = (np.empty(cs, np.int64), np.empty(cs, np.int64), np.empty(cs), np.empty(cs), np.empty(cs),
                      np.empty(cs), np.empty((cs, 2 * N), complex), np.empty(cs, np.int64), np.empty(cs, np.int64))
        self.ent_off = np.zeros((self.entries, n_out))
        self.ent_p = np.zeros(self.entries, np.int64)
        self.trans = np.zeros((self.n_iso, 4), np.int64)
        self.log = np.zeros((log_capacity, 4))
        self.modal = FlatPhases(self.n_phase, ek.MODAL_KINDS)
        self.forces = FlatPhases(self.n_phase, ek.FORCE_KINDS)
        self.stale = True

    # ------------------------------------------------------------------ phase data
    def pack_modal(self, key: tuple[int, ...]) -> None:
        """A phase's modal data into ``modal`` (decomposed now if it was not)."""
        run, ek = self.run, self.ek
        m = run.mp(key)
        Sm, Su, absS, maxS, absB, maxB = run.bound_maps(key)
        grid = m.grid_red(self.h, self.n_sub)
        free, Cx, Du, Cs, stuck = run.direct_maps(key)
        rows = run.switch_rows(key)
        n_sw, mr, n_out = len(rows), len(m.red), len(run.names)
        self.modal.put(ek.phase_index(key), (
            m.lam[m.red], m.Bm_red, m.Cm_red_re, m.Cm_red_im, m.Du, np.reshape(run.ssel(key), (n_sw, n_out)),
            np.reshape(Sm, (n_sw, mr)), np.reshape(Su, (n_sw, 3)), np.reshape(absS, (n_sw, mr)), maxS,
            np.reshape(absB, (len(run.quantity_rows), mr)), maxB, *grid, run.fgrid(m, self.h, self.n_sub),
            m.Vinv_red, m.V_red,
            free, stuck, Cx, np.reshape(Cs, (n_out, len(stuck))),
            [j for j, _ in rows], [ek.KINDS[kind] for _, kind in rows], m.CmT_re, m.CmT_im))

    def pack_force(self, key: tuple[int, ...]) -> None:
        """A phase's force rows (``stick_force``, ``normal`` of each isolator) into ``forces``."""
        free, Cx, Du, Cs, stuck = self.run.force_maps(key)
        self.forces.put(self.ek.phase_index(key), (free, Cx, Du, np.reshape(Cs, (2 * self.n_iso, len(stuck))), stuck))

    # ------------------------------------------------------------------ state
    def from_python(self) -> None:
        """The run's current state into the loop's arrays (the candidate store empty)."""
        run, ek, si = self.run, self.ek, self.si
        p = ek.phase_index(run.key)
        if not self.modal.has[p]:
            self.pack_modal(run.key)
        m = run.mp(run.key)
        si[:] = 0
        si[ek.S_PHASE] = p
        si[ek.S_EV_INTERVAL] = -1
        si[ek.S_QUIET] = int(run.quiet)
        si[ek.S_STOPPED] = int(run.tracker.stopped)
        si[ek.S_NENT] = 1
        self.sf[ek.F_T] = run.t
        self.eta_buf[:len(m.red)] = run.eta[m.red]
        self.floor_buf[:len(run.floor)] = run.floor
        self.z[:] = run.z
        self.off[:] = run.off
        self.last_y[:] = run.last_Y
        self.ent_off[0] = run.off
        self.ent_p[0] = p
        self.mins[:] = [run.min_normal[n] for n in run.iso_names]

    def to_python(self) -> None:
        """The loop's state into the run's attributes (and its candidates into the run's)."""
        if self.stale:
            return
        run, ek, si = self.run, self.ek, self.si
        self.drain()
        key = ek.phase_key(int(si[ek.S_PHASE]), self.n_iso)
        m = run.mp(key)
        run.key, run.m = key, m
        run.eta = m.expand(self.eta_buf[:len(m.red)].copy())
        run.floor = self.floor_buf[:len(run.switch_rows(key))].copy()
        run.z, run.off, run.last_Y = self.z.copy(), self.off.copy(), self.last_y.copy()
        run.t = float(self.sf[ek.F_T])
        run.quiet = bool(si[ek.S_QUIET])
        run.tracker.stopped = bool(si[ek.S_STOPPED])
        self.stale = True

    def _account(self) -> None:
        """Steps, events, transitions and normal-force minima of the last call into the run."""
        run, ek, si = self.run, self.ek, self.si
        run.steps += int(si[ek.S_STEPS])
        run.events += int(si[ek.S_EVENTS])
        si[ek.S_STEPS] = si[ek.S_EVENTS] = 0
        for j, name in enumerate(run.iso_names):
            c: TransitionCounter = run.counters[name]
            a, b, r, u = (int(x) for x in self.trans[j])
            c.stick_to_slip += a
            c.slip_to_stick += b
            c.reversals += r
            c.uplifts += u
            run.min_normal[name] = float(self.mins[j])
        self.trans[:] = 0
        n = int(si[ek.S_NLOG])
        if n and run.event_log is not None:
            for t_e, row, p0, p1 in self.log[:n]:
                run.event_log.append((float(t_e), ek.phase_key(int(p0), self.n_iso), int(row),
                                      ek.phase_key(int(p1), self.n_iso)))
            si[ek.S_NLOG] = 0

    def drain(self) -> None:
        """The stored candidates into the run's (those that can still beat their peak), as
        deferred segments of their phase and entry; the store emptied."""
        run, ek, si = self.run, self.ek, self.si
        n = int(si[ek.S_NSTORE])
        if n:
            q_, k_, ts_, lo_, hi_, u_, eta_, p_, e_ = self.store
            peaks = [run.quantity_peak(q) for q in range(len(run.quantities))]
            segments: dict[tuple[int, int, float], Segment] = {}
            for c in range(n):
                q = int(q_[c])
                if u_[c] <= peaks[q]:
                    continue
                sk = (int(e_[c]), int(k_[c]), float(ts_[c]))
                seg = segments.get(sk)
                if seg is None:
                    m = run.mp(ek.phase_key(int(p_[c]), self.n_iso))
                    seg = segments[sk] = Segment.deferred(m, sk[2], eta_[c, :len(m.red)].copy(), sk[1], self.h,
                                                          run.exc, self.ent_off[sk[0]].copy())
                run.candidates[q].append((float(u_[c]), seg, float(lo_[c]), float(hi_[c])))
        e = int(si[ek.S_CUR_E])
        self.ent_off[0] = self.ent_off[e]
        self.ent_p[0] = self.ent_p[e]
        si[ek.S_CUR_E] = 0
        si[ek.S_NENT] = 1
        si[ek.S_NSTORE] = 0

    # ------------------------------------------------------------------ the march
    def run_block(self, k: int, k_stop: int) -> tuple[int, int]:
        """From interval ``k`` up to ``t[k_stop]`` in compiled code, events and all: returns
        ``(code, k)`` (``DONE``, ``DIVERGED``, or ``IRREGULAR`` at an interval of another
        length, which the caller integrates in Python; the run's attributes are then
        current). Chattering and inconsistent phases raise as in the Python path."""
        run, ek, si = self.run, self.ek, self.si
        if self.stale:
            self.from_python()
            self.stale = False
        si[ek.S_K] = k
        exc = run.exc
        tr = run.tracker
        while True:
            M, F = self.modal, self.forces
            code = ek.march(k_stop, exc.t, exc.ax, exc.ay, self.h, M.bufs["f"], M.bufs["c"], M.bufs["i"], M.lo, M.sh,
                            M.has, F.bufs["f"], F.bufs["i"], F.lo, F.sh, F.has, self.law, self.mu, self.margin,
                            self.iso_dof, run.floor_safety, si, self.sf,
                            self.eta_buf, self.floor_buf, self.z, self.v, self.off, self.last_y, self.y_entry,
                            self.pend_z, self.pend_v, self.pend_u, tr.peak, tr.time, run._qrows, run._jx, run._jy,
                            tr.journal_peak, tr.journal_time, run._normal_idx, self.mins, run._lim_idx, run._lim_val,
                            run.opts.tolerance, *self.scratch, *self.store, self.ent_off, self.ent_p, self.trans,
                            self.log)
            self._account()
            if code == ek.NEED_MODAL:
                self.pack_modal(ek.phase_key(int(si[ek.S_NEED]), self.n_iso))
            elif code == ek.NEED_FORCE:
                self.pack_force(ek.phase_key(int(si[ek.S_NEED]), self.n_iso))
            elif code == ek.FULL:
                self.drain()
            else:
                break
        k = int(si[ek.S_K])
        if code == DONE:
            return code, k
        self.to_python()
        if code == ek.CHATTER:
            raise FloatingPointError(f"too many events in one interval at t = {run.t:.6f} s (chattering)")
        if code == ek.INCONSISTENT:
            raise PhasesInconsistent(f"phases not consistent at t = {self.sf[ek.F_PEND_T]:.6f} s after "
                                     f"{ek.MAX_SWITCHES} switches")
        assert code in (DIVERGED, ek.IRREGULAR), code
        return code, k
