"""The pure-friction slider exactly, without any spring (docs/model.md, "Pure friction without a spring").

A rigid block on Coulomb friction under a ground input that is linear between its samples
(as the integrators see it) has a closed form: while it slides, ``s'' = -x_g'' - sgn mu (g +
y_g'')`` is linear in time on each input interval, so s' is a quadratic and s a cubic; a slide
ends at a root of the quadratic, a stick at a root of a linear function. The reference below
is written from that alone (independent of the package) and is exact to round-off, so the
exact method is held to 1e-9 of the peak slip (the spring of period 1e5 s it used to carry
moved the slip by up to ``omega_c^2 max|s| T^2 / 2``: measurable at that tolerance on a 40 s
record, and it is gone).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.simulate import run_case
from rfbi_cli.config import load_config
from rfbi_cli.model.system import CONFIGURATIONS, assemble
from rfbi_cli.units import G

BLOCK = ["machine.type=rigid", "building.storeys=0"]
HARMONIC_X = "excitation.horizontal={harmonic: {amplitude: 3.0, frequency: 1.5}}"
HARMONIC_Y = "excitation.vertical={harmonic: {amplitude: 1.5, frequency: 4.0}}"
ISOLATED = [c for c in CONFIGURATIONS if c != "fixed"]


def both(kind: str, extra: list[str]) -> list[str]:
    out = []
    for site in ("machine", "building"):
        out += [f"isolators.{site}.type={kind}"] + [f"isolators.{site}.{e}" for e in extra]
    return out


def first_root(c: float, b: float, a: float, length: float, sign: float) -> float | None:
    """The first r in (0, length] where ``sign (c + b r + a r^2)`` turns negative (None: none)."""
    if a == 0.0:
        roots = [-c / b] if b != 0.0 else []
    else:
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            return None
        q = -0.5 * (b + np.copysign(np.sqrt(disc), b))
        roots = sorted(r for r in ((q / a) if q != 0 else np.inf, (c / q) if q != 0 else np.inf))
    for r in roots:
        if 0.0 < r <= length and sign * (b + 2.0 * a * r) < 0.0:
            for _ in range(2):  # a Newton step or two: the root to round-off
                d = b + 2.0 * a * r
                r = r - (c + b * r + a * r * r) / d if d != 0.0 else r
            return min(max(r, 0.0), length)
    return None


def block_closed_form(t, ax, ay, mu):
    """A rigid block on pure friction, ``s'' = -x_g'' - F / m``, the input linear between the
    samples ``t`` (``ax``, ``ay``), ``n = g + y_g''``. Stick while ``|x_g''| < mu n``; slide with
    ``F = sgn mu m n``, started in the direction of ``-x_g''``, until s' = 0, then stick or
    reverse; lifted off (free, F = 0) from n = 0 until n > 0 again, then sliding the way it
    moves. Returns the peak |s| (at a slide's ends, at a root of s' while free, or at the
    record's end: s is monotone in a slide), the final s, the number of phase changes, the
    event times, the free spans and the largest |s| at a turn while free."""
    s = v = 0.0
    phase = 0
    peak, switches, times, free = 0.0, 0, [], []
    turns = [0.0]  # |s| at the roots of s' while free

    def move(r, q0, q1):
        return s + v * r + q0 * r**2 / 2 + q1 * r**3 / 6, v + q0 * r + q1 * r**2 / 2

    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        da, dy = (ax[k + 1] - ax[k]) / h, (ay[k + 1] - ay[k]) / h
        r0 = 0.0
        while True:
            a0, n0 = ax[k] + da * r0, G + ay[k] + dy * r0
            rest = h - r0
            watch = [] if phase == 2 else [(n0, dy, 2)]  # uplift: n reaching zero
            if phase == 0:  # stuck: mu n - a and mu n + a (linear) reaching zero
                watch += [(mu * n0 - a0, mu * dy - da, -1), (mu * n0 + a0, mu * dy + da, 1)]
            if phase == 2:  # landing: -n reaching zero
                watch = [(-n0, -dy, 1)]
            hits = []
            for f0, f1, new in watch:
                if f0 < 0.0:
                    hits.append((0.0, new))
                elif f1 < 0.0 and -f0 / f1 <= rest:
                    hits.append((-f0 / f1, new))
            r_lin = min(hits) if hits else (np.inf, None)
            q0, q1 = -a0, -da  # s'' = q0 + q1 r (free); minus friction while sliding
            if phase in (1, -1):
                q0, q1 = q0 - phase * mu * n0, q1 - phase * mu * dy
                r = first_root(v, q0, 0.5 * q1, min(rest, r_lin[0]), phase)
                if r is not None and r < r_lin[0]:  # the slide ends: s' = 0
                    s, v = move(r, q0, q1)
                    v = 0.0
                    r0 += r
                    peak = max(peak, abs(s))
                    a_e, n_e = ax[k] + da * r0, G + ay[k] + dy * r0
                    phase = 0 if abs(a_e) < mu * n_e else (1 if -a_e > 0 else -1)
                    switches += 1
                    times.append(t[k] + r0)
                    continue
            r, new = r_lin if r_lin[1] is not None else (rest, None)
            if phase == 2:  # free: s turns where s' (a quadratic) is zero
                for x in np.roots([q1 / 2, q0, v]) if q1 != 0 else ([-v / q0] if q0 != 0 else []):
                    if np.isreal(x) and 0 < x.real < r:
                        turns.append(abs(move(x.real, q0, q1)[0]))
            if new is None:  # to the interval's end
                if phase != 0:
                    s, v = move(rest, q0, q1)
                break
            if phase != 0:
                s, v = move(r, q0, q1)
            r0 += r
            peak = max(peak, abs(s))
            if phase == 2:  # landing: sliding the way it moves
                free[-1] = (free[-1][0], t[k] + r0)
                new = 1 if v > 0 else -1
            elif new == 2:
                free.append((t[k] + r0, np.inf))
            phase = new
            switches += 1
            times.append(t[k] + r0)
    return {"peak": max(peak, abs(s), max(turns)), "final": s, "switches": switches, "times": np.array(times), "free": free,
            "turn": max(turns)}


def block(sets, **kw):
    cfg = load_config(sets=BLOCK + sets)
    case = run_case(cfg, ["rotor-rfbi-structure"], **kw)[0]
    assert case.row["status"] == "ok", case.row
    exc = make_excitation(cfg)
    return case, exc


def test_the_closed_form_reference_is_right_on_a_constant_pulse():
    """The reference itself, on a case solved by hand: a constant 3 m/s^2 for 1 s then rest,
    mu = 0.1: slide at -3 - (-0.981)... s'' = -3 + mu g while the input acts (the block lags),
    then s'' = +mu g until it stops."""
    t = np.array([0.0, 1.0, 1.0 + 1e-12, 10.0])
    ax = np.array([3.0, 3.0, 0.0, 0.0])
    ref = block_closed_form(t, ax, np.zeros(4), 0.1)
    a1, a2 = -3.0 + 0.1 * G, 0.1 * G
    v1, s1 = a1, a1 / 2
    t_stop = -v1 / a2
    assert ref["final"] == pytest.approx(s1 + v1 * t_stop + a2 * t_stop**2 / 2, rel=1e-9)
    assert ref["switches"] == 2


@pytest.mark.parametrize("vertical", [True, False])
def test_a_block_on_pure_friction_matches_the_closed_form_to_round_off(vertical):
    """No spring at all: peak slip, residual offset, event count and times, to 1e-9 (the
    former centring spring's version was held to 1e-5)."""
    sets = both("pure_friction", ["mu=0.15"]) + [HARMONIC_X, HARMONIC_Y if vertical else "excitation.vertical=null",
                                                 "excitation.duration=4.0"]
    case, exc = block(sets)
    ref = block_closed_form(exc.t, exc.ax, exc.ay, 0.15)
    iso = case.system.parts.isolators["machine"]
    assert iso.stiffness == 0.0 and iso.damping == 0.0
    assert case.row["transitions_machine"] >= 6 and case.row["transitions_machine"] == ref["switches"]
    assert case.row["peak_slip_machine_m"] == pytest.approx(ref["peak"], rel=1e-9)
    assert case.row["residual_slip_machine_m"] == pytest.approx(ref["final"], abs=1e-9 * ref["peak"])
    assert abs(case.row["residual_slip_machine_m"]) > 1e-3  # a pure slider keeps an offset


def test_the_former_centring_spring_was_measurable_and_is_gone():
    """40 s of a slow input that keeps the block sliding over metres (mu = 0.02): the former law
    (the RFBI with k_c of period 1e5 s, no damper: exactly the spring the slider used to
    carry) is off the closed form by more than 1e-7 of the peak slip (within its bound
    omega_c^2 max|s| T^2 / 2, 3e-6 of it); the slider now agrees to 1e-9."""
    common = ["excitation.horizontal={harmonic: {amplitude: 3.0, frequency: 0.2, dt: 0.005}}", "excitation.vertical=null",
              "excitation.duration=40.0"]
    case, exc = block(both("pure_friction", ["mu=0.02"]) + common)
    old, _ = block(both("rfbi", ["mu=0.02", "period=1e5", "damping=0"]) + common)
    ref = block_closed_form(exc.t, exc.ax, exc.ay, 0.02)
    assert ref["peak"] > 1.0  # metres of slip, for most of the record
    bound = 0.5 * (2 * np.pi / 1e5) ** 2 * ref["peak"] * 40.0**2
    for col, key in (("peak_slip_machine_m", "peak"), ("residual_slip_machine_m", "final")):
        assert abs(case.row[col] - ref[key]) <= 1e-9 * ref["peak"], col
        assert 1e-7 * ref["peak"] < abs(old.row[col] - ref[key]) <= bound, (col, old.row[col] - ref[key], bound)


def test_the_peak_slip_needs_no_sub_grid():
    """s is monotone in a slide (its velocity keeps its sign until the slide ends), so the
    samples and the event instants hold its peak: one sub-grid point per input interval
    gives the peak of the closed form as 100 points do, on a coarse input (10 ms steps)."""
    sets = both("pure_friction", ["mu=0.1"]) + ["excitation.horizontal={harmonic: {amplitude: 3.0, frequency: 1.5, dt: 0.01}}",
                                                 "excitation.vertical={harmonic: {amplitude: 1.5, frequency: 4.0, dt: 0.01}}",
                                                 "excitation.duration=4.0"]
    coarse, exc = block(sets + ["solver.check_points=1"])
    fine, _ = block(sets + ["solver.check_points=100"])
    ref = block_closed_form(exc.t, exc.ax, exc.ay, 0.1)
    for case in (coarse, fine):
        assert case.row["peak_slip_machine_m"] == pytest.approx(ref["peak"], rel=1e-9)
    # and the peak lies strictly inside an input interval (where no sample is): an event's instant
    t_peak = coarse.result.peaks["slip_machine"][1]
    assert np.min(np.abs(exc.t - t_peak)) > 1e-4
    assert np.min(np.abs(ref["times"] - t_peak)) < 1e-9


def test_a_lifted_off_slider_s_peak_between_samples_is_found():
    """Vertical input beyond g lifts the block off: free, no friction, its slip is not
    monotone (its velocity turns with no event). With one sub-grid point per 10 ms interval the
    bound of the integral (the chord plus delta max|s'| / 2) and its search find the extremum
    of the closed form inside an interval."""
    sets = both("pure_friction", ["mu=0.3"]) + [
        "excitation.horizontal={harmonic: {amplitude: 4.0, frequency: 1.2, phase: 5.0, dt: 0.01}}",
        "excitation.vertical={harmonic: {amplitude: 12.0, frequency: 0.5, dt: 0.01}}", "excitation.duration=2.0",
        "solver.check_points=1"]
    case, exc = block(sets)
    ref = block_closed_form(exc.t, exc.ax, exc.ay, 0.3)
    assert ref["turn"] == ref["peak"] > 0.1  # the reference's peak: a turn while free
    t_peak = case.result.peaks["slip_machine"][1]
    assert any(a < t_peak < b for a, b in ref["free"]), (t_peak, ref["free"])  # the peak is a free one
    assert np.min(np.abs(exc.t - t_peak)) > 1e-4 and np.min(np.abs(ref["times"] - t_peak)) > 1e-4  # no sample there
    assert case.row["peak_slip_machine_m"] == pytest.approx(ref["peak"], rel=1e-8)
    assert case.row["residual_slip_machine_m"] == pytest.approx(ref["final"], abs=1e-8 * ref["peak"])


def test_the_slip_is_the_integral_of_its_velocity_and_monotone_in_a_slide():
    """On the coupled model (rotor, 3 storeys, both isolators pure friction): within every
    sliding phase of the history the slip moves in the direction of its velocity, and the
    slip at each sample is the trapezoid integral of the velocity from the slide's start
    (to the rule's error); the reported peak is the history's largest |s| (samples, events)."""
    cfg = load_config(sets=both("pure_friction", ["mu=0.05"]) + ["excitation.duration=3", "solver.substeps=40"])
    case = run_case(cfg, ["rotor-rfbi-structure-rfbi"], history=True)[0]
    assert case.row["status"] == "ok"
    h = case.result.history
    t = h["time"]
    for site in ("machine", "building"):
        s, v, ph = h[f"slip_{site}"], h[f"slip_{site}_vel"], h[f"phase_{site}"]
        slid = 0
        for sign in (1, -1):
            runs = np.flatnonzero(np.diff(np.concatenate([[0], (ph == sign).astype(int), [0]])))
            for a, b in zip(runs[::2], runs[1::2]):
                if b - a < 3:
                    continue
                slid += 1
                assert np.all(sign * np.diff(s[a:b]) >= -1e-15), (site, t[a])
                integral = s[a] + np.concatenate([[0], np.cumsum(np.diff(t[a:b]) * (v[a + 1:b] + v[a:b - 1]) / 2)])
                assert np.abs(integral - s[a:b]).max() <= 1e-4 * np.abs(s).max() + 1e-12, (site, t[a])
        assert slid >= 2, site
        assert case.row[f"peak_slip_{site}_m"] == pytest.approx(np.abs(s).max(), rel=1e-12)


def test_a_friction_pendulum_of_infinite_radius_is_pure_friction_exactly():
    """R = infinity (no restoring force): the same law, the same numbers, on the full model."""
    cfg = load_config(sets=["excitation.duration=5"] + both("friction_pendulum", ["mu=0.05"]))
    parts = build_parts(cfg)
    flat = {site: dataclasses.replace(iso, radius=np.inf, stiffness=0.0) for site, iso in parts.isolators.items()}
    fps = run_case(cfg, ISOLATED, parts=dataclasses.replace(parts, isolators=flat))
    pf = run_case(load_config(sets=["excitation.duration=5"] + both("pure_friction", ["mu=0.05"])), ISOLATED)
    for x, y in zip(fps, pf):
        for site in ("machine", "building"):
            assert x.row[f"transitions_{site}"] == y.row[f"transitions_{site}"]
        assert x.row["transitions_machine"] + x.row["transitions_building"] > 0
        for col in ("peak_disk_acc_m_s2", "peak_slip_machine_m", "peak_slip_building_m", "residual_slip_building_m"):
            assert x.row[col] == y.row[col], (x.configuration, col)


def test_the_lead_rubber_bearing_without_post_yield_spring_or_damper_is_exact():
    """alpha = 0, c = 0: while yielding, the slip is integrated as the slider's is; a rigid
    block against the closed form of an elastic-perfectly-plastic spring (written here:
    elastic s'' = -x_g'' - k0 (s - w) / m; yielding s'' = -x_g'' - sgn Q / m)."""
    sets = both("lead_rubber", ["period=1.0", "damping=0", "post_yield_ratio=0", "yield_ratio=0.1"]) + [
        HARMONIC_X, "excitation.vertical=null", "excitation.duration=4.0"]
    case, exc = block(sets)
    iso = case.system.parts.isolators["machine"]
    m = iso.carried_mass
    k0, Q = iso.stiffness, iso.yield_force
    from scipy.integrate import solve_ivp

    # the reference: solve_ivp on the elastic phases (tight), the yielding ones in closed form
    ax = lambda tt: np.interp(tt, exc.t, exc.ax)  # noqa: E731
    state = {"t": 0.0, "s": 0.0, "v": 0.0, "w": 0.0, "ph": 0}
    peak, switches, T = 0.0, 0, 4.0
    while state["t"] < T - 1e-12:
        t0, s0, v0, w0, ph = state["t"], state["s"], state["v"], state["w"], state["ph"]
        if ph == 0:
            def rhs(tt, y):
                return [y[1], -ax(tt) - k0 * (y[0] - w0) / m]
            evs = [lambda tt, y: Q - k0 * (y[0] - w0), lambda tt, y: Q + k0 * (y[0] - w0)]
        else:
            def rhs(tt, y):
                return [y[1], -ax(tt) - ph * Q / m]
            evs = [lambda tt, y: ph * y[1]]
        for e in evs:
            e.terminal, e.direction = True, -1
        sol = solve_ivp(rhs, (t0, T), [s0, v0], events=evs, rtol=1e-12, atol=1e-14, max_step=1e-3, dense_output=True)
        tt = np.linspace(t0, sol.t[-1], max(2, int((sol.t[-1] - t0) / 1e-5)))
        peak = max(peak, np.abs(sol.sol(tt)[0]).max())
        if sol.status != 1:
            final = sol.y[0][-1]
            break
        which = [i for i, te in enumerate(sol.t_events) if len(te)][0]
        te, (se, ve) = sol.t_events[which][0], sol.y_events[which][0]
        switches += 1
        if ph == 0:
            state.update(t=te, s=se, v=ve, ph=1 if which == 0 else -1)
        else:
            state.update(t=te, s=se, v=ve, w=se - ph * Q / k0, ph=0)
    assert case.row["transitions_machine"] == switches >= 4
    assert case.row["peak_slip_machine_m"] == pytest.approx(peak, rel=1e-7)
    assert case.row["residual_slip_machine_m"] == pytest.approx(final, abs=1e-7 * peak)


@pytest.mark.parametrize("configuration", ISOLATED)
def test_the_energy_balance_with_pure_friction_holds_as_the_rfbi_does(configuration):
    """The coupled model (rotor, building) with both isolators pure friction, vertical input:
    input = kinetic + strain + damping + friction (+ circulatory) to 1e-6 of the input, the
    bound the RFBI's runs are held to (tests/model/test_modal_energy.py); no strain in a slider."""
    from rfbi_cli.case.simulate import coupled_system, solver_options
    from rfbi_cli.solve.exact import Exact
    from rfbi_cli.units import rpm_to_rad_s

    cfg = load_config(sets=both("pure_friction", ["mu=0.05"]) + ["excitation.duration=4"])
    system = coupled_system(build_parts(cfg), configuration, rpm_to_rad_s(cfg.machine.speed_rpm), cfg.solver.rotor_modes)
    opts = dataclasses.replace(solver_options(cfg), energy=True)
    res = Exact(opts).solve(system, make_excitation(cfg))
    e = res.energy
    assert res.status == "ok" and e["friction"] > 0.1 * e["input"] > 0
    assert abs(e["residual"]) <= 1e-6 * abs(e["input"]), e


def test_no_phase_of_a_sliding_pure_friction_run_is_defective():
    """Every phase met: the integrated DOFs are those of the sliders sliding, no force and no
    switching function depends on them (the method checks; here the phases are read back)."""
    cfg = load_config(sets=both("pure_friction", ["mu=0.05"]) + ["excitation.duration=2"])
    system = assemble(build_parts(cfg), "rotor-rfbi-structure-rfbi", 92.0)
    assert system.integrates
    for key in [(0, 0), (1, 0), (0, -1), (1, -1), (2, 2)]:
        ph = system.phase(key)
        sliding = [j for j, p in zip(system.isolator_dofs, key) if p != 0]
        assert ph.integrated.tolist() == sorted(sliding), key
        A, B, Cx, Du, Cs, Ci = ph.first_order(system)
        lam = np.linalg.eigvals(A)
        assert np.sum(np.abs(lam) < 1e-9) == len(sliding), key  # one simple zero per slider
        if sliding:
            slip = [system.outputs[i].name for i in np.flatnonzero(np.abs(Ci).sum(axis=1))]
            assert sorted(slip) == sorted(f"slip_{iso.name}" for j, iso in zip(system.isolator_dofs, system.isolators)
                                          if j in sliding), (key, slip)
    rfbi = assemble(build_parts(load_config()), "rotor-rfbi-structure-rfbi", 92.0)
    assert not rfbi.integrates and len(rfbi.phase((1, 1)).integrated) == 0


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")  # quad at its round-off on the fast modes
def test_the_integral_phi_functions_are_the_integrals_of_the_modal_form():
    """phi1, phi2, phi3 against quadrature (scipy's quad, to 1e-13, of Cauchy's repeated
    integral of e^{lambda t}), on both sides of the series' limit and for the zero
    eigenvalue; the largest relative error over them 1e-11."""
    from scipy.integrate import quad

    from rfbi_cli.solve.exact.modal import INTEGRAL_SERIES_LIMIT, phi_integrals

    tau, worst = 0.02, 0.0
    for r in (0.0, 1e-9, 1e-3, 0.5 * INTEGRAL_SERIES_LIMIT, 0.999 * INTEGRAL_SERIES_LIMIT,
              1.001 * INTEGRAL_SERIES_LIMIT, 0.3, 2.0, 20.0):
        for angle in (0.0, 0.7, 1.6, np.pi):
            lam = complex(r * np.cos(angle), r * np.sin(angle)) / tau
            got = phi_integrals(np.array([lam]), tau)
            # Cauchy's repeated integral: phi_m(tau) = int_0^tau (tau - t)^(m-1) / (m-1)! e^(lambda t) dt
            integrands = [lambda t, m=m: (tau - t) ** (m - 1) / (1, 1, 2)[m - 1] * np.exp(lam * t) for m in (1, 2, 3)]
            for f, p in zip(integrands, got):
                want = complex(quad(lambda t: f(t).real, 0, tau, epsabs=0, epsrel=1e-13)[0],
                               quad(lambda t: f(t).imag, 0, tau, epsabs=0, epsrel=1e-13)[0])
                worst = max(worst, abs(complex(p[0]) - want) / abs(want))
    assert worst < 1e-11, worst


def test_on_the_full_model_the_slider_is_the_limit_of_weak_springs_and_the_former_one_was_not():
    """El Centro (20 s), T_s = 0.5 s, the building on pure friction (mu = 0.1): the RFBI with no
    damper and a spring of period 1e4 s is within that spring's bound (omega^2 max|s| T^2 / 2)
    of the slider. The former centring spring (1e5 s) and a weaker one (1e6 s) are not within
    theirs, and further off the weaker the spring: the near-defective pair's conditioning,
    not the spring's force (the former law's error, 6.5e-5 m here, docs/model.md)."""
    base = ["building.period=0.5", "isolators.building.mu=0.1"]
    conf = ["rotor-structure-rfbi"]
    pf = run_case(load_config(sets=base + ["isolators.building.type=pure_friction"]), conf)[0].row
    off = {}
    for period in (1e4, 1e5, 1e6):
        row = run_case(load_config(sets=base + [f"isolators.building.period={period}", "isolators.building.damping=0"]), conf)[0].row
        bound = 0.5 * (2 * np.pi / period) ** 2 * pf["peak_slip_building_m"] * 20.0**2
        off[period] = (abs(row["peak_slip_building_m"] - pf["peak_slip_building_m"]), bound)
    assert off[1e4][0] <= off[1e4][1], off
    assert off[1e5][0] > 100 * off[1e5][1] and off[1e6][0] > off[1e5][0], off
