"""The exact solver's event path in compiled code (numba): :func:`march`.

:func:`march` calls :func:`.kernels.advance` (the sampling, the bounds, the event's
location and its left limit) and, at each event it stops at, does in compiled code what
:mod:`.exact.events` and :meth:`.exact.run.ExactRun.enter` do in Python: the full state
from the modes (its left limit), the friction law's phase resolution (:func:`resolve`,
the rules of docs/model.md section 11 on the isolators' data: a law code, mu and the
margin per isolator; the phases' switching rows as (isolator, kind) tables), the entry
into the new phase from its packed modal data (:func:`enter`: the modal state, the stuck
slips' offset, the outputs, the representation error) and the right limit into the
peaks; then it marches on. The candidates of the peaks' final search are kept with the
phase and the entry they belong to (the Python side turns them into segments).

Phase data live in flat buffers (one per dtype; per phase and field an offset and a
shape: no typed list, whose machinery costs half a second to load in every process),
indexed by a phase's number (:func:`phase_index`): the :data:`MODAL_FIELDS` of a
decomposed phase, and the force rows (the two rows ``stick_force``, ``normal`` of every
isolator on the phase's direct maps, which the resolution reads for phases that need no
decomposition). Where the loop needs a
phase whose data are not packed yet it returns (:data:`NEED_MODAL`, :data:`NEED_FORCE`)
with the event pending; the caller packs it (a decomposition only when the phase is
entered) and calls again, and the pending event is resolved from its saved state.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernels import advance, quantity_best, take_point

#: Return codes: those of :func:`.kernels.advance`, then the event loop's own.
DONE, EVENT, IRREGULAR, DIVERGED = 0, 1, 2, 3
NEED_MODAL, NEED_FORCE, FULL, CHATTER, INCONSISTENT = 4, 5, 6, 7, 8
#: Phase codes (:mod:`rfbi_cli.model.isolators.base`).
STICK, SLIP_POS, SLIP_NEG, FREE = 0, 1, -1, 2
#: Switching-function kinds as codes (``IsolatorType.switching_functions``).
KINDS = {"slip_end": 0, "stick_limit+": 1, "stick_limit-": 2, "uplift": 3, "landing": 4}
SLIP_END, LIMIT_POS, LIMIT_NEG, UPLIFT, LANDING = 0, 1, 2, 3, 4
#: Law codes: one phase throughout; the RFBI's Coulomb law.
LINEAR, COULOMB = 0, 1
#: Phase changes at one instant before the phases count as inconsistent (skeleton.MAX_SWITCHES).
MAX_SWITCHES = 50
#: The integer state ``si`` of :func:`march`, by index.
(S_PHASE, S_QUIET, S_EVENTS, S_STEPS, S_PENDING, S_PEND_ISO, S_PEND_KIND, S_PEND_K, S_EV_INTERVAL,
 S_EV_HERE, S_NEED, S_STOPPED, S_NLOG, S_K, S_NSTORE, S_NENT, S_CUR_E, S_PEND_ROW, S_PEND_P) = range(19)
N_SI = 19
#: The float state ``sf``: the current time, the pending event's time.
F_T, F_PEND_T = 0, 1
#: The fields of a decomposed phase (the tuple :func:`_phase` returns).
MODAL_FIELDS = ("lam", "Bm", "Cmr", "Cmi", "Du", "Ssel", "Sm", "Su", "absS", "maxS", "absB", "maxB",
                "Er", "Ei", "P1r", "P1i", "P2r", "P2i", "fgrid", "Vinv", "V", "free", "stuck", "Cx", "Cs",
                "sw_iso", "sw_kind", "CTr", "CTi")


def phase_index(key) -> int:
    """A phase (a tuple of phase codes) as a number: base 4, the code modulo 4 per isolator."""
    p = 0
    for j, c in enumerate(key):
        p += (int(c) % 4) * 4**j
    return p


def phase_key(p: int, n_iso: int) -> tuple[int, ...]:
    """The phase of number ``p`` (:func:`phase_index` inverted)."""
    out = []
    for _ in range(n_iso):
        d = p % 4
        out.append(d if d < 3 else -1)
        p //= 4
    return tuple(out)


#: How each field of :data:`MODAL_FIELDS` is stored: complex (c), float (f) or integer (i),
#: one or two dimensions.
MODAL_KINDS = ("c1", "c2", "f2", "f2", "f2", "f2", "c2", "f2", "f2", "f1", "f2", "f1", "f2", "f2", "f2", "f2",
               "f2", "f2", "f1", "c2", "c2", "i1", "i1", "f2", "f2", "i1", "i1", "f2", "f2")
#: The force rows' fields: free DOFs, Cx, Du, Cs (two rows per isolator), stuck DOFs.
FORCE_KINDS = ("i1", "f2", "f2", "f2", "i1")


@njit(cache=True, nogil=True)
def _v1(buf, lo, sh, p, i):  # pragma: no cover - compiled
    """Field ``i`` of phase ``p`` as a view of a flat buffer (one dimension)."""
    a = lo[p, i]
    return buf[a:a + sh[p, i, 0]]


@njit(cache=True, nogil=True)
def _v2(buf, lo, sh, p, i):  # pragma: no cover - compiled
    """Field ``i`` of phase ``p`` as a view of a flat buffer (two dimensions)."""
    a = lo[p, i]
    r, c = sh[p, i, 0], sh[p, i, 1]
    return buf[a:a + r * c].reshape((r, c))


@njit(cache=True, nogil=True)
def _phase(p, mf, mc, mi, lo, sh):  # pragma: no cover - compiled
    """The tuple of :data:`MODAL_FIELDS` of phase ``p`` (views of the flat buffers)."""
    return (_v1(mc, lo, sh, p, 0), _v2(mc, lo, sh, p, 1), _v2(mf, lo, sh, p, 2), _v2(mf, lo, sh, p, 3),
            _v2(mf, lo, sh, p, 4), _v2(mf, lo, sh, p, 5), _v2(mc, lo, sh, p, 6), _v2(mf, lo, sh, p, 7),
            _v2(mf, lo, sh, p, 8), _v1(mf, lo, sh, p, 9), _v2(mf, lo, sh, p, 10), _v1(mf, lo, sh, p, 11),
            _v2(mf, lo, sh, p, 12), _v2(mf, lo, sh, p, 13), _v2(mf, lo, sh, p, 14), _v2(mf, lo, sh, p, 15),
            _v2(mf, lo, sh, p, 16), _v2(mf, lo, sh, p, 17), _v1(mf, lo, sh, p, 18), _v2(mc, lo, sh, p, 19),
            _v2(mc, lo, sh, p, 20), _v1(mi, lo, sh, p, 21), _v1(mi, lo, sh, p, 22), _v2(mf, lo, sh, p, 23),
            _v2(mf, lo, sh, p, 24), _v1(mi, lo, sh, p, 25), _v1(mi, lo, sh, p, 26), _v2(mf, lo, sh, p, 27),
            _v2(mf, lo, sh, p, 28))


@njit(cache=True, nogil=True)
def _code(p, j):  # pragma: no cover - compiled
    d = (p // 4**j) % 4
    return d if d < 3 else -1


@njit(cache=True, nogil=True)
def _with(p, j, code):  # pragma: no cover - compiled
    """Phase number ``p`` with isolator ``j`` put in phase ``code``."""
    d_old = (p // 4**j) % 4
    return p + ((code % 4) - d_old) * 4**j


@njit(cache=True, nogil=True)
def _force_normal(forces, p, j, z, v, u, out):  # pragma: no cover - compiled
    """The force holding isolator ``j`` needs and its normal force in phase ``p``
    (:meth:`rfbi_cli.solve.exact.events.EventHandling.force_and_normal`) into ``out``;
    ``forces`` the flat buffers of the force rows (floats, integers, offsets, shapes)."""
    ff, fi, lo, sh = forces
    free, Cx, Du, Cs, stuck = _v1(fi, lo, sh, p, 0), _v2(ff, lo, sh, p, 1), _v2(ff, lo, sh, p, 2), \
        _v2(ff, lo, sh, p, 3), _v1(fi, lo, sh, p, 4)
    nf = free.shape[0]
    for rr in range(2):
        r = 2 * j + rr
        acc = 0.0
        for i in range(nf):
            acc += Cx[r, i] * z[free[i]]
        for i in range(nf):
            acc += Cx[r, nf + i] * v[free[i]]
        acc += Du[r, 0] * u[0] + Du[r, 1] * u[1] + Du[r, 2] * u[2]
        for i in range(stuck.shape[0]):
            acc += Cs[r, i] * z[stuck[i]]
        out[rr] = acc


@njit(cache=True, nogil=True)
def next_phase(phase, mu, F, N, vel):  # pragma: no cover - compiled
    """:func:`rfbi_cli.model.isolators.rfbi.next_phase`."""
    if mu == 0.0 or N <= 0.0:
        return FREE
    if vel != 0.0:
        return SLIP_POS if vel > 0.0 else SLIP_NEG
    if N > 0.0 and abs(F) < mu * N:
        return STICK
    return SLIP_POS if F > 0.0 else SLIP_NEG


@njit(cache=True, nogil=True)
def _marginal(mu, margin, F, N):  # pragma: no cover - compiled
    return abs(abs(F) - mu * N) <= margin * abs(mu * N) and N > 0.0


@njit(cache=True, nogil=True)
def _change(p, j, new, v, iso_dof, changes, trans):  # pragma: no cover - compiled
    """Isolator ``j`` to ``new`` (counted as ``TransitionCounter.record`` does; a sticking one
    stops); returns the new phase number."""
    old = _code(p, j)
    if new == old:
        return p
    if new == FREE:
        trans[j, 3] += 1
    elif old == STICK:
        trans[j, 0] += 1
    elif new == STICK:
        trans[j, 1] += 1
    elif old != FREE:
        trans[j, 2] += 1
    changes[j] += 1
    if new == STICK:
        v[iso_dof[j]] = 0.0
    return _with(p, j, new)


@njit(cache=True, nogil=True)
def resolve(forces, has_force, p, ev_iso, ev_kind, z, v, u, law, mu, margin, iso_dof, trans, need):  # pragma: no cover
    """The consistent phases after switching function ``ev_kind`` of isolator ``ev_iso``
    fired in phase ``p`` (:meth:`rfbi_cli.solve.exact.events.EventHandling.resolve` with
    the RFBI's ``event_phase``, ``next_phase`` and ``marginal``, and
    :meth:`rfbi_cli.solve.skeleton.Run.settle_phases`); ``v`` is changed in place, the
    transitions added to ``trans``. Returns ``(code, phase)``: ``DONE``, or
    ``NEED_FORCE`` (``need[0]`` the phase whose force rows are missing) or
    ``INCONSISTENT``."""
    n_iso = law.shape[0]
    changes = np.zeros(n_iso, dtype=np.int64)
    fn = np.empty(2)
    j = ev_iso
    cur = _code(p, j)
    vel = v[iso_dof[j]]
    if ev_kind == UPLIFT:
        new = FREE
    else:
        if ev_kind == SLIP_END:
            trial = _with(p, j, STICK)
        elif ev_kind == LANDING:
            trial = _with(p, j, STICK) if vel == 0.0 else p
        else:
            trial = p
        if not has_force[trial]:
            need[0] = trial
            return NEED_FORCE, p
        _force_normal(forces, trial, j, z, v, u, fn)
        F, N = fn[0], fn[1]
        if ev_kind == SLIP_END:
            new = next_phase(cur, mu[j], F, N, 0.0)
            vel = 0.0
        elif ev_kind == LANDING:
            new = next_phase(cur, mu[j], F, max(N, 2.2250738585072014e-308), vel)
        else:  # a stick limit: a slip in the direction of the force, free under uplift
            new = FREE if N <= 0.0 else (SLIP_POS if F > 0.0 else SLIP_NEG)
    v[iso_dof[j]] = vel
    p = _change(p, j, new, v, iso_dof, changes, trans)
    for _ in range(MAX_SWITCHES):
        chosen = -1
        for j in range(n_iso):
            cur = _code(p, j)
            new = cur
            if law[j] == COULOMB:
                vel = 0.0 if cur == STICK else v[iso_dof[j]]
                trial = _with(p, j, STICK) if vel == 0.0 else p
                if not has_force[trial]:
                    need[0] = trial
                    return NEED_FORCE, p
                _force_normal(forces, trial, j, z, v, u, fn)
                new = next_phase(cur, mu[j], fn[0], fn[1], vel)
                if new != cur and changes[j] > 0 and _marginal(mu[j], margin[j], fn[0], fn[1]):
                    new = cur  # a marginal case already decided at this instant
            if new != cur and changes[j] >= 2:
                new = cur  # no consistent choice (near N = 0, say): keep the last one
            if new != cur:
                chosen = j
                break
        if chosen < 0:
            return DONE, p
        p = _change(p, chosen, new, v, iso_dof, changes, trans)
    return INCONSISTENT, p


@njit(cache=True, nogil=True)
def enter(ph, z, v, u, off, y_entry, floor_safety):  # pragma: no cover - compiled
    """Entry into a decomposed phase (its tuple ``ph``) from the full state ``z``, ``v``
    (:meth:`rfbi_cli.solve.exact.run.ExactRun.enter`): returns the reduced modal state and
    the representation error per switching function; ``off`` and ``y_entry`` (the outputs
    from the direct maps) are filled."""
    Bm, Cmr, Cmi, Du, Ssel = ph[1], ph[2], ph[3], ph[4], ph[5]
    Vinv, free, stuck, Cx, Cs = ph[19], ph[21], ph[22], ph[23], ph[24]
    nf = free.shape[0]
    mr = Vinv.shape[0]
    n_out = off.shape[0]
    x = np.empty(2 * nf)
    for i in range(nf):
        x[i] = z[free[i]]
        x[nf + i] = v[free[i]]
    eta = np.empty(mr, dtype=np.complex128)
    for i in range(mr):
        acc = 0j
        for c in range(2 * nf):
            acc += Vinv[i, c] * x[c]
        eta[i] = acc
    for o in range(n_out):
        acc = 0.0
        for s in range(stuck.shape[0]):
            acc += Cs[o, s] * z[stuck[s]]
        off[o] = acc
    for o in range(n_out):
        acc = 0.0
        for c in range(2 * nf):
            acc += Cx[o, c] * x[c]
        y_entry[o] = acc + (Du[o, 0] * u[0] + Du[o, 1] * u[1] + Du[o, 2] * u[2]) + off[o]
    n_sw = Ssel.shape[0]
    floor = np.zeros(n_sw)
    for r in range(n_sw):
        acc = 0.0
        for o in range(n_out):
            s = Ssel[r, o]
            if s == 0.0:
                continue
            ym = 0.0
            for i in range(mr):
                ym += Cmr[o, i] * eta[i].real - Cmi[o, i] * eta[i].imag
            ym += Du[o, 0] * u[0] + Du[o, 1] * u[1] + Du[o, 2] * u[2] + off[o]
            acc += s * (ym - y_entry[o])
        floor[r] = floor_safety * abs(acc)
    return eta, floor


@njit(cache=True, nogil=True)
def march(k1, t, ax, ay, h, mf, mc, mi, mlo, msh, has_modal, ff, fi, flo, fsh, has_force, law, mu, margin, iso_dof,
          floor_safety,
          si, sf, eta_buf, floor_buf, z, v, off, last_y, y_entry, pend_z, pend_v, pend_u,
          peak, ptime, qrows, jx, jy, jpeak, jtime, normal_idx, min_normal, lim_idx, lim_val, xtol_rel,
          sc_q, sc_k, sc_ts, sc_lo, sc_hi, sc_u, sc_eta, sc_n,
          st_q, st_k, st_ts, st_lo, st_hi, st_u, st_eta, st_p, st_e, ent_off, ent_p, trans, log):  # pragma: no cover
    """The exact run from interval ``si[S_K]`` at time ``sf[F_T]`` up to ``t[k1]``, events and
    all, in compiled code; returns a code (:data:`DONE` at ``t[k1]``; the others return
    for the caller to act and, for :data:`NEED_MODAL`, :data:`NEED_FORCE` and :data:`FULL`,
    to call again). The run's state is in the arrays (the current phase ``si[S_PHASE]``, its
    reduced modal state ``eta_buf``, ``floor_buf``, the full coordinates ``z`` at its entry,
    the outputs' offset ``off``, the last outputs ``last_y``); the candidates are stored
    (``st_*``, with their phase and entry, the entries' offsets in ``ent_off``)."""
    n_out = off.shape[0]
    cap_sc = sc_u.shape[0]
    forces = (ff, fi, flo, fsh)
    p = si[S_PHASE]
    ph = _phase(p, mf, mc, mi, mlo, msh)
    mr = ph[0].shape[0]
    eta = eta_buf[:mr].copy()
    floor = floor_buf[:ph[5].shape[0]].copy()
    stop = np.zeros(6)
    ev_y = np.empty(n_out)
    need = np.zeros(1, dtype=np.int64)
    ue = np.empty(3)
    while True:
        if si[S_PENDING]:
            p_old = si[S_PEND_P]
            vw = pend_v.copy()
            tdelta = np.zeros_like(trans)
            rc, p_new = resolve(forces, has_force, p_old, si[S_PEND_ISO], si[S_PEND_KIND], pend_z, vw, pend_u,
                                law, mu, margin, iso_dof, tdelta, need)
            if rc == DONE and not has_modal[p_new]:
                need[0] = p_new
                rc = NEED_MODAL
            if rc != DONE:
                si[S_NEED] = need[0]
                _save(eta, eta_buf, floor, floor_buf)
                return rc
            trans += tdelta
            for i in range(z.shape[0]):
                z[i] = pend_z[i]
                v[i] = vw[i]
            si[S_QUIET] = 1 if p_new == p_old else 0
            si[S_EVENTS] += 1
            p = p_new
            ph = _phase(p, mf, mc, mi, mlo, msh)
            mr = ph[0].shape[0]
            eta, floor = enter(ph, z, v, pend_u, off, y_entry, floor_safety)
            si[S_PHASE] = p
            t_e = sf[F_PEND_T]
            sf[F_T] = t_e
            for o in range(n_out):
                last_y[o] = y_entry[o]
            if not si[S_STOPPED]:  # the right limit into the peaks
                if not take_point(y_entry, t_e, peak, ptime, jx, jy, jpeak, jtime, lim_idx, lim_val):
                    si[S_STOPPED] = 1
            e = si[S_NENT]
            for o in range(n_out):
                ent_off[e, o] = off[o]
            ent_p[e] = p
            si[S_CUR_E] = e
            si[S_NENT] = e + 1
            nl = si[S_NLOG]
            if nl < log.shape[0]:
                log[nl, 0], log[nl, 1], log[nl, 2], log[nl, 3] = t_e, si[S_PEND_ROW], p_old, p
                si[S_NLOG] = nl + 1
            si[S_PENDING] = 0
            kr = si[S_PEND_K]
            if kr == si[S_EV_INTERVAL]:
                si[S_EV_HERE] += 1
            else:
                si[S_EV_HERE] = 1
                si[S_EV_INTERVAL] = kr
            if t[kr] + h - sf[F_T] <= 1e-12 * h:
                sf[F_T] = t[kr + 1]
            if si[S_EV_HERE] > 10 * MAX_SWITCHES:
                _save(eta, eta_buf, floor, floor_buf)
                return CHATTER
            if sf[F_T] >= t[kr + 1]:
                sf[F_T] = t[kr + 1]
                kr += 1
            si[S_K] = kr
        k = si[S_K]
        if k >= k1:
            _save(eta, eta_buf, floor, floor_buf)
            return DONE
        if si[S_NSTORE] + cap_sc > st_u.shape[0] or si[S_NENT] + 1 >= ent_off.shape[0]:
            _save(eta, eta_buf, floor, floor_buf)
            return FULL
        if abs((t[k + 1] - t[k]) - h) > 1e-9 * h:
            _save(eta, eta_buf, floor, floor_buf)
            return IRREGULAR
        lam, Bm, Cmr, Cmi, Du, Ssel, Sm, Su = ph[0], ph[1], ph[2], ph[3], ph[4], ph[5], ph[6], ph[7]
        absS, maxS, absB, maxB, fgrid = ph[8], ph[9], ph[10], ph[11], ph[18]
        t0 = sf[F_T]
        sc_n[0] = 0
        ev_eta = np.empty(mr, dtype=np.complex128)
        code, kr = advance(k, t0, k1, t, ax, ay, h, ph[12], ph[13], ph[14], ph[15], ph[16], ph[17], fgrid, lam, Bm,
                           Cmr, Cmi, ph[27], ph[28], Du, off, Ssel, Sm, Su, absS, maxS, eta, peak, ptime, qrows, absB, maxB, jx, jy,
                           jpeak, jtime, normal_idx, min_normal, lim_idx, lim_val, last_y, stop, xtol_rel,
                           si[S_QUIET] != 0, floor, sc_q, sc_k, sc_ts, sc_lo, sc_hi, sc_u, sc_eta[:, :mr], sc_n, ev_y,
                           ev_eta)
        si[S_QUIET] = 0
        si[S_STEPS] += kr - k
        if code == EVENT or code == DIVERGED:
            sf[F_T] = stop[0]
        elif kr > k:
            sf[F_T] = t[kr]
        # the candidates into the store, with their phase and entry; a bracket past the event cut there
        nc = sc_n[0]
        ns = si[S_NSTORE]
        for c in range(nc):
            hi = sc_hi[c]
            if code == EVENT and sc_k[c] == kr and sc_ts[c] == stop[0]:
                hi = min(hi, stop[5])
            q = sc_q[c]
            best = quantity_best(q, qrows, jpeak.shape[0], peak, jpeak, min_normal)
            if sc_u[c] <= best:
                continue
            st_q[ns], st_k[ns], st_ts[ns], st_lo[ns], st_hi[ns], st_u[ns] = q, sc_k[c], sc_ts[c], sc_lo[c], hi, sc_u[c]
            for i in range(mr):
                st_eta[ns, i] = sc_eta[c, i]
            st_p[ns] = p
            st_e[ns] = si[S_CUR_E]
            ns += 1
        si[S_NSTORE] = ns
        si[S_K] = kr
        if code == DONE:
            continue
        if code != EVENT:  # DIVERGED, IRREGULAR
            _save(eta, eta_buf, floor, floor_buf)
            return code
        # the event: its left limit into the peaks, the full state there; resolved at the loop's top
        si[S_STEPS] += 1
        t_s, tau_e = stop[0], stop[5]
        sx, sy = (ax[kr + 1] - ax[kr]) / h, (ay[kr + 1] - ay[kr]) / h
        ue[0] = (ax[kr] + sx * (t_s - t[kr])) + sx * tau_e
        ue[1] = (ay[kr] + sy * (t_s - t[kr])) + sy * tau_e
        ue[2] = 1.0
        t_e = t_s + tau_e
        if not si[S_STOPPED]:
            if not take_point(ev_y, t_e, peak, ptime, jx, jy, jpeak, jtime, lim_idx, lim_val):
                si[S_STOPPED] = 1
        for q in range(normal_idx.shape[0]):
            if ev_y[normal_idx[q]] < min_normal[q]:
                min_normal[q] = ev_y[normal_idx[q]]
        V, free = ph[20], ph[21]
        nf = free.shape[0]
        for i in range(z.shape[0]):
            pend_z[i] = z[i]
            pend_v[i] = 0.0
        for c in range(2 * nf):
            acc = 0.0
            for i in range(mr):
                acc += V[c, i].real * ev_eta[i].real - V[c, i].imag * ev_eta[i].imag
            if c < nf:
                pend_z[free[c]] = acc
            else:
                pend_v[free[c - nf]] = acc
        for c in range(3):
            pend_u[c] = ue[c]
        row = int(stop[2])
        si[S_PEND_ISO] = ph[25][row]
        si[S_PEND_KIND] = ph[26][row]
        si[S_PEND_ROW] = row
        si[S_PEND_P] = p
        si[S_PEND_K] = kr
        sf[F_PEND_T] = t_e
        si[S_PENDING] = 1


@njit(cache=True, nogil=True)
def _save(eta, eta_buf, floor, floor_buf):  # pragma: no cover - compiled
    for i in range(eta.shape[0]):
        eta_buf[i] = eta[i]
    for i in range(floor.shape[0]):
        floor_buf[i] = floor[i]


def _compiled_here() -> list:
    """This module's numba dispatchers that keep a cache (:func:`march` and every kernel it
    compiles into itself)."""
    return [f for f in globals().values()
            if getattr(f, "_cache", None) is not None and getattr(getattr(f, "py_func", None), "__module__", None) == __name__]


def _flush_if_kernels_changed() -> None:
    """numba's cache of this module's kernels is keyed by this file's stamp alone, yet
    :func:`march` compiles :func:`.kernels.advance` and :func:`.kernels.take_point` into
    itself: after an edit of kernels.py (a merge, an upgrade) a cached march would run the
    old sampling. So the digest of kernels.py is kept beside the cache, and when it changes
    every cached kernel of this module is dropped (not march alone: a kernel march calls
    keeps its own compiled code in the cache too)."""
    import hashlib
    import os

    from . import kernels

    try:
        with open(kernels.__file__, "rb") as f:
            digest = hashlib.sha1(f.read()).hexdigest()
        stamp = os.path.join(march._cache.cache_path, "event_kernels.kernels-digest")
        try:
            with open(stamp) as f:
                if f.read() == digest:
                    return
        except OSError:
            pass
        for dispatcher in _compiled_here():
            dispatcher._cache.flush()
        with open(stamp, "w") as f:
            f.write(digest)
    except (OSError, AttributeError):
        pass  # no writable cache: nothing is kept to go stale


_flush_if_kernels_changed()


def warm_up() -> None:
    """Compile (or load from numba's cache) :func:`march`, e.g. before forking workers
    (:func:`rfbi_cli.study.worker.prepare_worker`, after :func:`.kernels.warm_up`)."""
    i0, f0, c0 = np.zeros(0, np.int64), np.zeros(0), np.zeros(0, complex)
    si = np.zeros(N_SI, np.int64)
    si[S_K] = 1  # k >= k1: returns at once
    lo, sh = np.zeros((1, len(MODAL_KINDS)), np.int64), np.zeros((1, len(MODAL_KINDS), 2), np.int64)
    flo, fsh = np.zeros((1, len(FORCE_KINDS)), np.int64), np.zeros((1, len(FORCE_KINDS), 2), np.int64)
    c2 = np.zeros((1, 1), complex)
    march(1, np.zeros(2), np.zeros(2), np.zeros(2), 1.0, f0, c0, i0, lo, sh, np.zeros(1, np.uint8), f0, i0, flo, fsh,
          np.zeros(1, np.uint8), i0, f0, f0, i0, 4.0, si, np.zeros(2), np.zeros(1, complex), f0.copy(), f0.copy(),
          f0.copy(), f0.copy(), f0.copy(), f0.copy(), f0.copy(), f0.copy(), np.zeros(3), f0.copy(), f0.copy(), i0, i0,
          i0, f0.copy(), f0.copy(), i0, f0.copy(), np.zeros((0, 2), np.int64), f0, 1e-9,
          i0.copy(), i0.copy(), f0.copy(), f0.copy(), f0.copy(), f0.copy(), c2, np.zeros(1, np.int64),
          i0.copy(), i0.copy(), f0.copy(), f0.copy(), f0.copy(), f0.copy(), c2.copy(), i0.copy(), i0.copy(),
          np.zeros((1, 0)), np.zeros(1, np.int64), np.zeros((0, 4), np.int64), np.zeros((0, 4)))
