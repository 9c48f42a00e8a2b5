"""The EDF bearing: a damped elastomer in series with a friction plate of strength mu N(t)
(docs/model.md 4.1, rfbi_cli/model/isolators/edf.py).

Checked against a rigid block written here with scipy's solve_ivp and event location
(the plate's slip a state of its own while it slides), with and without vertical input;
the limits (a rigid elastomer is pure friction; a plate that never slides is the LRB of
the elastomer); the energy balance and Newmark on the coupled model are in
tests/model/test_isolator_types.py (every type). The former law (the plate at the static
strength mu M g, the damper across the bearing) is measured against the exact N(t) here.
"""

from __future__ import annotations

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.simulate import run_case
from rfbi_cli.config import load_config
from rfbi_cli.model.isolators import FREE, SLIP_NEG, SLIP_POS, STICK
from rfbi_cli.model.system import assemble
from rfbi_cli.solve import METHODS, SolverOptions
from rfbi_cli.units import G

from .test_isolator_types import HARMONIC_X, HARMONIC_Y, ISOLATED, NO_Y, block_parts, block_row, both, slider_reference, solve_phase


def edf_reference(m, k_b, c_b, mu, ax, ay, T, static=False):
    """A rigid block on an EDF bearing on the ground, by solve_ivp with event location.

    ``m (a_g + s'') + F = 0`` with the elastomer's force ``F = k_b (s - p) + c_b (s' - p')``;
    ``N = m (g + a_y)`` (``m g`` where ``static``); each phase by :func:`solve_phase`. Plate stuck (p held): ``F = k_b (s - p) +
    c_b s'`` until ``|F| = mu N``. Plate sliding that way (sign q): ``F = q mu N`` and
    ``c_b p' = k_b (s - p) + c_b s' - q mu N`` (state [s, s', p]) until ``p'`` returns to zero.
    Returns the peak |s|, the final s and the number of phase changes.
    """
    def normal(t):
        return m * G if static else m * (G + ay(t))

    t0, y0, phase, p_held = 0.0, [0.0, 0.0], 0, 0.0
    out = {"peak": 0.0, "final": 0.0, "switches": 0}
    while t0 < T - 1e-12:
        if phase == 0:
            def rhs(t, y):
                return [y[1], -ax(t) - (k_b * (y[0] - p_held) + c_b * y[1]) / m]

            def up(t, y):
                return mu * normal(t) - (k_b * (y[0] - p_held) + c_b * y[1])

            def down(t, y):
                return mu * normal(t) + (k_b * (y[0] - p_held) + c_b * y[1])
            events, y_start = [up, down], y0
        else:
            q = phase

            def rhs(t, y):
                return [y[1], -ax(t) - q * mu * normal(t) / m, (k_b * (y[0] - y[2]) + c_b * y[1] - q * mu * normal(t)) / c_b]

            def stop(t, y):  # c_b p' q: the plate's velocity in its direction
                return q * (k_b * (y[0] - y[2]) + c_b * y[1]) - mu * normal(t)
            events, y_start = [stop], y0 + [p_held]
        hit = solve_phase(rhs, t0, T, y_start, events, out)
        if hit is None:
            break
        which, t0, ye = hit
        out["switches"] += 1
        y0 = [ye[0], ye[1]]
        if phase == 0:
            phase = 1 if which == 0 else -1
        else:  # p' = 0 with |F| = mu N, F decreasing: the plate sticks where it is
            phase, p_held = 0, ye[2]
    return out


EDF_BLOCK = ["period=1.0", "damping=0.1", "mu=0.1"]


def test_edf_block_matches_the_series_law_with_horizontal_input():
    """N = m g: the exact method against the block, to the reference's accuracy: 1e-6 of the
    peak slip. The reference scatters by that much: against the exact method it measured
    2e-8 and 5e-8 (peak, residual) on an Intel Xeon and 6.2e-7 on an AMD EPYC, and at other
    tolerances and methods (RK45 at rtol 1e-12 and 1e-13, DOP853 at 1e-11 and 1e-13) 1e-9 to
    6.6e-7, with no trend to the tolerance; the exact method is the steady one. The former
    law is 1e-3 off (the next test)."""
    case = block_row(both("edf", EDF_BLOCK) + [HARMONIC_X, NO_Y])
    m, iso = block_parts(case)
    ref = edf_reference(m, iso.stiffness, iso.damping, 0.1, case.ax, case.ay, 4.0)
    assert case.row["transitions_machine"] >= 6 and case.row["transitions_machine"] == ref["switches"]
    tol = 1e-6 * ref["peak"]
    assert abs(case.row["peak_slip_machine_m"] - ref["peak"]) <= tol
    assert abs(case.row["residual_slip_machine_m"] - ref["final"]) <= tol


