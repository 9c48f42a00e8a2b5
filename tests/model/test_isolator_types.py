"""The isolator types besides the RFBI (docs/model.md, "Other isolator types").

Each law is checked against something written here independently of the code under test:
a rigid block on the isolator solved by scipy's solve_ivp with event location (a closed
form for the linear LRB), the limits between the types (FPS with R -> infinity is pure
friction; lead-rubber with no yield force is its post-yield
spring and with a yield force never reached the LRB of its initial stiffness; the LRB is
the RFBI at mu = 0), the energy balance of the coupled model and the exact integrator
against Newmark (pure friction exactly, and the limits that reach it: tests/model/test_pure_friction.py). The friction pendulum's approximation under vertical input (the static weight
in the restoring term) is measured against a block with the exact N(t). The EDF's own
block, limits and vertical input are in tests/model/test_edf.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rfbi_cli.case.build import build_parts
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.simulate import run_case
from rfbi_cli.config import load_config
from rfbi_cli.config.schema import ISOLATOR_TYPE_NAMES
from rfbi_cli.model.isolators import ISOLATOR_TYPES, LINEARISATIONS, IsolatorType
from rfbi_cli.model.isolators.friction_pendulum import radius_of_period
from rfbi_cli.model.system import CONFIGURATIONS, assemble
from rfbi_cli.solve import METHODS, SolverOptions
from rfbi_cli.units import G, rpm_to_rad_s

BLOCK = ["machine.type=rigid", "building.storeys=0", "excitation.duration=4.0"]
HARMONIC_X = "excitation.horizontal={harmonic: {amplitude: 3.0, frequency: 1.5}}"
HARMONIC_Y = "excitation.vertical={harmonic: {amplitude: 1.5, frequency: 4.0}}"
NO_Y = "excitation.vertical=null"
AX = (3.0, 1.5)  # amplitude [m/s^2], frequency [Hz]
ISOLATED = [c for c in CONFIGURATIONS if c != "fixed"]
#: Parameters of each type for the coupled runs (friction low enough to slide often).
TYPE_SETS = {
    "rfbi": ["mu=0.05"],
    "pure_friction": ["mu=0.05"],
    "lrb": [],
    "lead_rubber": ["period=1.2649", "yield_ratio=0.05"],
    "edf": ["mu=0.03"],
    "friction_pendulum": ["mu=0.05"],
}


def both(kind: str, extra: list[str]) -> list[str]:
    """Sets giving both isolators the type ``kind`` and the keys ``extra``."""
    out = []
    for site in ("machine", "building"):
        out += [f"isolators.{site}.type={kind}"] + [f"isolators.{site}.{e}" for e in extra]
    return out


def block_row(sets: list[str]):
    """A rigid block on the machine's isolator on the ground; the case, with its input as
    functions of time (the samples, linear between them, as the integrators see them)."""
    cfg = load_config(sets=BLOCK + sets)
    case = run_case(cfg, ["rotor-rfbi-structure"])[0]
    assert case.row["status"] == "ok"
    exc = make_excitation(cfg)
    case.ax = lambda t: np.interp(t, exc.t, exc.ax)
    case.ay = lambda t: np.interp(t, exc.t, exc.ay)
    return case


# --------------------------------------------------------------------------- registry and config


def test_every_type_is_registered_with_the_whole_protocol():
    assert tuple(ISOLATOR_TYPES) == ISOLATOR_TYPE_NAMES
    members = [m for m in vars(IsolatorType) if not m.startswith("_")] + list(IsolatorType.__annotations__)
    parts = build_parts(load_config(sets=both("rfbi", [])))
    for name, kind in ISOLATOR_TYPES.items():
        params = {"period": 4.0, "damping": 0.05, "mu": 0.1, "radius": None, "post_yield_ratio": None, "yield_ratio": None}
        iso = kind.from_params("machine", {k: params[k] for k in kind.parameters}, parts.total_mass)
        assert iso.type_name == name
        assert [m for m in members if not hasattr(iso, m)] == [], name
        assert {iso.linearised_phase(x) for x in LINEARISATIONS} <= set(iso.phase_names), name


@pytest.mark.parametrize("sets, needle", [
    (["isolators.machine.type=spring"], "isolators.machine.type: expected 'rfbi', 'pure_friction'"),
    (["isolators.machine.type=lrb", "isolators.machine.mu=0.2"],
     "isolators.machine.mu: not a parameter of isolator type 'lrb' (its parameters: period, damping)"),
    (["isolators.building.type=pure_friction", "isolators.building.period=3"],
     "isolators.building.period: not a parameter of isolator type 'pure_friction'"),
    (["isolators.building.radius=3"], "isolators.building.radius: not a parameter of isolator type 'rfbi'"),
    (["isolators.machine.type=friction_pendulum", "isolators.machine.radius=2", "isolators.machine.period=3"],
     "isolators.machine.radius: expected radius or period"),
    (["isolators.machine.type=pure_friction", "isolators.machine.mu=0"], "isolators.machine.mu: expected mu > 0"),
    (["isolators.machine.type=edf", "isolators.machine.yield_ratio=0.1"],
     "isolators.machine.yield_ratio: not a parameter of isolator type 'edf'"),
])
def test_bad_isolator_input_is_one_line_and_exit_2(cli, sets, needle):
    from tests.conftest import assert_input_error

    args = ["run", "--configuration", "rotor-rfbi-structure"]
    for s in sets:
        args += ["--set", s]
    assert_input_error(cli(*args), needle)


def test_a_file_naming_the_default_value_of_a_foreign_key_is_refused(tmp_path):
    from rfbi_cli.errors import InputError

    f = tmp_path / "c.yaml"
    f.write_text("isolators:\n  machine:\n    type: lrb\n    mu: 0.1\n")  # mu's default, but given
    with pytest.raises(InputError, match=r"c\.yaml:4: isolators\.machine\.mu: not a parameter"):
        load_config([f])


def test_a_study_case_with_a_foreign_key_is_refused_with_its_line(cli, tmp_path):
    from tests.conftest import assert_input_error, write_study

    f = write_study(tmp_path, "name: bad\nconfigurations: [rotor-rfbi-structure]\nsweep:\n  grid:\n"
                              "    - building.period: [0.2, 0.5]\n    - cases:\n"
                              "        - {isolators.machine.type: lrb}\n"
                              "        - {isolators.machine.type: lrb, isolators.machine.mu: 0.05}\n")
    assert_input_error(cli("validate", str(f)), f"{f}:8: isolators.machine.mu: not a parameter of isolator type 'lrb'")


def test_the_isolator_study_is_valid(cli):
    proc = cli("validate", "studies/isolators.yaml")
    assert proc.returncode == 0, proc.stderr
    assert "380 distinct runs" in proc.stdout
    proc = cli("validate", "studies/isolators_suite.yaml")  # the same over the 8 records, 7 T_s
    assert proc.returncode == 0, proc.stderr
    assert "1344 rows, 1064 distinct runs" in proc.stdout and "record" in proc.stdout


def test_the_rfbi_section_dumps_as_before_the_types_existed():
    dump = load_config().model_dump(mode="json")["isolators"]
    assert set(dump["machine"]) == {"period", "damping", "mu", "mat_mass_ratio"}
    assert set(dump["building"]) == {"period", "damping", "mu"}
    typed = load_config(sets=["isolators.machine.type=lead_rubber"]).model_dump(mode="json")["isolators"]["machine"]
    assert typed["type"] == "lead_rubber"


# --------------------------------------------------------------------------- LRB


def test_lrb_block_is_the_closed_form_of_a_damped_oscillator():
    """s'' + 2 xi w s' + w^2 s = -A sin(W t) from rest: particular plus homogeneous solution."""
    fine = "excitation.horizontal={harmonic: {amplitude: 3.0, frequency: 1.5, dt: 0.0001}}"
    case = block_row(both("lrb", ["period=2.0", "damping=0.05"]) + [fine, HARMONIC_Y])
    w, xi = np.pi, 0.05
    A, f = AX
    W = 2 * np.pi * f
    # particular: s_p = P sin(W t) + Q cos(W t)
    den = (w * w - W * W) ** 2 + (2 * xi * w * W) ** 2
    P = -A * (w * w - W * W) / den
    Q = A * 2 * xi * w * W / den
    wd = w * np.sqrt(1 - xi * xi)
    c1 = -Q  # s(0) = 0
    c2 = (xi * w * c1 - P * W) / wd  # s'(0) = 0
    t = np.linspace(0, 4.0, 400001)
    s = P * np.sin(W * t) + Q * np.cos(W * t) + np.exp(-xi * w * t) * (c1 * np.cos(wd * t) + c2 * np.sin(wd * t))
    # the input is linear between samples 0.1 ms apart: (W dt)^2 / 8 = 1e-7 of the sine
    assert case.row["peak_slip_machine_m"] == pytest.approx(np.abs(s).max(), rel=1e-6)
    assert case.row["residual_slip_machine_m"] == pytest.approx(s[-1], rel=1e-6)
    assert case.row["transitions_machine"] == 0


