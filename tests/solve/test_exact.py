"""The coupled model in time (docs/model.md sections 3-8): the acceptance tests of `rfbi run`.

Each physical claim is checked against something independent of the code under test:
a stick-slip solution written here with scipy's solve_ivp, a linear solve by matrix
exponentials, limits (friction too high to slip, no friction, a rigid building), the
energy balance, convergence, and symmetry.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import solve_ivp

from rfbi_cli.case.build import build_parts
from rfbi_cli.units import rpm_to_rad_s
from rfbi_cli.config import load_config
from rfbi_cli.motions import combine, load_record
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.simulate import run_case
from rfbi_cli.solve import SolverOptions
from rfbi_cli.solve.base import Excitation
from rfbi_cli.solve.exact import Exact
from rfbi_cli.model.system import CONFIGURATIONS, assemble

G = 9.81
ISOLATED = [c for c in CONFIGURATIONS if c != "fixed"]


@pytest.fixture(scope="module")
def elcentro5():
    h = load_record("elcentro-ns", duration=5.0)
    v = load_record("elcentro-up", duration=5.0)
    t, ax, ay = combine(h, v, 5.0)
    return Excitation(t, ax, ay, "elcentro 5 s")


# --------------------------------------------------------------------------- rigid block


def block_reference(m, k, c, mu, ax, ay, T):
    """Stick-slip of a block on an RFBI on rigid ground, by solve_ivp with event functions.

    m (a_g + s'') + c s' + k s + F = 0; slip: F = mu N sgn(s'), N = m (g + a_y);
    stick: s' = 0, F = -(m a_g + k s), holds while |F| < mu N. Returns the peak |s| and
    the peak absolute acceleration |a_g + s''| over a fine grid and at every event.
    """
    state = {"phase": 0, "s": 0.0, "v": 0.0, "t": 0.0}
    peaks = {"slip": 0.0, "acc": 0.0}

    def acc_abs(t, s, v, sigma):
        N = m * (G + ay(t))
        return -(c * v + k * s + mu * N * sigma) / m

    while state["t"] < T - 1e-12:
        t0, s0, v0 = state["t"], state["s"], state["v"]
        if state["phase"] == 0:
            def need(t, y=None):
                return -(m * ax(t) + k * s0)
            grid = np.linspace(t0, T, max(2, int((T - t0) / 2e-4) + 1))
            g = np.array([mu * m * (G + ay(t)) - abs(need(t)) for t in grid])
            bad = np.nonzero(g <= 0)[0]
            if bad.size == 0:
                peaks["acc"] = max(peaks["acc"], np.abs([ax(t) for t in grid]).max())
                break
            from scipy.optimize import brentq
            i = bad[0]
            te = brentq(lambda t: mu * m * (G + ay(t)) - abs(need(t)), grid[i - 1], grid[i], xtol=1e-14)
            peaks["acc"] = max(peaks["acc"], np.abs([ax(t) for t in grid[:i]]).max(), abs(ax(te)))
            state.update(phase=1 if need(te) > 0 else -1, t=te)
            continue
        sigma = state["phase"]

        def rhs(t, y):
            return [y[1], -ax(t) + acc_abs(t, y[0], y[1], sigma)]

        def stop(t, y):
            return y[1]
        stop.terminal = True
        stop.direction = -sigma
        sol = solve_ivp(rhs, (t0, T), [s0, v0], events=stop, rtol=1e-11, atol=1e-13, dense_output=True, max_step=1e-3)
        tt = np.linspace(t0, sol.t[-1], max(2, int((sol.t[-1] - t0) / 1e-5)))
        yy = sol.sol(tt)
        peaks["slip"] = max(peaks["slip"], np.abs(yy[0]).max())
        peaks["acc"] = max(peaks["acc"], np.abs(acc_abs(tt, yy[0], yy[1], sigma)).max())
        if sol.status == 1:
            te = sol.t_events[0][0]
            se = sol.y_events[0][0][0]
            N = m * (G + ay(te))
            need = -(m * ax(te) + k * se)
            if abs(need) < mu * N:
                state.update(phase=0, s=se, v=0.0, t=te)
            else:
                state.update(phase=1 if need > 0 else -1, s=se, v=0.0, t=te)
        else:
            break
    return peaks


def test_rigid_block_on_rfbi_matches_solve_ivp():
    # a heavy block (rigid machine, zero storeys) under a harmonic horizontal and vertical input
    cfg = load_config(sets=[
        "machine.type=rigid", "building.storeys=0", "isolators.machine.mu=0.15",
        "isolators.machine.period=2.0", "isolators.machine.damping=0.05",
        "excitation.horizontal={harmonic: {amplitude: 3.0, frequency: 1.5}}",
        "excitation.vertical={harmonic: {amplitude: 1.5, frequency: 4.0}}",
        "excitation.duration=4.0",
    ])
    cases = run_case(cfg, ["rotor-rfbi-structure"])
    row = cases[0].row
    p = cases[0].system.parts
    m = p.machine_mass + p.machine_mat_mass
    iso = p.isolators["machine"]
    ref = block_reference(m, iso.stiffness, iso.damping, 0.15,
                          lambda t: 3.0 * np.sin(2 * np.pi * 1.5 * t), lambda t: 1.5 * np.sin(2 * np.pi * 4.0 * t), 4.0)
    assert row["transitions_machine"] >= 6  # a real stick-slip case
    assert row["peak_slip_machine_m"] == pytest.approx(ref["slip"], rel=5e-3)
    assert row["peak_disk_acc_m_s2"] == pytest.approx(ref["acc"], rel=5e-3)


# --------------------------------------------------------------------------- limits


def peaks_of(cfg, configuration, exc, **opts):
    parts = build_parts(cfg)
    system = assemble(parts, configuration, rpm_to_rad_s(cfg.machine.speed_rpm))
    return Exact(SolverOptions(**opts)).solve(system, exc), system


@pytest.mark.parametrize("configuration", ISOLATED)
def test_friction_too_high_to_slip_reproduces_fixed(elcentro5, configuration):
    cfg = load_config(sets=["isolators.machine.mu=50", "isolators.building.mu=50"])
    fixed, _ = peaks_of(cfg, "fixed", elcentro5)
    iso, _ = peaks_of(cfg, configuration, elcentro5)
    assert sum(c.total for c in iso.transitions.values()) == 0
    for name in ("disk_acc", "machine_floor_acc", "journal_0", "drift_1"):
        assert iso.peaks[name][0] == pytest.approx(fixed.peaks[name][0], rel=1e-9), name


def test_frictionless_isolator_is_a_linear_spring_damper(elcentro5):
    """mu = 0 against a linear solve of the same system by matrix exponentials (first-order hold)."""
    cfg = load_config(sets=["isolators.machine.mu=0"])
    res, system = peaks_of(cfg, "rotor-rfbi-structure", elcentro5, history=True)
    ph = system.phase((2,))  # FREE
    n = ph.n
    A, B = ph.A, ph.B
    # exact discretisation of x' = A x + B u with u linear between samples
    t = elcentro5.t
    h = t[1] - t[0]
    aug = np.zeros((2 * n + 6, 2 * n + 6))
    aug[: 2 * n, : 2 * n] = A * h
    aug[: 2 * n, 2 * n : 2 * n + 3] = B * h
    aug[2 * n : 2 * n + 3, 2 * n + 3 :] = np.eye(3)
    E = sla.expm(aug)
    Phi, G0, G1 = E[: 2 * n, : 2 * n], E[: 2 * n, 2 * n : 2 * n + 3], E[: 2 * n, 2 * n + 3 :]
    x = np.zeros(2 * n)
    slip_i = list(ph.free).index(system.layout.s_R)
    slips = [0.0]
    for k in range(len(t) - 1):
        u0 = np.array([elcentro5.ax[k], elcentro5.ay[k], 1.0])
        u1 = np.array([elcentro5.ax[k + 1], elcentro5.ay[k + 1], 1.0])
        x = Phi @ x + G0 @ u0 + G1 @ (u1 - u0)
        slips.append(x[slip_i])
    slips = np.array(slips)
    hist = res.history
    got = np.interp(t, hist["time"], hist["slip_machine"])
    assert np.abs(got - slips).max() <= 1e-7 * np.abs(slips).max()
    assert res.transitions["machine"].total == 0


def test_rigid_building_passes_the_ground_motion(elcentro5):
    cfg = load_config(sets=["building.period=0.001"])
    res, _ = peaks_of(cfg, "fixed", elcentro5)
    pga = np.abs(elcentro5.ax).max()
    assert res.peaks["machine_floor_acc"][0] == pytest.approx(pga, rel=1e-3)
    assert res.peaks["floor_1_acc"][0] == pytest.approx(pga, rel=1e-3)


# --------------------------------------------------------------------------- energy


@pytest.mark.parametrize("configuration", list(CONFIGURATIONS))
def test_energy_balance_over_el_centro(configuration):
    cfg = load_config()
    exc = make_excitation(cfg)
    res, _ = peaks_of(cfg, configuration, exc, energy=True)
    e = res.energy
    assert e["input"] > 0
    assert abs(e["residual"]) <= 1e-3 * e["input"], e
    assert e["damping"] > 0 and e["friction"] >= 0
    if configuration != "fixed":
        assert e["friction"] > 0.1 * e["input"]  # the isolator does work


# --------------------------------------------------------------------------- convergence


def test_halving_the_substep_and_tolerance_changes_no_peak(elcentro5):
    cfg = load_config(sets=["isolators.machine.mu=0.05", "isolators.building.mu=0.05"])
    conf = "rotor-rfbi-structure-rfbi"
    base, _ = peaks_of(cfg, conf, elcentro5)
    fine, _ = peaks_of(cfg, conf, elcentro5, check_points=20)
    tight, _ = peaks_of(cfg, conf, elcentro5, tolerance=1e-11)
    assert base.events > 30
    for name in ("disk_acc", "machine_floor_acc", "slip_machine", "slip_building", "journal_0", "drift_1"):
        ref = fine.peaks[name][0]
        assert base.peaks[name][0] == pytest.approx(ref, rel=5e-3), name
        assert tight.peaks[name][0] == pytest.approx(base.peaks[name][0], rel=5e-3), name


# --------------------------------------------------------------------------- symmetry


ISOTROPIC_AT_REST = [
    "machine.speed_rpm=0",
    "machine.bearings=[{type: linear, node: 0, kxx: 2.0e8, kyy: 2.0e8, cxx: 1.0e5, cyy: 1.0e5},"
    " {type: linear, node: -1, kxx: 2.0e8, kyy: 2.0e8, cxx: 1.0e5, cyy: 1.0e5}]",
]


def reversed_pair(cfg, configuration, exc):
    up = Excitation(exc.t, exc.ax, np.zeros_like(exc.ay))
    down = Excitation(exc.t, -exc.ax, np.zeros_like(exc.ay))
    return peaks_of(cfg, configuration, up)[0], peaks_of(cfg, configuration, down)[0]


@pytest.mark.parametrize("sets", [["machine.type=rigid"], ISOTROPIC_AT_REST], ids=["rigid", "rotor-at-rest"])
@pytest.mark.parametrize("configuration", ["rotor-rfbi-structure", "rotor-rfbi-structure-rfbi"])
def test_reversed_horizontal_input_reverses_the_slips(elcentro5, configuration, sets):
    """Exact symmetry wherever the normal forces do not depend on the input's sign."""
    a, b = reversed_pair(load_config(sets=sets), configuration, elcentro5)
    assert a.events > 10
    for name in ("slip_machine", "slip_building"):
        assert b.final[name] == pytest.approx(-a.final[name], rel=1e-4, abs=1e-9)
    for name in ("disk_acc", "slip_machine", "slip_building", "machine_floor_acc"):
        assert b.peaks[name][0] == pytest.approx(a.peaks[name][0], rel=1e-6, abs=1e-12), name