def test_edf_block_with_vertical_input_takes_the_plate_at_mu_n_of_t():
    """Vertical 0.15 g at 4 Hz: the exact method (mu N(t) an input) against the block with
    mu N(t); and the former static-strength law (mu M g, damper across) against the same
    reference: its error is real (documented in docs/model.md)."""
    case = block_row(both("edf", EDF_BLOCK) + [HARMONIC_X, HARMONIC_Y])
    m, iso = block_parts(case)
    k_b, c_b = iso.stiffness, iso.damping
    ref = edf_reference(m, k_b, c_b, 0.1, case.ax, case.ay, 4.0)
    assert case.row["transitions_machine"] >= 6 and case.row["transitions_machine"] == ref["switches"]
    tol = 2e-7 * ref["peak"]
    assert abs(case.row["peak_slip_machine_m"] - ref["peak"]) <= tol
    assert abs(case.row["residual_slip_machine_m"] - ref["final"]) <= tol
    # the former law, written independently: static strength, damper across the bearing
    old = slider_reference(m, lambda t: 0.0, c_b, lambda t: 0.1 * m * G, case.ax, 4.0, series_k=k_b)
    static = edf_reference(m, k_b, c_b, 0.1, case.ax, case.ay, 4.0, static=True)
    err_old = abs(old["peak"] - ref["peak"]) / ref["peak"]
    err_static = abs(static["peak"] - ref["peak"]) / ref["peak"]
    res_old = abs(old["final"] - ref["final"]) / ref["peak"]
    print(f"former law: peak {err_old:.2%}, residual {res_old:.2%} of the peak; static strength alone: {err_static:.2%}")
    assert err_static > 1e-3 and err_old > 1e-3, (err_old, err_static)  # the variation of N matters


def test_edf_with_a_rigid_elastomer_is_pure_friction():
    """k_b -> infinity at a fixed damping ratio (relaxation c_b / k_b -> 0): the block
    converges to the pure-friction slider, with the vertical input (both at mu N(t)). The
    peak slip converges fast; the residual offset at first order in T_b (after each stop
    the elastomer rings at 1 / T_b and the plate micro-slips for a time of that order)."""
    pf = block_row(both("pure_friction", ["mu=0.15"]) + [HARMONIC_X, HARMONIC_Y])
    peak_pf, res_pf = pf.row["peak_slip_machine_m"], pf.row["residual_slip_machine_m"]
    gap, res = {}, {}
    for T in (0.04, 0.02, 0.01):
        edf = block_row(both("edf", [f"period={T}", "damping=0.5", "mu=0.15"]) + [HARMONIC_X, HARMONIC_Y])
        gap[T] = abs(edf.row["peak_slip_machine_m"] - peak_pf) / peak_pf
        res[T] = abs(edf.row["residual_slip_machine_m"] - res_pf) / peak_pf
    assert gap[0.04] > gap[0.02] > gap[0.01] and gap[0.01] < 1e-3, gap
    assert 1.5 < res[0.04] / res[0.02] < 3 and 1.5 < res[0.02] / res[0.01] < 3 and res[0.01] < 0.05, res


def test_edf_whose_plate_never_slides_is_the_lrb_of_its_elastomer():
    """mu -> infinity on the full model (rotor, building), every isolated configuration."""
    base = ["excitation.duration=3"]
    edf = run_case(load_config(sets=base + both("edf", ["period=2.0", "damping=0.1", "mu=1e6"])), ISOLATED)
    lrb = run_case(load_config(sets=base + both("lrb", ["period=2.0", "damping=0.1"])), ISOLATED)
    for a, b in zip(edf, lrb):
        assert a.row["transitions_machine"] == 0
        for col in ("peak_disk_acc_m_s2", "peak_slip_machine_m", "peak_slip_building_m", "peak_journal_ratio"):
            assert a.row[col] == pytest.approx(b.row[col], rel=1e-9, abs=1e-14), (a.configuration, col)