def test_lrb_is_the_rfbi_at_zero_friction_on_the_full_model():
    sets = ["excitation.duration=2"]
    lrb = run_case(load_config(sets=sets + both("lrb", [])), ISOLATED)
    rfbi = run_case(load_config(sets=sets + ["isolators.machine.mu=0", "isolators.building.mu=0"]), ISOLATED)
    for a, b in zip(lrb, rfbi):
        for col in ("peak_disk_acc_m_s2", "peak_slip_machine_m", "peak_slip_building_m", "peak_journal_ratio"):
            assert a.row[col] == pytest.approx(b.row[col], rel=1e-12, abs=1e-15), (a.configuration, col)


# --------------------------------------------------------------------------- sliders on a rigid block


def solve_phase(rhs, t0, T, y0, events, out):
    """One phase of a block reference: solve_ivp from ``t0`` to the first of ``events``
    (each a function turning negative), its peak |s| (``y[0]``) into ``out["peak"]``. None at
    the end of the record (``out["final"]`` set), else (the event's index, time, state)."""
    for e in events:
        e.terminal, e.direction = True, -1
    sol = solve_ivp(rhs, (t0, T), y0, events=events, rtol=1e-11, atol=1e-13, dense_output=True, max_step=1e-3)
    tt = np.linspace(t0, sol.t[-1], max(2, int((sol.t[-1] - t0) / 1e-5)))
    out["peak"] = max(out["peak"], np.abs(sol.sol(tt)[0]).max())
    if sol.status != 1:
        out["final"] = sol.y[0][-1]
        return None
    which = [i for i, te in enumerate(sol.t_events) if len(te)][0]
    return which, sol.t_events[which][0], sol.y_events[which][0]