def test_spinning_rotor_breaks_the_symmetry_only_slightly(elcentro5):
    """On fluid-film bearings the cross-coupled forces give the rotor a vertical response
    odd in the horizontal input, so the normal force, and with it the friction, differs
    between +x and -x: a second-order effect (a finding, see docs/model-choices.md)."""
    a, b = reversed_pair(load_config(), "rotor-rfbi-structure", elcentro5)
    assert b.peaks["slip_machine"][0] == pytest.approx(a.peaks["slip_machine"][0], rel=1e-3)
    assert b.peaks["disk_acc"][0] == pytest.approx(a.peaks["disk_acc"][0], rel=1e-2)
    assert b.peaks["disk_acc"][0] != pytest.approx(a.peaks["disk_acc"][0], rel=1e-6)


# --------------------------------------------------------------------------- uplift, reference


def test_uplift_is_flagged_and_frees_the_isolator():
    """A vertical input beyond g lifts the block: N <= 0 is no friction, flagged, never divided by."""
    cfg = load_config(sets=[
        "machine.type=rigid", "building.storeys=0", "isolators.machine.mu=0.2",
        "excitation.horizontal={harmonic: {amplitude: 3.0, frequency: 1.0}}",
        "excitation.vertical={harmonic: {amplitude: 12.0, frequency: 2.0}}",
        "excitation.duration=3.0",
    ])
    res = run_case(cfg, ["rotor-rfbi-structure"])[0]
    assert res.row["status"] == "ok"
    assert res.row["uplift_machine"] is True
    assert res.row["min_normal_machine_n"] < 0
    assert res.result.transitions["machine"].uplifts > 0
    assert np.isfinite(res.row["peak_slip_machine_m"])