def test_edf_plate_slides_on_the_full_model_and_newmark_agrees():
    """The rotor's vertical inertia in N (the plate's strength in the mass rows): exact against
    Newmark with sliding at both sites, and the energy balance."""
    cfg = load_config(sets=["excitation.duration=6"] + both("edf", ["period=2.0", "damping=0.1", "mu=0.03"]))
    parts, exc = build_parts(cfg), make_excitation(cfg)
    out = {}
    for name in ("exact", "newmark"):
        system = assemble(parts, "rotor-rfbi-structure-rfbi", 2 * np.pi * 880 / 60)
        out[name] = METHODS[name](SolverOptions(energy=name == "exact")).solve(system, exc)
    ex, nm = out["exact"], out["newmark"]
    assert ex.status == nm.status == "ok"
    assert ex.transitions["machine"].total >= 4 and ex.transitions["building"].total >= 2
    e = ex.energy
    assert abs(e["residual"]) <= 1e-3 * e["input"] and e["friction"] > 0.02 * e["input"], e
    for ch in ("disk_acc", "slip_machine", "slip_building", "journal_0"):
        assert nm.peaks[ch][0] == pytest.approx(ex.peaks[ch][0], rel=1e-2), ch
    for site in ("machine", "building"):
        assert abs(nm.transitions[site].total - ex.transitions[site].total) <= 2


def test_the_phase_rules_of_the_plate():
    """The friction law read from the plate's force: stuck until |F_h| passes mu N by the
    margin, sliding while sgn F_h >= mu N, free under uplift; the slot moves off STICK."""
    parts = build_parts(load_config(sets=both("edf", EDF_BLOCK)))
    iso = parts.isolators["machine"]
    N = 1000.0
    lim = iso.mu * N
    assert iso.next_phase(STICK, 0.99 * lim, N, 0.3) == STICK
    assert iso.next_phase(STICK, lim * (1 + 1e-8), N, 0.3) == STICK  # inside the margin
    assert iso.next_phase(STICK, -1.01 * lim, N, 0.3) == SLIP_NEG
    assert iso.next_phase(SLIP_POS, lim * (1 - 1e-8), N, -0.2) == SLIP_POS  # s' may oppose p'
    assert iso.next_phase(SLIP_POS, 0.99 * lim, N, 0.2) == STICK
    assert iso.next_phase(SLIP_NEG, 5 * lim, N, 0.2) == STICK  # then the stuck rule reverses it
    assert iso.next_phase(SLIP_POS, lim, -1.0, 0.2) == FREE
    assert [iso.moves_internal(p) for p in (STICK, SLIP_POS, SLIP_NEG, FREE)] == [False, True, True, True]


@pytest.mark.parametrize("key, needle", [
    ("damping=0", "isolators.machine.damping: expected damping > 0 for an edf isolator"),
    ("mu=0", "isolators.machine.mu: expected mu > 0 for an edf isolator"),
])
def test_an_edf_without_damper_or_friction_is_refused(cli, key, needle):
    from tests.conftest import assert_input_error

    proc = cli("run", "--configuration", "rotor-rfbi-structure", "--set", "isolators.machine.type=edf",
               "--set", f"isolators.machine.{key}")
    assert_input_error(proc, needle)


def test_edf_under_uplift_frees_the_plate_and_newmark_agrees():
    """Vertical input above g (11 m/s^2 at 2 Hz): N < 0 periodically, the plate goes free
    (no friction, the elastomer relaxing) and lands; exact against Newmark, and the energy."""
    up = "excitation.vertical={harmonic: {amplitude: 11.0, frequency: 2.0}}"
    cfg = load_config(sets=["machine.type=rigid", "building.storeys=0", "excitation.duration=4.0"]
                      + both("edf", ["period=1.0", "damping=0.1", "mu=0.2"]) + [HARMONIC_X, up])
    parts, exc = build_parts(cfg), make_excitation(cfg)
    out = {}
    for name in ("exact", "newmark"):
        system = assemble(parts, "rotor-rfbi-structure", 0.0)
        out[name] = METHODS[name](SolverOptions(energy=name == "exact")).solve(system, exc)
    ex, nm = out["exact"], out["newmark"]
    # (the exact method counts 15 uplifts to Newmark's 8 here, as it does for an RFBI under the
    # same input: a count at landing, not the EDF's law)
    assert ex.min_normal["machine"] < 0 and min(ex.transitions["machine"].uplifts, nm.transitions["machine"].uplifts) >= 4
    assert nm.transitions["machine"].stick_to_slip == ex.transitions["machine"].stick_to_slip >= 4
    assert nm.peaks["slip_machine"][0] == pytest.approx(ex.peaks["slip_machine"][0], rel=1e-3)
    assert abs(ex.energy["residual"]) <= 1e-6 * ex.energy["input"], ex.energy