def slider_reference(m, k_of, c, strength_of, ax, T, series_k=None):
    """A rigid block on a slider, by solve_ivp with event location (independent of the package).

    ``m (a_g + s'') + c s' + k_of(t) s + F = 0``. Without ``series_k`` the slider is in the
    load path (the RFBI's law): it sticks (s' = 0, F = -(m a_g + k s)) while
    ``|F| < strength_of(t)`` and slides with ``F = sgn(s') strength_of(t)``. With
    ``series_k`` a spring ``k_h`` stands in series with the slider (EDF, lead-rubber): while the
    slider sticks the block moves on ``F = k_h (s - w)``, w held; it slides (``F = sgn
    strength``) from ``|k_h (s - w)| = strength`` until the velocity is zero (a constant
    strength). Returns the peak |s|, the final s and the number of phase changes.
    """
    state = {"phase": 0, "s": 0.0, "v": 0.0, "t": 0.0, "w": 0.0}
    out = {"peak": 0.0, "final": 0.0, "switches": 0}
    while state["t"] < T - 1e-12:
        t0, s0, v0, w0, ph = state["t"], state["s"], state["v"], state["w"], state["phase"]
        if series_k is None and ph == 0:  # stuck: nothing moves, watch the needed force
            from scipy.optimize import brentq

            def g(t):
                return strength_of(t) - abs(m * ax(t) + k_of(t) * s0)
            grid = np.linspace(t0, T, max(2, int((T - t0) / 2e-4) + 1))
            gv = np.array([g(t) for t in grid])
            bad = np.nonzero(gv <= 0)[0]
            if bad.size == 0:
                out["final"] = s0
                break
            i = max(bad[0], 1)
            te = brentq(g, grid[i - 1], grid[i], xtol=1e-14)
            need = -(m * ax(te) + k_of(te) * s0)
            state.update(phase=1 if need > 0 else -1, t=te)
            out["switches"] += 1
            continue

        def force(t, s, v):
            if ph == 0:
                return series_k * (s - w0)
            return ph * strength_of(t)

        def rhs(t, y):
            return [y[1], -ax(t) - (c * y[1] + k_of(t) * y[0] + force(t, y[0], y[1])) / m]

        if ph == 0:  # series slider stuck
            def ev_pos(t, y):
                return strength_of(t) - series_k * (y[0] - w0)

            def ev_neg(t, y):
                return strength_of(t) + series_k * (y[0] - w0)
            events = [ev_pos, ev_neg]
        else:
            def ev_end(t, y):  # the slider's velocity
                return ph * y[1]
            events = [ev_end]
        hit = solve_phase(rhs, t0, T, [s0, v0], events, out)
        if hit is None:
            break
        which, te, (se, ve) = hit
        out["switches"] += 1
        if ph == 0:
            state.update(phase=1 if which == 0 else -1, t=te, s=se, v=ve)
        elif series_k is not None:  # the slider stops: the series spring holds its strength
            state.update(phase=0, t=te, s=se, v=ve, w=se - ph * strength_of(te) / series_k)
        else:
            need = -(m * ax(te) + k_of(te) * se)
            nxt = 0 if abs(need) < strength_of(te) else (1 if need > 0 else -1)
            state.update(phase=nxt, t=te, s=se, v=0.0)
    return out