def test_exact_and_newmark_agree_on_a_case_with_many_transitions():
    cfg = load_config(sets=["isolators.machine.mu=0.05", "isolators.building.mu=0.05", "excitation.duration=8"])
    exc = make_excitation(cfg)
    parts = build_parts(cfg)
    conf = "rotor-rfbi-structure-rfbi"
    from rfbi_cli.solve import METHODS

    out = {}
    for name in ("exact", "newmark"):
        system = assemble(parts, conf, rpm_to_rad_s(880))
        out[name] = METHODS[name](SolverOptions()).solve(system, exc)
    assert out["exact"].events > 60
    for ch in ("disk_acc", "machine_floor_acc", "slip_machine", "slip_building", "journal_0"):
        assert out["newmark"].peaks[ch][0] == pytest.approx(out["exact"].peaks[ch][0], rel=1e-2), ch
    for iso in ("machine", "building"):
        assert abs(out["newmark"].transitions[iso].total - out["exact"].transitions[iso].total) <= 4


def test_compiled_inner_loop_equals_the_python_one(elcentro5):
    """The numba fast path and the reference Python path: the same peaks, events, finals."""
    cfg = load_config(sets=["isolators.machine.mu=0.05", "isolators.building.mu=0.05"])
    fast, _ = peaks_of(cfg, "rotor-rfbi-structure-rfbi", elcentro5)
    slow, _ = peaks_of(cfg, "rotor-rfbi-structure-rfbi", elcentro5, compiled=False)
    assert fast.events == slow.events > 30
    for name, (v, t) in slow.peaks.items():
        assert fast.peaks[name][0] == pytest.approx(v, rel=1e-9, abs=1e-12), name
    for name, v in slow.final.items():
        assert fast.final[name] == pytest.approx(v, rel=1e-6, abs=1e-9), name
    assert {k: c.total for k, c in fast.transitions.items()} == {k: c.total for k, c in slow.transitions.items()}


