"""The compiled inner loop of the exact integrator (numba).

:func:`advance` marches the modal closed form of one phase across input intervals,
sampling every output on the sub-grid, keeping the peaks (and where they were), the
normal-force minima, and watching the switching functions; it stops at the first
sign change of a switching function, locates the event (:func:`locate_root`) and
evaluates its left limit, leaving the phase change to the Python code
(:mod:`.exact.events`); the run then goes on from
the event's time, inside the interval, in compiled code again. Conjugate modes are carried
once (their outputs are twice the real part), so the loop runs over about half the modes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Return codes of :func:`advance` (the same as in :mod:`.exact.segment`).
DONE, EVENT, IRREGULAR, DIVERGED = 0, 1, 2, 3


@njit(cache=True, nogil=True)
def segment_taus(t_k, h, n_sub, t0, out):  # pragma: no cover - compiled
    """Sample times (relative to ``t0``) of the rest of the interval ``[t_k, t_k + h]``
    from ``t0``: the sub-grid points after ``t0`` and the interval's end; their count.

    Arithmetic of :func:`rfbi_cli.solve.exact.modal.segment_taus`, operation for operation.
    """
    if t0 == t_k:
        for j in range(n_sub):
            out[j] = h * (j + 1) / n_sub
        return n_sub
    j0 = int(np.floor((t0 - t_k) / h * n_sub + 1e-9)) + 1
    ns = 0
    for jj in range(j0, n_sub):
        x = t_k + h * jj / n_sub - t0
        if x > 0.0:
            out[ns] = x
            ns += 1
    x = (t_k + h) - t0
    if x > 0.0:
        out[ns] = x
        ns += 1
    return ns


#: No fastmath flags. Reassociation and fused multiply-adds (``{"reassoc", "contract"}``, used
#: until model revision 4) let the dot products over the modes vectorise (about 10% of a full
#: case), but they let LLVM round differently wherever it inlines this kernel: a process that
#: compiled the kernels gave other last bits (1e-12 relative) than one that loaded them from
#: numba's cache, so a result depended on which process had compiled. Without them every
#: compilation rounds as IEEE arithmetic says, and results are the same to the last bit.
FAST: set = set()


@njit(cache=True, nogil=True, fastmath=FAST)
def advance(k0, t0, k1, t, ax, ay, h, Er, Ei, P1r, P1i, P2r, P2i, fgrid, lam, Bm, Cmr, Cmi, CTr, CTi, Du, off, Ssel, Sm, Su,
            absS, maxS, eta, peak, ptime, qrows, absB, maxB, jx, jy, jpeak, jtime, normal_idx, min_normal,
            lim_idx, lim_val, last_y, stop, xtol_rel, quiet, floor, cand_q, cand_k, cand_ts, cand_lo, cand_hi, cand_u,
            cand_eta, ncand, ev_y, ev_eta):  # pragma: no cover - compiled
    """Advance from ``t0`` (in interval ``k0``) towards ``t[k1]``; returns ``(code, k)``.

    A *segment* is the part of an interval in one phase: the whole interval (the cached
    sub-grid factors ``E``, ``P1``, ``P2``, split into real and imaginary parts, one row
    per sub-grid point) or, for the first, its rest after ``t0`` (an event's time;
    factors computed here from ``lam``; ``CTr``, ``CTi``: the output maps ``Cmr``, ``Cmi``
    transposed, modes by outputs, the phase's). ``eta`` (reduced modal state) is updated in
    place: at the start of the segment of interval ``k`` for EVENT and IRREGULAR, at
    the start of the segment of interval ``k`` for DIVERGED too (its first sample beyond
    the limits kept out of the peaks), at ``t[k]`` for DONE (``k1``, or earlier when the
    candidate buffer is nearly full).

    Every sub-interval between two samples is checked with the bound of
    :mod:`rfbi_cli.solve.exact.bounds` (``fgrid``: the modes' factors for the regular
    sub-step). A switching function whose bound could reach zero is searched
    (:func:`first_negative`); the earliest negative one is an EVENT: ``stop`` holds the
    segment's start, the sample index, the switching row and the bracket ``[lo, hi]``
    (``quiet``: the first sub-interval after an event that left the phases as they were,
    a marginal case, is checked at its sample only)
    (segment times) of its first sign change, and ``stop[5]`` the event's segment time
    (:func:`locate_root`) with the left limit there: the reduced modal state ``ev_eta`` and
    the outputs ``ev_y``; the samples before it are taken. A reported
    quantity (``qrows``: the refined channels, then the journals as x, y pairs in ``jx``,
    ``jy``) whose bound could beat its peak is a *candidate*: its quantity index, interval,
    segment start, bracket, upper bound and the segment's start state are stored
    (``ncand[0]`` of them) for the final search. The arithmetic is in real and imaginary
    parts, contiguous along the modes, so that the inner loops vectorise.
    """
    n_sub, m = Er.shape
    n_out = Cmr.shape[0]
    n_sw = Ssel.shape[0]
    n_ch = qrows.shape[0]
    n_j = jx.shape[0]
    n_q = n_ch + n_j + normal_idx.shape[0]  # the quantities with candidates (:func:`_candidates`)
    n_b = absB.shape[0]
    cap = cand_u.shape[0]
    er = np.empty(m)
    ei = np.empty(m)
    for i in range(m):
        er[i] = eta[i].real
        ei[i] = eta[i].imag
    b0r = np.empty(m)
    b0i = np.empty(m)
    b1r = np.empty(m)
    b1i = np.empty(m)
    jr = np.empty(m)
    ji = np.empty(m)
    w = np.empty(m)
    fsub = np.empty(m)  # the bound factors of an irregular sub-interval
    sar = np.empty(m)
    sai = np.empty(m)
    lam_r = np.empty(m)
    lam_i = np.empty(m)
    for i in range(m):
        lam_r[i] = lam[i].real
        lam_i[i] = lam[i].imag
    y = np.empty(n_out)
    yp = np.empty(n_out)
    g = np.empty(n_sw)
    gp = np.empty(n_sw)
    bq = np.empty(n_b)
    taus = np.empty(n_sub + 1)
    e0 = np.empty(m, dtype=np.complex128)
    eta_hi = np.empty(m, dtype=np.complex128)
    c0 = np.empty(m, dtype=np.complex128)
    c1 = np.empty(m, dtype=np.complex128)
    uu = np.empty(3)  # the segment's inputs at its start and their slope, for the searches (per segment)
    ss = np.empty(3)
    ue = np.empty(3)
    So = np.empty(n_sw)
    for r in range(n_sw):
        So[r] = _dot_off(Ssel, r, off)
    for o in range(n_out):
        yp[o] = last_y[o]
    for k in range(k0, k1):
        hk = t[k + 1] - t[k]
        if abs(hk - h) > 1e-9 * h:
            stop[0] = t0 if k == k0 else t[k]
            _store(eta, er, ei)
            return IRREGULAR, k
        if ncand[0] + n_sub * n_q > cap:
            ncand[0] = _compact(cand_q, cand_k, cand_ts, cand_lo, cand_hi, cand_u, cand_eta, ncand[0], peak,
                                jpeak, qrows, min_normal)
            if ncand[0] + n_sub * n_q > cap:
                _store(eta, er, ei)
                return DONE, k
        ts = t0 if k == k0 else t[k]
        partial = ts != t[k]
        ns = segment_taus(t[k], h, n_sub, ts, taus)
        sx, sy = (ax[k + 1] - ax[k]) / h, (ay[k + 1] - ay[k]) / h
        u0x, u0y = ax[k], ay[k]
        if partial:
            u0x += sx * (ts - t[k])
            u0y += sy * (ts - t[k])
        uu[0], uu[1], uu[2], ss[0], ss[1], ss[2] = u0x, u0y, 1.0, sx, sy, 0.0
        for i in range(m):
            cc0 = Bm[i, 0] * u0x + Bm[i, 1] * u0y + Bm[i, 2]
            cc1 = Bm[i, 0] * sx + Bm[i, 1] * sy
            b0r[i], b0i[i], b1r[i], b1i[i] = cc0.real, cc0.imag, cc1.real, cc1.imag
        for r in range(n_sw):
            acc = 0.0
            for o in range(n_out):
                acc += Ssel[r, o] * yp[o]
            gp[r] = acc
        stored = False  # the segment's start state copied to e0, c0, c1
        for i in range(m):  # sar, sai: the state at the start of each sub-interval in turn
            sar[i] = er[i]
            sai[i] = ei[i]
        xtol = max(xtol_rel * taus[ns - 1], 1e-15) if ns > 0 else 1e-15
        for j in range(ns):
            tau = taus[j]
            ta = taus[j - 1] if j > 0 else 0.0
            delta = tau - ta
            # the modes' weights on this sub-interval, from the state at its start
            regular = not partial and abs(delta * n_sub - h) <= 1e-9 * h
            if regular:
                wsum = _weights(sar, sai, fgrid, lam_r, lam_i, b0r, b0i, b1r, b1i, ta, w)
            else:
                for i in range(m):
                    fsub[i] = _factor(lam[i], delta)
                wsum = _weights(sar, sai, fsub, lam_r, lam_i, b0r, b0i, b1r, b1i, ta, w)
            if partial:
                for i in range(m):
                    e, p1, p2 = _phi(lam[i], tau)
                    v = e * complex(er[i], ei[i]) + p1 * complex(b0r[i], b0i[i]) + p2 * complex(b1r[i], b1i[i])
                    jr[i] = v.real
                    ji[i] = v.imag
            else:
                for i in range(m):
                    jr[i] = (Er[j, i] * er[i] - Ei[j, i] * ei[i] + P1r[j, i] * b0r[i] - P1i[j, i] * b0i[i]
                             + P2r[j, i] * b1r[i] - P2i[j, i] * b1i[i])
                    ji[i] = (Er[j, i] * ei[i] + Ei[j, i] * er[i] + P1r[j, i] * b0i[i] + P1i[j, i] * b0r[i]
                             + P2r[j, i] * b1i[i] + P2i[j, i] * b1r[i])
            ux, uy = u0x + sx * tau, u0y + sy * tau
            # y = Re(C eta) + off + Du u, mode by mode across all outputs at once: each output
            # sums its terms in the order of the modes, as a dot product per output would, so
            # the loop over the outputs vectorises without reassociation (bit for bit the same)
            for o in range(n_out):
                y[o] = 0.0
            for i in range(m):
                a, b = jr[i], ji[i]
                for o in range(n_out):
                    y[o] += CTr[i, o] * a - CTi[i, o] * b
            for o in range(n_out):
                y[o] = y[o] + off[o] + Du[o, 0] * ux + Du[o, 1] * uy + Du[o, 2]
            # beyond a journal's limit, or not finite: diverged, this sample kept out of the peaks
            beyond = False
            for q in range(lim_idx.shape[0]):
                if not (abs(y[lim_idx[q, 0]]) <= lim_val[q] and abs(y[lim_idx[q, 1]]) <= lim_val[q]):
                    beyond = True
            for o in range(n_out):
                if not np.isfinite(y[o]):
                    beyond = True
            if beyond:
                stop[0] = ts
                _store(eta, er, ei)
                return DIVERGED, k
            # switching functions: a sign change cannot hide where min(ends) exceeds the bound
            best_row, best_lo, best_hi, best_x = -1, 0.0, 0.0, -1.0
            for r in range(n_sw):
                acc = 0.0
                for o in range(n_out):
                    acc += Ssel[r, o] * y[o]
                g[r] = acc
                lo_g = min(gp[r], acc)
                if lo_g > maxS[r] * wsum or (quiet and k == k0 and j == 0 and partial and acc >= 0.0):
                    continue  # (after a marginal event the first sub-interval is searched only if it ends below zero)
                bnd = 0.0
                for i in range(m):
                    bnd += absS[r, i] * w[i]
                if lo_g > bnd:
                    continue
                if not stored:
                    for i in range(m):
                        e0[i] = complex(er[i], ei[i])
                        c0[i] = complex(b0r[i], b0i[i])
                        c1[i] = complex(b1r[i], b1i[i])
                    stored = True
                found, flo, fhi = first_negative(ta, tau, gp[r], acc, lam, e0, c0, c1, Sm[r], Su[r], So[r], absS[r],
                                                 uu, ss, xtol, floor[r])
                if not found:
                    continue
                if best_row >= 0 and flo < best_hi and fhi > best_lo:
                    # overlapping brackets: the earlier root decides, not the narrower bracket
                    x_new = bracket_root(flo, fhi, xtol, lam, e0, c0, c1, Sm[r], Su[r], So[r], uu, ss)
                    if best_x < 0.0:
                        best_x = bracket_root(best_lo, best_hi, xtol, lam, e0, c0, c1, Sm[best_row], Su[best_row],
                                              So[best_row], uu, ss)
                    if x_new < best_x:
                        best_row, best_lo, best_hi, best_x = r, flo, fhi, x_new
                elif best_row < 0 or fhi <= best_lo:
                    best_row, best_lo, best_hi, best_x = r, flo, fhi, -1.0
            if best_row >= 0:
                stop[0] = ts
                stop[1] = j
                stop[2] = best_row
                stop[3] = best_lo
                stop[4] = best_hi
                # the event located (:func:`locate_root`), its left limit: ``ev_eta``, ``ev_y``
                tau_e = locate_root(best_lo, best_hi, xtol, lam, e0, c0, c1, Sm[best_row], Su[best_row],
                                    So[best_row], uu, ss)
                stop[5] = tau_e
                _state_at(tau_e, lam, e0, c0, c1, ev_eta)
                ue[0], ue[1], ue[2] = u0x + sx * tau_e, u0y + sy * tau_e, 1.0
                for o in range(n_out):
                    ev_y[o] = _row_at(ev_eta, Cmr, Cmi, Du, off, o, ue)
                # the sub-interval up to the event, within [ta, best_hi]: a candidate where it could
                # beat a peak (the caller cuts its bracket at the event)
                _state_at(best_hi, lam, e0, c0, c1, eta_hi)
                ue[0], ue[1], ue[2] = u0x + sx * best_hi, u0y + sy * best_hi, 1.0
                for o in range(n_out):
                    y[o] = _row_at(eta_hi, Cmr, Cmi, Du, off, o, ue)
                _candidates(k, ts, ta, best_hi, yp, y, w, wsum, qrows, jx, jy, normal_idx, absB, maxB, peak, jpeak,
                            min_normal, er, ei,
                            cand_q, cand_k, cand_ts, cand_lo, cand_hi, cand_u, cand_eta, ncand)
                _store(eta, er, ei)
                return EVENT, k
            tt = ts + tau
            for o in range(n_out):
                a = abs(y[o])
                if a > peak[o]:
                    peak[o] = a
                    ptime[o] = tt
            for q in range(n_j):
                if _may_beat(y[jx[q]], y[jy[q]], jpeak[q]):
                    rr = np.hypot(y[jx[q]], y[jy[q]])
                    if rr > jpeak[q]:
                        jpeak[q] = rr
                        jtime[q] = tt
            for q in range(normal_idx.shape[0]):
                if y[normal_idx[q]] < min_normal[q]:
                    min_normal[q] = y[normal_idx[q]]
            # reported quantities: a candidate where the bound could beat the peak (or the minimum)
            _candidates(k, ts, ta, tau, yp, y, w, wsum, qrows, jx, jy, normal_idx, absB, maxB, peak, jpeak, min_normal,
                        er, ei, cand_q, cand_k, cand_ts, cand_lo, cand_hi, cand_u, cand_eta, ncand)
            for o in range(n_out):
                yp[o] = y[o]
            for r in range(n_sw):
                gp[r] = g[r]
            for i in range(m):
                sar[i] = jr[i]
                sai[i] = ji[i]
        if ns == 0:  # the segment starts at the interval's end
            continue
        for i in range(m):
            er[i] = jr[i]
            ei[i] = ji[i]
        for o in range(n_out):
            last_y[o] = y[o]
    _store(eta, er, ei)
    return DONE, k1


@njit(cache=True, nogil=True, inline="always")
def _weights(sr, si, fac, lam_r, lam_i, b0r, b0i, b1r, b1i, ta, w):  # pragma: no cover - compiled
    """Each mode's bound weight on a sub-interval into ``w`` (``fac``: its bound factors; the
    state at its start ``ta`` in real and imaginary parts ``sr``, ``si``); their sum.
    ``fac |lam^2 eta(ta) + lam (b0 + b1 ta) + b1|`` (:mod:`rfbi_cli.solve.exact.bounds`)."""
    wsum = 0.0
    for i in range(w.shape[0]):
        pr, pim = sr[i], si[i]
        lr, li = lam_r[i], lam_i[i]
        l2r, l2i = lr * lr - li * li, 2.0 * lr * li
        br = b0r[i] + b1r[i] * ta
        bi = b0i[i] + b1i[i] * ta
        cr = l2r * pr - l2i * pim + lr * br - li * bi + b1r[i]
        ci = l2r * pim + l2i * pr + lr * bi + li * br + b1i[i]
        w[i] = fac[i] * np.sqrt(cr * cr + ci * ci)
    for i in range(w.shape[0]):  # apart, so that the loop above vectorises (the same sum, in order)
        wsum += w[i]
    return wsum


@njit(cache=True, nogil=True)
def _candidates(k, ts, ta, tb, yp, y, w, wsum, qrows, jx, jy, normal_idx, absB, maxB, peak, jpeak, min_normal, er, ei,
                cand_q, cand_k, cand_ts, cand_lo, cand_hi, cand_u, cand_eta, ncand):  # pragma: no cover - compiled
    """Record the sub-interval ``[ta, tb]`` of the segment of interval ``k`` starting at ``ts``
    (outputs ``yp`` and ``y`` at its ends, the modes' weights ``w`` summing to ``wsum``, the
    segment's start state ``er``, ``ei``) as a candidate of every reported quantity whose
    bound could beat its peak: first against the cheap ``max |C| sum w``, then exactly.

    The quantities: the refined channels (``qrows``: their ``|y|``), the journals (``jx``,
    ``jy``: their lengths), then the normal forces (``normal_idx``: ``-N``, whose peak is
    minus the least normal force ``min_normal``); ``absB`` holds their rows in the order
    channels, journal x, journal y, normal forces."""
    n_ch = qrows.shape[0]
    n_j = jx.shape[0]
    n_n = normal_idx.shape[0]
    m = w.shape[0]
    for q in range(n_ch + n_j + n_n):
        if q >= n_ch + n_j:  # a normal force: how far below its least value it could reach
            qq = q - n_ch - n_j
            o = normal_idx[qq]
            r = n_ch + 2 * n_j + qq
            top = max(-yp[o], -y[o])
            best = -min_normal[qq]
            if top + maxB[r] * wsum <= best:
                continue
            bnd = 0.0
            for i in range(m):
                bnd += absB[r, i] * w[i]
            ub = top + bnd
            if ub <= best:
                continue
        elif q < n_ch:
            o = qrows[q]
            top = max(abs(yp[o]), abs(y[o]))
            if top + maxB[q] * wsum <= peak[o]:
                continue
            bnd = 0.0
            for i in range(m):
                bnd += absB[q, i] * w[i]
            ub = top + bnd
            if ub <= peak[o]:
                continue
        else:
            qq = q - n_ch
            xa, ya, xb, yb = yp[jx[qq]], yp[jy[qq]], y[jx[qq]], y[jy[qq]]
            # first with upper estimates of the lengths (no hypot: :func:`_length_above`), then exactly
            top_u = max(_length_above(xa, ya), _length_above(xb, yb))
            if top_u + (maxB[n_ch + qq] + maxB[n_ch + n_j + qq]) * wsum <= jpeak[qq]:
                continue
            bx = 0.0
            by = 0.0
            for i in range(m):
                bx += absB[n_ch + qq, i] * w[i]
                by += absB[n_ch + n_j + qq, i] * w[i]
            if top_u + _length_above(bx, by) <= jpeak[qq]:
                continue
            top = max(np.hypot(xa, ya), np.hypot(xb, yb))
            if top + (maxB[n_ch + qq] + maxB[n_ch + n_j + qq]) * wsum <= jpeak[qq]:
                continue
            ub = top + np.hypot(bx, by)
            if ub <= jpeak[qq]:
                continue
        nc = ncand[0]
        if nc >= cand_u.shape[0]:  # the caller leaves room for an interval's candidates: never here
            raise IndexError("the candidate buffer is full")
        cand_q[nc], cand_k[nc], cand_ts[nc] = q, k, ts
        cand_lo[nc], cand_hi[nc], cand_u[nc] = ta, tb, ub
        for i in range(m):
            cand_eta[nc, i] = complex(er[i], ei[i])
        ncand[0] = nc + 1


@njit(cache=True, nogil=True, inline="always")
def _length_above(x, y):  # pragma: no cover - compiled
    """An upper bound of ``hypot(x, y)`` without its cost: the root of the squares with a
    margin for their rounding where they neither overflow nor underflow, else the sum of
    the magnitudes (with the same margin)."""
    a = max(abs(x), abs(y))
    if 1e-150 < a < 1e150:
        return np.sqrt(x * x + y * y) * (1.0 + 1e-12)
    return (abs(x) + abs(y)) * (1.0 + 1e-12)


@njit(cache=True, nogil=True, inline="always")
def _may_beat(x, y, peak):  # pragma: no cover - compiled
    """False only where ``hypot(x, y) <= peak`` for certain (squared lengths, a margin for
    their rounding, where nothing under- or overflows): the exact comparison is left to
    the caller."""
    if not (1e-150 < peak < 1e150 and abs(x) < 1e150 and abs(y) < 1e150):
        return True
    return not (x * x + y * y <= peak * peak * (1.0 - 1e-12))


@njit(cache=True, nogil=True)
def _row_at(eta, Cr, Ci, Du, off, o, u):  # pragma: no cover - compiled
    """Output ``o`` from the reduced modal state, its map split in real and imaginary parts
    (the whole maps and a row index: no row views, whose reference counts cost more than
    the sum)."""
    acc = off[o] + Du[o, 0] * u[0] + Du[o, 1] * u[1] + Du[o, 2] * u[2]
    for i in range(eta.shape[0]):
        acc += Cr[o, i] * eta[i].real - Ci[o, i] * eta[i].imag
    return acc


@njit(cache=True, nogil=True)
def _dot_off(Ssel, r, off):  # pragma: no cover - compiled
    acc = 0.0
    for o in range(off.shape[0]):
        acc += Ssel[r, o] * off[o]
    return acc


@njit(cache=True, nogil=True)
def quantity_best(q, qrows, n_j, peak, jpeak, min_normal):  # pragma: no cover - compiled
    """The value a candidate of quantity ``q`` must beat (:func:`_candidates`' order): a
    channel's peak, a journal's, or minus an isolator's least normal force."""
    n_ch = qrows.shape[0]
    if q < n_ch:
        return peak[qrows[q]]
    if q < n_ch + n_j:
        return jpeak[q - n_ch]
    return -min_normal[q - n_ch - n_j]


@njit(cache=True, nogil=True)
def _compact(cand_q, cand_k, cand_ts, cand_lo, cand_hi, cand_u, cand_eta, n, peak, jpeak, qrows,
             min_normal):  # pragma: no cover
    """Drop the candidates that can no longer beat their quantity's peak; the new count."""
    n_j = jpeak.shape[0]
    kept = 0
    for c in range(n):
        q = cand_q[c]
        p = quantity_best(q, qrows, n_j, peak, jpeak, min_normal)
        if cand_u[c] <= p:
            continue
        cand_q[kept], cand_k[kept], cand_ts[kept] = cand_q[c], cand_k[c], cand_ts[c]
        cand_lo[kept], cand_hi[kept], cand_u[kept] = cand_lo[c], cand_hi[c], cand_u[c]
        for i in range(cand_eta.shape[1]):
            cand_eta[kept, i] = cand_eta[c, i]
        kept += 1
    return kept


@njit(cache=True, nogil=True)
def _store(eta, er, ei):  # pragma: no cover - compiled
    for i in range(eta.shape[0]):
        eta[i] = complex(er[i], ei[i])


@njit(cache=True, nogil=True)
def _phi(lam, x):  # pragma: no cover - compiled
    """``e^{lam x}``, phi1 and phi2 of one mode (Taylor series where lam x is small)."""
    z = lam * x
    e = np.exp(z)
    if z.real * z.real + z.imag * z.imag < 1e-6:  # |z| < 1e-3 (no hypot)
        return (e, x * (1.0 + z / 2.0 + z * z / 6.0 + z * z * z / 24.0),
                x * x * (0.5 + z / 6.0 + z * z / 24.0 + z * z * z / 120.0))
    return e, (e - 1.0) / lam, (e - 1.0 - z) / (lam * lam)


@njit(cache=True, nogil=True)
def switch_at(x, lam, e0, c0, c1, sm, su, so, u0, slope):  # pragma: no cover - compiled
    """One switching function at ``tau = x`` from the closed form on the reduced modes."""
    acc = so + su[0] * (u0[0] + slope[0] * x) + su[1] * (u0[1] + slope[1] * x) + su[2]
    for i in range(lam.shape[0]):
        e, p1, p2 = _phi(lam[i], x)
        eta = e * e0[i] + p1 * c0[i] + p2 * c1[i]
        acc += sm[i].real * eta.real - sm[i].imag * eta.imag
    return acc


@njit(cache=True, nogil=True)
def brent_root(a, b, fa, fb, xtol, lam, e0, c0, c1, sm, su, so, u0, slope):  # pragma: no cover - compiled
    """Brent's method (zeroin) for a root of :func:`switch_at` in [a, b], fa fb <= 0."""
    c, fc = a, fa
    d = e = b - a
    for _ in range(200):
        if fb * fc > 0.0:
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * 2.2e-16 * abs(b) + 0.5 * xtol
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p = 2.0 * m * s
                q = 1.0 - s
            else:
                q0 = fa / fc
                r = fb / fc
                p = s * (2.0 * m * q0 * (q0 - r) - (b - a) * (r - 1.0))
                q = (q0 - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e = d
                d = p / q
            else:
                d = m
                e = m
        else:
            d = m
            e = m
        a, fa = b, fb
        if abs(d) > tol:
            b += d
        elif m > 0.0:
            b += tol
        else:
            b -= tol
        fb = switch_at(b, lam, e0, c0, c1, sm, su, so, u0, slope)
    return b


@njit(cache=True, nogil=True)
def bracket_root(lo, hi, xtol, lam, e0, c0, c1, sm, su, so, u0, slope):  # pragma: no cover - compiled
    """The root in a bracket of :func:`first_negative` (``lo`` itself where the function is
    not positive there), to compare the brackets of two switching functions that overlap."""
    fa = switch_at(lo, lam, e0, c0, c1, sm, su, so, u0, slope)
    if fa <= 0.0:
        return lo
    fb = switch_at(hi, lam, e0, c0, c1, sm, su, so, u0, slope)
    if fb >= 0.0:
        return hi
    return brent_root(lo, hi, fa, fb, xtol, lam, e0, c0, c1, sm, su, so, u0, slope)


@njit(cache=True, nogil=True)
def locate_root(lo, hi, tol, lam, e0, c0, c1, sm, su, so, u0, slope):  # pragma: no cover - compiled
    """The event time in ``(lo, hi]`` where :func:`switch_at` turns negative (the bracket of
    :func:`first_negative`), on the violated side of the root (``g <= 0`` there); ``tol``
    the absolute time tolerance. The algorithm of
    :meth:`rfbi_cli.solve.exact.events.EventHandling.locate`, step for step."""
    g_lo = switch_at(lo, lam, e0, c0, c1, sm, su, so, u0, slope)
    if g_lo <= 0.0:
        # a function that starts at zero (a slip that just began): step back from hi
        x = hi
        found = False
        for _ in range(60):
            x = lo + 0.5 * (x - lo)
            g_lo = switch_at(x, lam, e0, c0, c1, sm, su, so, u0, slope)
            if g_lo > 0.0:
                found = True
                break
        if not found:
            return hi if lo == 0.0 and hi <= 1e-12 else lo + 1e-3 * (hi - lo)
        lo = x
    g_hi = switch_at(hi, lam, e0, c0, c1, sm, su, so, u0, slope)
    x = lo if g_hi > 0.0 else brent_root(lo, hi, g_lo, g_hi, tol, lam, e0, c0, c1, sm, su, so, u0, slope)
    while switch_at(x, lam, e0, c0, c1, sm, su, so, u0, slope) > 0.0 and x < hi:
        x = min(hi, x + tol)
    return x


@njit(cache=True, nogil=True)
def take_point(y, t, peak, ptime, jx, jy, jpeak, jtime, lim_idx, lim_val):  # pragma: no cover - compiled
    """One sample ``y`` at time ``t`` into the peaks (the single-column case of
    :meth:`rfbi_cli.solve.base.PeakTracker.update`, with journal limits ``lim_idx``,
    ``lim_val``). Returns False where the sample is beyond a limit or not finite (it is
    not taken; the tracker then stops)."""
    if lim_idx.shape[0] > 0:
        for o in range(y.shape[0]):
            if not np.isfinite(y[o]):
                return False
        for q in range(lim_idx.shape[0]):
            if abs(y[lim_idx[q, 0]]) > lim_val[q] or abs(y[lim_idx[q, 1]]) > lim_val[q]:
                return False
    for o in range(y.shape[0]):
        a = abs(y[o])
        if a > peak[o]:
            peak[o] = a
            ptime[o] = t
    for q in range(jx.shape[0]):
        r = np.hypot(y[jx[q]], y[jy[q]])
        if r > jpeak[q]:
            jpeak[q] = r
            jtime[q] = t
    return True


@njit(cache=True, nogil=True)
def sample(tau, lam, e0, c0, c1, Cm, Du, off, u0, slope):  # pragma: no cover - compiled
    """Outputs (channels x len(tau)) and the reduced modal states at the times ``tau``."""
    m = lam.shape[0]
    n_out = Cm.shape[0]
    Y = np.empty((n_out, tau.shape[0]))
    etas = np.empty((m, tau.shape[0]), dtype=np.complex128)
    for j in range(tau.shape[0]):
        x = tau[j]
        for i in range(m):
            e, p1, p2 = _phi(lam[i], x)
            etas[i, j] = e * e0[i] + p1 * c0[i] + p2 * c1[i]
        ux, uy = u0[0] + slope[0] * x, u0[1] + slope[1] * x
        for o in range(n_out):
            acc = off[o] + Du[o, 0] * ux + Du[o, 1] * uy + Du[o, 2]
            for i in range(m):
                acc += Cm[o, i].real * etas[i, j].real - Cm[o, i].imag * etas[i, j].imag
            Y[o, j] = acc
    return Y, etas


@njit(cache=True, nogil=True)
def _factor(lam, delta):  # pragma: no cover - compiled
    """A mode's bound factor on a sub-interval of length ``delta`` (see exact.bounds)."""
    a2 = lam.real * lam.real + lam.imag * lam.imag
    f = delta * delta / 8.0
    if a2 > 0.0 and 2.0 / a2 < f:
        f = 2.0 / a2
    if lam.real > 0.0:
        f *= np.exp(lam.real * delta)
    return f * (1.0 + 1e-9)


@njit(cache=True, nogil=True)
def _state_at(x, lam, e0, c0, c1, eta):  # pragma: no cover - compiled
    """The reduced modal state at segment time ``x`` into ``eta``."""
    for i in range(lam.shape[0]):
        e, p1, p2 = _phi(lam[i], x)
        eta[i] = e * e0[i] + p1 * c0[i] + p2 * c1[i]


@njit(cache=True, nogil=True)
def _row(x, eta, cm, du, off, u0, slope):  # pragma: no cover - compiled
    """One output row (or switching function) from the modal state at segment time ``x``."""
    acc = off + du[0] * (u0[0] + slope[0] * x) + du[1] * (u0[1] + slope[1] * x) + du[2]
    for i in range(eta.shape[0]):
        acc += cm[i].real * eta[i].real - cm[i].imag * eta[i].imag
    return acc


@njit(cache=True, nogil=True)
def _curvatures(a, st, n, lam, c0, c1, d2):  # pragma: no cover - compiled
    """``|lam^2 eta(a) + lam (b0 + b1 a) + b1|`` of every mode into ``d2`` (``eta(a)``: row ``n`` of ``st``)."""
    for i in range(lam.shape[0]):
        v = lam[i] * lam[i] * st[n, i] + lam[i] * (c0[i] + c1[i] * a) + c1[i]
        d2[i] = np.sqrt(v.real * v.real + v.imag * v.imag)


@njit(cache=True, nogil=True)
def _cubic_minimum(g0, g1, g2, m3, d):  # pragma: no cover - compiled
    """A lower bound of ``g0 + g1 s + g2 s^2 / 2 - m3 s^3 / 6`` over ``0 <= s <= d``: with
    ``m3 s^3 <= m3 d s^2`` the quadratic ``g0 + g1 s + c s^2``, ``c = g2 / 2 - m3 d / 6``, at its
    ends or, convex with its vertex inside, at the vertex."""
    c = 0.5 * g2 - m3 * d / 6.0
    lo = min(g0, g0 + g1 * d + c * d * d)
    if c > 0.0:
        sv = -g1 / (2.0 * c)
        if 0.0 < sv < d:
            lo = min(lo, g0 - g1 * g1 / (4.0 * c))
    return lo


@njit(cache=True, nogil=True)
def _noise(a, b, eta_a, lam, e0, c0, c1, sm, su, so, u0, slope, floor):  # pragma: no cover - compiled
    """The rounding of a switching function's modal sum on ``[a, b]`` (:func:`first_negative`):
    64 ulps of the sum of its terms' magnitudes at both ends, plus ``floor``; ``eta_a`` the
    state at ``a``."""
    scale = abs(so) + abs(su[2])
    eta = np.empty(lam.shape[0], dtype=np.complex128)
    _state_at(b, lam, e0, c0, c1, eta)
    for x, st in ((a, eta_a), (b, eta)):
        scale += abs(su[0] * (u0[0] + slope[0] * x)) + abs(su[1] * (u0[1] + slope[1] * x))
        for i in range(lam.shape[0]):
            scale += abs(sm[i]) * abs(st[i])
    return 64.0 * 2.2e-16 * scale + floor


@njit(cache=True, nogil=True)
def first_negative(a, b, ga, gb, lam, e0, c0, c1, sm, su, so, abss, u0, slope, xtol, floor):  # pragma: no cover
    """The first sign change of a switching function in ``[a, b]`` of a segment, rigorously.

    Depth-first, left piece first. A piece ``[p, p + d]`` holds no negative value when
    both its ends exceed the interpolation bound, or, from a non-negative start, when the
    concave minorant ``g(p) + g'(p) s - M s^2 / 2`` (``M`` bounds ``|g''|`` on the piece)
    is positive at its end, or when the cubic minorant ``g(p) + g'(p) s + g''(p) s^2 / 2 -
    M3 s^3 / 6`` (``M3`` bounds the third derivative: a mode's is ``lambda`` times its
    second) stays above half the rounding allowance below zero on it (:func:`_cubic_minimum`;
    from the start value as evaluated, so no value the bisection could meet there would
    count as negative: the search returns what it would without this test; it is what
    ends the search of a slip that starts at the friction limit, flat in value and
    slope). A piece with a sign change at its ends is the bracket once
    ``g`` is provably monotone on it (``g'(p) + M d < 0``: one root) or narrower than
    ``xtol``. Other pieces are halved, down to ``xtol``. A value counts as negative
    below ``-noise``, the rounding of the modal sum (64 ulps of the sum of its terms'
    magnitudes at the ends, plus ``floor``: the phase's representation error, what the
    modal state at the phase's entry makes of a value the direct state gives exactly,
    the conditioning of the modes): a function that starts at zero at an event (a slip's
    velocity) is not an event at once; nor is a value within ``xtol`` of a segment's start
    (an event's instant, where the phases were made consistent). Returns ``(found, lo, hi)``: ``g(lo) >= -noise >
    g(hi)``, everything before ``lo`` proven non-negative (up to dips narrower than
    ``xtol``), a single root in between.
    """
    m = lam.shape[0]
    d2 = np.empty(m)
    eta = np.empty(m, dtype=np.complex128)
    depth = 128
    st_a = np.empty(depth)
    st_b = np.empty(depth)
    st_ga = np.empty(depth)
    st_gb = np.empty(depth)
    st_eta = np.empty((depth, m), dtype=np.complex128)  # the state at each piece's start
    st_ra = np.empty(depth)  # each piece's start value as evaluated (before any rounding clamp)
    absl = np.empty(m)
    for i in range(m):
        absl[i] = np.sqrt(lam[i].real * lam[i].real + lam[i].imag * lam[i].imag) * (1.0 + 1e-12)
    eta_a = np.empty(m, dtype=np.complex128)
    _state_at(a, lam, e0, c0, c1, eta_a)
    for i in range(m):
        eta[i] = eta_a[i]
    noise = -1.0  # computed when a value first is negative (most searches meet none)
    st_ra[0] = ga
    if a == 0.0 and ga < 0.0:
        ga = 0.0  # the segment starts at an event: consistent there by construction
    if ga < 0.0 or gb < 0.0:
        noise = _noise(a, b, eta, lam, e0, c0, c1, sm, su, so, u0, slope, floor)
    if -noise <= ga < 0.0:
        ga = 0.0
    if -noise <= gb < 0.0 or (a == 0.0 and b <= xtol):
        gb = 0.0
    at_start = a == 0.0
    du_slope = su[0] * slope[0] + su[1] * slope[1]
    n = 1
    st_a[0], st_b[0], st_ga[0], st_gb[0] = a, b, ga, gb
    for i in range(m):
        st_eta[0, i] = eta[i]
    while n > 0:
        n -= 1
        pa, pb, fa, fb = st_a[n], st_b[n], st_ga[n], st_gb[n]
        d = pb - pa
        _curvatures(pa, st_eta, n, lam, c0, c1, d2)
        curv = 0.0
        bnd = 0.0
        dg = du_slope
        g2 = 0.0  # g'' at pa: the modal part alone (the input's part is linear in time)
        m3 = 0.0  # bounds the third derivative on the piece: eta^(3) = lam eta'', eta''(s) = e^(lam s) eta''(pa)
        for i in range(m):
            grow = np.exp(lam[i].real * d) if lam[i].real > 0.0 else 1.0
            curv += abss[i] * d2[i] * grow
            m3 += abss[i] * absl[i] * d2[i] * grow
            bnd += abss[i] * d2[i] * _factor(lam[i], d)
            dv = lam[i] * st_eta[n, i] + c0[i] + c1[i] * pa
            dg += sm[i].real * dv.real - sm[i].imag * dv.imag
            v2 = lam[i] * dv + c1[i]
            g2 += sm[i].real * v2.real - sm[i].imag * v2.imag
        if fb < 0.0:
            if d <= xtol or (fa >= 0.0 and dg + curv * d < 0.0):
                return True, pa, pb
        else:
            if min(fa, fb) > bnd:
                continue
            if fa >= 0.0 and fa + dg * d - 0.5 * curv * d * d > 0.0:
                continue  # the concave minorant is positive at both ends
            # the cubic minorant g(pa) + g' s + g'' s^2 / 2 - M3 s^3 / 6 >= -noise / 2 on the piece:
            # no value the bisection could meet there counts as negative (a slip that starts with
            # zero acceleration: g, g' = 0, g'' > 0, where the quadratic one needs the tolerance)
            q = _cubic_minimum(st_ra[n], dg, g2, m3, d)
            if q < 0.0 and noise < 0.0:
                noise = _noise(a, b, eta_a, lam, e0, c0, c1, sm, su, so, u0, slope, floor)
            if q >= 0.0 or q >= -0.5 * noise:
                continue
            if d <= xtol or n + 2 > depth:
                continue  # a dip narrower than the tolerance
        mid = pa + 0.5 * d
        if not (pa < mid < pb):
            if fb < 0.0:
                return True, pa, pb
            continue
        _state_at(mid, lam, e0, c0, c1, eta)
        fm = _row(mid, eta, sm, su, so, u0, slope)
        fm_raw = fm
        if fm < 0.0 and noise < 0.0:
            noise = _noise(a, b, eta_a, lam, e0, c0, c1, sm, su, so, u0, slope, floor)
        if -noise <= fm < 0.0 or (at_start and mid <= xtol):
            fm = 0.0  # rounding, or the event instant itself (its phases were made consistent there)
        if fm < 0.0:  # the first sign change is in the left half
            st_a[n], st_b[n], st_ga[n], st_gb[n] = pa, mid, fa, fm
            n += 1
        else:
            for i in range(m):
                st_eta[n + 1, i] = st_eta[n, i]  # the left half starts where its parent did
                st_eta[n, i] = eta[i]
            st_ra[n + 1] = st_ra[n]
            st_ra[n] = fm_raw
            st_a[n], st_b[n], st_ga[n], st_gb[n] = mid, pb, fm, fb
            st_a[n + 1], st_b[n + 1], st_ga[n + 1], st_gb[n + 1] = pa, mid, fa, fm
            n += 2
    return False, a, b


@njit(cache=True, nogil=True)
def _value(x, eta, Cr, du, off, u0, slope, signed):  # pragma: no cover - compiled
    """sqrt(sum_r y_r(x)^2) of the rows ``Cr`` (one row: |y|) from the modal state at ``x``;
    ``signed``: the one row's value itself."""
    if signed:
        return _row(x, eta, Cr[0], du[0], off[0], u0, slope)
    acc2 = 0.0
    for r in range(Cr.shape[0]):
        v = _row(x, eta, Cr[r], du[r], off[r], u0, slope)
        acc2 += v * v
    return np.sqrt(acc2)


@njit(cache=True, nogil=True)
def search_level(best, rtol, signed):  # pragma: no cover - compiled
    """What a bound must exceed to be searched against the best value found: ``best`` and
    ``rtol`` of it (``best + rtol |best|`` for a signed value, which may be negative)."""
    return best + rtol * abs(best) if signed else best * (1.0 + rtol)


@njit(cache=True, nogil=True)
def peak_search(lo, hi, lam, e0, c0, c1, Cr, du, off, u0, slope, best, t_best, rtol, atol,
                signed=False):  # pragma: no cover
    """The largest value of a reported quantity in ``[lo, hi]`` of a segment, rigorously.

    Depth-first bisection: a piece is dropped once the larger of its end values plus its
    interpolation bound (for a journal, the length of the x and y bounds) cannot beat the
    best value found by more than ``rtol`` of it (plus ``atol``). Returns the best value
    and its segment time (``t_best`` unchanged if nothing beat ``best``). ``signed``: the
    largest value of the one row ``Cr`` itself, not of its magnitude (the least normal force
    is the largest of ``-N``), dropped against ``best + rtol |best|``.
    """
    m = lam.shape[0]
    d2 = np.empty(m)
    eta = np.empty(m, dtype=np.complex128)
    absC = np.abs(Cr)
    depth = 256
    st_a = np.empty(depth)
    st_b = np.empty(depth)
    st_va = np.empty(depth)
    st_vb = np.empty(depth)
    st_eta = np.empty((depth, m), dtype=np.complex128)
    _state_at(hi, lam, e0, c0, c1, eta)
    vb = _value(hi, eta, Cr, du, off, u0, slope, signed)
    _state_at(lo, lam, e0, c0, c1, eta)
    va = _value(lo, eta, Cr, du, off, u0, slope, signed)
    if va > best:
        best, t_best = va, lo
    if vb > best:
        best, t_best = vb, hi
    n = 1
    st_a[0], st_b[0], st_va[0], st_vb[0] = lo, hi, va, vb
    for i in range(m):
        st_eta[0, i] = eta[i]
    while n > 0:
        n -= 1
        pa, pb, fa, fb = st_a[n], st_b[n], st_va[n], st_vb[n]
        d = pb - pa
        _curvatures(pa, st_eta, n, lam, c0, c1, d2)
        for i in range(m):
            d2[i] *= _factor(lam[i], d)
        b2 = 0.0
        for r in range(Cr.shape[0]):
            bnd = 0.0
            for i in range(m):
                bnd += absC[r, i] * d2[i]
            b2 += bnd * bnd
        if max(fa, fb) + np.sqrt(b2) <= search_level(best, rtol, signed) + atol:
            continue
        mid = pa + 0.5 * d
        if not (pa < mid < pb) or n + 2 > depth:
            continue
        _state_at(mid, lam, e0, c0, c1, eta)
        vm = _value(mid, eta, Cr, du, off, u0, slope, signed)
        if vm > best:
            best, t_best = vm, mid
        for i in range(m):
            st_eta[n + 1, i] = st_eta[n, i]  # the left half starts where its parent did
            st_eta[n, i] = eta[i]
        st_a[n], st_b[n], st_va[n], st_vb[n] = mid, pb, vm, fb
        st_a[n + 1], st_b[n + 1], st_va[n + 1], st_vb[n + 1] = pa, mid, fa, vm
        n += 2
    return best, t_best


def warm_up() -> None:
    """Compile (or load from numba's cache) every kernel, e.g. before forking workers."""
    c = np.zeros(1, dtype=np.complex128)
    z2 = np.zeros((1, 1), dtype=np.complex128)
    r3 = np.zeros(3)
    t = np.array([0.0, 1.0])
    a = np.zeros(2)
    i0 = np.zeros(0, dtype=np.int64)
    f1 = np.zeros(1)
    r2 = np.zeros((1, 1))
    cap = 8
    advance(0, 0.0, 1, t, a, a, 1.0, r2, r2, r2, r2, r2, r2, f1.copy(), c + 1j, np.zeros((1, 3), dtype=np.complex128),
            r2, r2, r2, r2, np.zeros((1, 3)), np.zeros(1), np.zeros((0, 1)), np.zeros((0, 1), dtype=np.complex128),
            np.zeros((0, 3)), np.zeros((0, 1)), np.zeros(0), c.copy(), np.zeros(1), np.zeros(1), i0,
            np.zeros((0, 1)), np.zeros(0), i0, i0, np.zeros(0), np.zeros(0), i0, np.zeros(0),
            np.zeros((0, 2), dtype=np.int64), np.zeros(0), np.zeros(1), np.zeros(6), 1e-9, False, np.zeros(0),
            np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int64), np.zeros(cap), np.zeros(cap), np.zeros(cap),
            np.zeros(cap), np.zeros((cap, 1), dtype=np.complex128), np.zeros(1, dtype=np.int64), np.zeros(1),
            np.zeros(1, dtype=np.complex128))
    locate_root(0.0, 1.0, 1e-9, c + 1j, c, c, c, c, r3, 0.0, r3, r3)
    take_point(np.zeros(2), 0.0, np.zeros(2), np.zeros(2), i0, i0, np.zeros(0), np.zeros(0),
               np.zeros((0, 2), dtype=np.int64), np.zeros(0))
    switch_at(0.5, c + 1j, c, c, c, c, r3, 0.0, r3, r3)
    brent_root(0.0, 1.0, -1.0, 1.0, 1e-9, c + 1j, c, c, c, c, r3, 0.0, r3, r3)
    sample(np.array([0.5]), c + 1j, c, c, c, z2, np.zeros((1, 3)), np.zeros(1), r3, r3)
    first_negative(0.0, 1.0, 1.0, 1.0, c - 1.0, c, c, c, c, r3, 0.0, f1, r3, r3, 1e-9, 0.0)
    peak_search(0.0, 1.0, c - 1.0, c, c, c, z2, np.zeros((1, 3)), f1, r3, r3, 0.0, -1.0, 1e-9, 1e-12)