def block_parts(case):
    p = case.system.parts
    return p.machine_mass + p.machine_mat_mass, p.isolators["machine"]


def fps_reference(case, m, R, mu, exact_normal: bool):
    ay = case.ay
    k_of = (lambda t: m * (G + ay(t)) / R) if exact_normal else (lambda t: m * G / R)
    return slider_reference(m, k_of, 0.0, lambda t: mu * m * (G + ay(t)), case.ax, 4.0)


def test_friction_pendulum_block_and_the_error_of_the_static_weight():
    """Horizontal input only: the exact solution (N = M g). With vertical input the method's
    restoring force M g s / R against the exact N(t) s / R: the error measured (docs/model.md)."""
    R = 1.0  # a short pendulum (T = 2 s), where the restoring term matters most
    flat = block_row(both("friction_pendulum", ["mu=0.1", f"radius={R}"]) + [HARMONIC_X, NO_Y])
    m, iso = block_parts(flat)
    assert iso.stiffness == pytest.approx(m * G / R)
    ref = fps_reference(flat, m, R, 0.1, exact_normal=True)
    assert flat.row["peak_slip_machine_m"] == pytest.approx(ref["peak"], rel=1e-6)
    assert flat.row["transitions_machine"] == ref["switches"]
    shaken = block_row(both("friction_pendulum", ["mu=0.1", f"radius={R}"]) + [HARMONIC_X, HARMONIC_Y])
    static = fps_reference(shaken, m, R, 0.1, exact_normal=False)  # the method's law
    exact = fps_reference(shaken, m, R, 0.1, exact_normal=True)
    assert shaken.row["peak_slip_machine_m"] == pytest.approx(static["peak"], rel=1e-6)
    err = abs(shaken.row["peak_slip_machine_m"] - exact["peak"]) / exact["peak"]
    assert 1e-5 < err < 0.02, err  # real, and small: vertical 0.15 g at 4 Hz, R = 1 m (documented)


def test_lead_rubber_block_matches_a_bilinear_oscillator():
    case = block_row(both("lead_rubber", ["period=1.0", "damping=0.02", "post_yield_ratio=0.15", "yield_ratio=0.08"])
                     + [HARMONIC_X, HARMONIC_Y])
    m, iso = block_parts(case)
    k0, a = iso.stiffness, iso.post_yield_ratio
    Q = (1 - a) * iso.yield_force
    ref = slider_reference(m, lambda t: a * k0, iso.damping, lambda t: Q, case.ax, 4.0, series_k=(1 - a) * k0)
    assert case.row["transitions_machine"] >= 6 and case.row["transitions_machine"] == ref["switches"]
    assert case.row["peak_slip_machine_m"] == pytest.approx(ref["peak"], rel=1e-6)
    assert case.row["residual_slip_machine_m"] == pytest.approx(ref["final"], rel=1e-5, abs=1e-9)


# --------------------------------------------------------------------------- limits between the types