def test_time_limit_ends_a_run_as_timeout(elcentro5):
    cfg = load_config()
    for compiled in (True, False):
        res, _ = peaks_of(cfg, "rotor-rfbi-structure-rfbi", elcentro5, time_limit=1e-6, compiled=compiled)
        assert res.status == "timeout" and "time limit" in res.message
        assert res.t_end < elcentro5.t[-1]


def test_long_period_building_runs_through_its_stick_slip_without_chattering():
    """Regression: T_s = 2 s, mu = 0.05 (a case of studies/friction.yaml). With V^-1 taken
    from the scaled left eigenvectors the run chattered at t = 5.432 s and failed; with
    inv(V) it runs through, event for event with the Newmark reference, and its peaks
    agree with Newmark's to that method's own error."""
    from rfbi_cli.solve import METHODS
    from rfbi_cli.threads import one_blas_thread

    cfg = load_config(sets=["building.period=2.0", "isolators.machine.mu=0.05",
                            "isolators.building.mu=0.05", "excitation.duration=6.0"])
    exc, parts = make_excitation(cfg), build_parts(cfg)
    out = {}
    with one_blas_thread():  # as in a sweep's worker: the round-off that showed the failure
        for name in ("exact", "newmark"):
            system = assemble(parts, "rotor-rfbi-structure-rfbi", rpm_to_rad_s(cfg.machine.speed_rpm))
            out[name] = METHODS[name](SolverOptions()).solve(system, exc)
    assert out["exact"].status == out["newmark"].status == "ok", out["exact"].message
    assert abs(out["exact"].events - out["newmark"].events) <= 4
    for ch in ("disk_acc", "slip_machine", "slip_building", "journal_0"):
        assert out["exact"].peaks[ch][0] == pytest.approx(out["newmark"].peaks[ch][0], rel=1e-2), ch


def test_eig_right_gives_scipy_eig_to_the_last_bit():
    """The decomposition's own LAPACK call (no per-call checks or workspace query, the pairs'
    columns formed at once) returns what scipy.linalg.eig does, bit for bit: real, complex
    and repeated eigenvalues, and a phase's state matrix."""
    from rfbi_cli.solve.exact.modal import eig_right

    rng = np.random.default_rng(7)
    mats = [rng.standard_normal((n, n)) for n in (1, 2, 3, 8, 31) for _ in range(4)]
    mats += [np.diag([1.0, 1.0, 2.0]), np.array([[0.0, 1.0], [-4.0, -0.4]]), np.eye(4)]
    mats.append(rng.standard_normal((6, 6)) @ np.diag([1, 1, 2, 2, 3, 3.0]))
    for A in mats:
        w, v = eig_right(A)
        w_ref, v_ref = sla.eig(A)
        assert np.array_equal(w, w_ref) and np.array_equal(v, v_ref)
        assert np.allclose(A @ v, v * w, atol=1e-9 * max(1.0, np.abs(A).max()))