def test_lead_rubber_limits_are_linear_bearings():
    base = ["excitation.duration=5", "machine.type=rigid"]
    lr = ["period=1.5", "damping=0.05", "post_yield_ratio=0.2"]
    zero = run_case(load_config(sets=base + both("lead_rubber", lr + ["yield_ratio=0"])), ISOLATED)
    # yield force 0: only the post-yield spring alpha k_0 (period T_0 / sqrt(alpha)) and the damper
    xi_post = 0.05 / np.sqrt(0.2)  # the same c on the softer spring
    post = run_case(load_config(sets=base + both("lrb", [f"period={float(1.5 / np.sqrt(0.2))!r}", f"damping={float(xi_post)!r}"])), ISOLATED)
    huge = run_case(load_config(sets=base + both("lead_rubber", lr + ["yield_ratio=100"])), ISOLATED)
    initial = run_case(load_config(sets=base + both("lrb", ["period=1.5", "damping=0.05"])), ISOLATED)
    for a, b in list(zip(zero, post)) + list(zip(huge, initial)):
        assert a.row["transitions_machine"] == 0
        for col in ("peak_disk_acc_m_s2", "peak_slip_machine_m", "peak_slip_building_m"):
            assert a.row[col] == pytest.approx(b.row[col], rel=1e-9, abs=1e-14), (a.configuration, col)


# --------------------------------------------------------------------------- the coupled model


def coupled(kind: str, duration: float, rigid: bool):
    sets = [f"excitation.duration={duration}"] + both(kind, TYPE_SETS[kind]) + (["machine.type=rigid"] if rigid else [])
    cfg = load_config(sets=sets)
    return build_parts(cfg), make_excitation(cfg)


@pytest.mark.parametrize("kind", list(ISOLATOR_TYPES))
def test_energy_balance_of_the_coupled_model(kind):
    """The RFBI's tolerance (1e-3 of the input) on the building with a rigid machine, El Centro 8 s."""
    parts, exc = coupled(kind, 8.0, rigid=True)
    system = assemble(parts, "rotor-rfbi-structure-rfbi", 0.0)
    res = METHODS["exact"](SolverOptions(energy=True)).solve(system, exc)
    e = res.energy
    assert res.status == "ok"
    assert abs(e["residual"]) <= 1e-3 * e["input"], e
    assert (e["friction"] > 0.05 * e["input"]) == (kind != "lrb"), e  # the hysteretic types dissipate


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(ISOLATOR_TYPES))
@pytest.mark.parametrize("configuration", ISOLATED)
def test_energy_balance_with_the_rotor_and_exact_against_newmark(kind, configuration):
    parts, exc = coupled(kind, 5.0, rigid=False)
    out = {}
    for name in ("exact", "newmark"):
        system = assemble(parts, configuration, rpm_to_rad_s(880))
        out[name] = METHODS[name](SolverOptions(energy=name == "exact")).solve(system, exc)
    e = out["exact"].energy
    assert abs(e["residual"]) <= 1e-3 * e["input"], e
    for ch in ("disk_acc", "machine_floor_acc", "journal_0"):
        assert out["newmark"].peaks[ch][0] == pytest.approx(out["exact"].peaks[ch][0], rel=1e-2), ch
    for site in out["exact"].transitions:  # the configuration's isolators
        ch = f"slip_{site}"
        tol = 6e-2 if kind == "pure_friction" else 1e-2  # no restoring force: the threshold's drift stays
        assert out["newmark"].peaks[ch][0] == pytest.approx(out["exact"].peaks[ch][0], rel=tol, abs=1e-9), ch
        assert abs(out["newmark"].transitions[site].total - out["exact"].transitions[site].total) <= 4


@pytest.mark.parametrize("kind", ["pure_friction", "lead_rubber", "edf", "friction_pendulum"])
def test_exact_against_newmark_on_the_rigid_machine_building(kind):
    parts, exc = coupled(kind, 5.0, rigid=True)
    out = {}
    for name in ("exact", "newmark"):
        system = assemble(parts, "rotor-rfbi-structure-rfbi", 0.0)
        out[name] = METHODS[name](SolverOptions()).solve(system, exc)
    assert out["exact"].events > 2
    assert out["newmark"].peaks["disk_acc"][0] == pytest.approx(out["exact"].peaks["disk_acc"][0], rel=1e-2)
    tol = 6e-2 if kind == "pure_friction" else 1e-2
    for site in ("machine", "building"):
        assert out["newmark"].peaks[f"slip_{site}"][0] == pytest.approx(out["exact"].peaks[f"slip_{site}"][0], rel=tol)


# --------------------------------------------------------------------------- eigen analysis


def eig(cfg_sets, configuration, linearisation):
    from rfbi_cli.model.eigen import modes_at
    from rfbi_cli.model.system import eigen_model

    parts = build_parts(load_config(sets=cfg_sets))
    return np.sort_complex(modes_at(eigen_model(parts, configuration, linearisation), rpm_to_rad_s(880)).eigenvalues)


@pytest.mark.parametrize("configuration", ["rotor-rfbi-structure", "rotor-rfbi-structure-rfbi"])
def test_eigen_linearisations_of_each_type_are_the_linear_bearings_they_mean(configuration):
    lr = ["period=1.5", "damping=0.05", "post_yield_ratio=0.2", "yield_ratio=0.05"]
    lrb0 = both("lrb", ["period=1.5", "damping=0.05"])
    lrb_post = both("lrb", [f"period={float(1.5 / np.sqrt(0.2))!r}", f"damping={float(0.05 / np.sqrt(0.2))!r}"])
    # the same matrices assembled with another summation order (the internal coordinates'
    # rows): eigenvalues agree to the round-off of a state matrix of norm ~1e11
    close = dict(rtol=1e-6, atol=1e-2)
    # lead-rubber: elastic = the initial stiffness; yielding (and free) = the post-yield spring
    np.testing.assert_allclose(eig(both("lead_rubber", lr), configuration, "stick"), eig(lrb0, configuration, "free"), **close)
    for x in ("slide+", "slide-", "free"):
        np.testing.assert_allclose(eig(both("lead_rubber", lr), configuration, x), eig(lrb_post, configuration, "free"), **close)
    # LRB: one phase whatever the linearisation
    for x in LINEARISATIONS:
        np.testing.assert_allclose(eig(lrb0, configuration, x), eig(lrb0, configuration, "free"), **close)
    # friction pendulum: the RFBI's linearisations with k = M g / R and no damper
    fps = both("friction_pendulum", ["mu=0.1"])
    rfbi = both("rfbi", ["mu=0.1", "damping=0"])
    for x in LINEARISATIONS:
        np.testing.assert_allclose(eig(fps, configuration, x), eig(rfbi, configuration, x), **close)
    # EDF stuck: its elastomer, the LRB of the same period and damping
    np.testing.assert_allclose(eig(both("edf", ["mu=0.1"]), configuration, "stick"), eig(both("lrb", []), configuration, "free"),
                               **close)


def test_a_pure_friction_slider_is_not_an_instability():
    """Its sliding mode (a zero eigenvalue pair of the linearisation: no spring, no damper;
    round-off splits it) is neutral, not growth."""
    row = run_case(load_config(sets=["excitation.duration=0.2"] + both("pure_friction", ["mu=0.1"])),
                   ["rotor-rfbi-structure-rfbi"])[0].row
    assert row["linear_stable"] and row["linear_max_real_1_s"] < -0.01


def test_eigen_of_every_type_and_linearisation_is_finite_and_keeps_the_rotor_modes():
    """Every type, every linearisation: the rotor's modes (bearing modes above 50 Hz) are
    those of the fixed-base system to a few percent (the isolators are soft)."""
    fixed = eig(both("rfbi", []), "fixed", "slide+")
    high = np.sort(np.abs(fixed[np.abs(fixed) > 2 * np.pi * 50]))
    for kind in ISOLATOR_TYPES:
        for x in LINEARISATIONS:
            lam = eig(both(kind, TYPE_SETS[kind]), "rotor-rfbi-structure-rfbi", x)
            assert np.all(np.isfinite(lam)), (kind, x)
            got = np.sort(np.abs(lam[np.abs(lam) > 2 * np.pi * 50]))
            assert len(got) == len(high) and np.allclose(got, high, rtol=0.05), (kind, x)


def test_cli_eigen_of_a_lead_rubber_building(cli):
    args = ["eigen", "--rpm", "880,2000", "--configuration", "rotor-structure-rfbi", "--linearisation", "stick"]
    for s in both("lead_rubber", TYPE_SETS["lead_rubber"]):
        args += ["--set", s]
    proc = cli(*args)
    assert proc.returncode == 0, proc.stderr
    assert "threshold" in proc.stdout.lower()
