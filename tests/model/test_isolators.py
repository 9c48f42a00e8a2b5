"""The RFBI's friction law behind the isolator interface (rfbi_cli.model.isolators)."""

from __future__ import annotations

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.config import load_config
from rfbi_cli.model.isolators import (FREE, ISOLATOR_TYPES, PHASE_NAMES, RFBI, SLIP_NEG, SLIP_POS, STICK,
                                      IsolatorType)
from rfbi_cli.model.isolators.rfbi import MARGIN
from rfbi_cli.model.system import assemble
from rfbi_cli.units import G

MU, N = 0.1, 1000.0  # mu N = 100 N


@pytest.fixture
def iso() -> RFBI:
    return RFBI("machine", 2000.0, 50.0, MU, N / G)


def test_registry_holds_the_rfbi_by_its_type_name():
    assert ISOLATOR_TYPES["rfbi"] is RFBI  # the other types: tests/model/test_isolator_types.py
    # every member of the protocol is provided
    members = [m for m in vars(IsolatorType) if not m.startswith("_")] + list(IsolatorType.__annotations__)
    missing = [m for m in members if not hasattr(RFBI("x", 1.0, 0.0, 0.1, 1.0), m)]
    assert missing == []
    assert RFBI.phase_names == PHASE_NAMES == {STICK: "stick", SLIP_POS: "slip+", SLIP_NEG: "slip-", FREE: "free"}


def test_from_period_gives_the_paper_spring_and_damper():
    iso = RFBI.from_period("building", 2.0, 0.1, 0.05, 500.0)
    w = np.pi  # 2 pi / T
    assert iso.stiffness == pytest.approx(w * w * 500.0, rel=1e-15)
    assert iso.damping == pytest.approx(2 * 0.1 * w * 500.0, rel=1e-15)
    assert (iso.name, iso.mu, iso.carried_mass) == ("building", 0.05, 500.0)


@pytest.mark.parametrize("phase, force, normal, velocity, expected", [
    (STICK, 99.0, N, 0.0, STICK),  # |F| < mu N: holds
    (STICK, -99.0, N, 0.0, STICK),
    (STICK, 101.0, N, 0.0, SLIP_POS),  # starts in the direction of the force
    (STICK, -101.0, N, 0.0, SLIP_NEG),
    (STICK, 100.0, N, 0.0, SLIP_POS),  # |F| = mu N does not hold
    (SLIP_POS, 50.0, N, 0.0, STICK),  # a slip ending where friction can hold
    (SLIP_POS, -150.0, N, 0.0, SLIP_NEG),  # a reversal
    (SLIP_NEG, 150.0, N, 0.0, SLIP_POS),
    (SLIP_POS, 1e6, N, -0.3, SLIP_NEG),  # a moving isolator slides with its velocity
    (SLIP_NEG, 0.0, N, 0.2, SLIP_POS),
    (STICK, 0.0, 0.0, 0.0, FREE),  # uplift frees it
    (SLIP_POS, 10.0, -5.0, 0.1, FREE),
    (FREE, 10.0, N, 0.0, STICK),  # landing at rest
])
def test_next_phase(iso, phase, force, normal, velocity, expected):
    assert iso.next_phase(phase, force, normal, velocity) == expected


def test_a_frictionless_isolator_is_always_free():
    iso = RFBI("building", 1.0, 0.0, 0.0, 10.0)
    assert not iso.switching
    assert iso.initial_phase() == FREE and iso.linearised_phase() == FREE
    assert iso.next_phase(STICK, 0.0, N, 0.0) == FREE
    assert iso.switching_functions(FREE) == () and iso.switching_functions(STICK) == ()
    M, Bu = np.eye(1), np.zeros((1, 3))
    iso.modify_phase(SLIP_POS, M, Bu, 0, np.ones(1))
    assert M.tolist() == [[1.0]] and not Bu.any()
    assert iso.dissipated_power(SLIP_POS, np.ones(2), np.ones(2)) is None


def test_phases_at_rest_and_linearised(iso):
    assert iso.switching
    assert iso.initial_phase() == STICK
    assert iso.linearised_phase() == SLIP_POS
    assert [iso.sticks(p) for p in (STICK, SLIP_POS, SLIP_NEG, FREE)] == [True, False, False, False]


def test_margin_of_a_decision_already_taken(iso):
    limit = MU * N
    assert iso.marginal(limit, N)
    assert iso.marginal(-limit * (1 + 0.5 * MARGIN), N)
    assert iso.marginal(limit * (1 - 0.5 * MARGIN), N)
    assert not iso.marginal(limit * (1 + 2 * MARGIN), N)
    assert not iso.marginal(0.5 * limit, N)
    assert not iso.marginal(0.0, 0.0)  # no margin without a normal force


def test_switching_functions_of_each_phase(iso):
    assert iso.switching_functions(STICK) == ("stick_limit+", "stick_limit-", "uplift")
    assert iso.switching_functions(SLIP_POS) == ("slip_end", "uplift")
    assert iso.switching_functions(SLIP_NEG) == ("slip_end", "uplift")
    assert iso.switching_functions(FREE) == ("landing",)


def _value(row: dict[str, float], channels: dict[str, float]) -> float:
    return sum(c * channels[name] for name, c in row.items())


def test_switching_rows_are_the_stick_and_slip_margins(iso):
    """On the output channels: mu N - F, mu N + F (stick), sgn s' (slip), N and -N."""
    ch = {"normal_machine": N, "stick_force_machine": 30.0, "slip_machine_vel": -0.2}
    assert _value(iso.switching_row("stick_limit+", STICK), ch) == pytest.approx(MU * N - 30.0)
    assert _value(iso.switching_row("stick_limit-", STICK), ch) == pytest.approx(MU * N + 30.0)
    assert _value(iso.switching_row("slip_end", SLIP_NEG), ch) == pytest.approx(0.2)  # positive while sliding
    assert _value(iso.switching_row("slip_end", SLIP_POS), ch) == pytest.approx(-0.2)
    assert _value(iso.switching_row("uplift", STICK), ch) == N
    assert _value(iso.switching_row("landing", FREE), ch) == -N
    ch["stick_force_machine"] = 130.0  # beyond mu N: the + limit is crossed
    assert _value(iso.switching_row("stick_limit+", STICK), ch) < 0 < _value(iso.switching_row("stick_limit-", STICK), ch)


def test_event_phases(iso):
    asked = []

    def needed_with(F, Nn):
        def needed(phase):
            asked.append(phase)
            return F, Nn
        return needed

    assert iso.event_phase("stick_limit+", STICK, 0.0, needed_with(120.0, N)) == (SLIP_POS, 0.0)
    assert iso.event_phase("stick_limit-", STICK, 0.0, needed_with(-120.0, N)) == (SLIP_NEG, 0.0)
    assert iso.event_phase("stick_limit+", STICK, 0.0, needed_with(120.0, -1.0)) == (FREE, 0.0)
    assert asked == [STICK] * 3
    asked.clear()
    # the end of a slip: its velocity set to zero, stick or reversal with the isolator held
    assert iso.event_phase("slip_end", SLIP_POS, 1e-13, needed_with(50.0, N)) == (STICK, 0.0)
    assert iso.event_phase("slip_end", SLIP_POS, -1e-13, needed_with(-150.0, N)) == (SLIP_NEG, 0.0)
    assert asked == [STICK, STICK]
    assert iso.event_phase("uplift", SLIP_POS, 0.4, needed_with(0.0, N)) == (FREE, 0.4)
    asked.clear()
    # a landing: sliding on with its velocity (forces in its free phase), or as the force says at rest
    assert iso.event_phase("landing", FREE, -0.3, needed_with(0.0, 0.0)) == (SLIP_NEG, -0.3)
    # at rest with N = 0 taken as just positive: held without a force, sliding with one
    assert iso.event_phase("landing", FREE, 0.0, needed_with(0.0, 0.0)) == (STICK, 0.0)
    assert iso.event_phase("landing", FREE, 0.0, needed_with(50.0, 0.0)) == (SLIP_POS, 0.0)
    assert asked == [FREE, STICK, STICK]


def test_phase_modification_by_hand(iso):
    """Sliding: mu sgn n joins the mass row, -mu sgn m and -mu sgn m g the inputs; else nothing."""
    M0 = np.array([[2.0, 1.0], [1.0, 3.0]])
    Bu0 = np.array([[-1.0, -2.0, 0.0], [-4.0, -5.0, 0.0]])
    n = np.array([0.5, 0.25])
    m = iso.carried_mass
    for phase in (STICK, FREE):
        M, Bu = M0.copy(), Bu0.copy()
        iso.modify_phase(phase, M, Bu, 1, n)
        assert np.array_equal(M, M0) and np.array_equal(Bu, Bu0)
    M, Bu = M0.copy(), Bu0.copy()
    iso.modify_phase(SLIP_NEG, M, Bu, 1, n)
    np.testing.assert_allclose(M, [[2.0, 1.0], [1.0 - 0.05, 3.0 - 0.025]], rtol=1e-15)
    np.testing.assert_allclose(Bu, [[-1.0, -2.0, 0.0], [-4.0, -5.0 + MU * m, MU * m * G]], rtol=1e-15)
    M, Bu = M0.copy(), Bu0.copy()
    iso.modify_phase(SLIP_POS, M, Bu, 0, n)
    np.testing.assert_allclose(M, [[2.05, 1.025], [1.0, 3.0]], rtol=1e-15)
    np.testing.assert_allclose(Bu, [[-1.0, -2.0 - MU * m, -MU * m * G], [-4.0, -5.0, 0.0]], rtol=1e-15)


def test_sliding_phase_of_a_rigid_machine_on_the_ground_by_hand():
    """z = [s_s, s_R], the building mat stuck: m s_R'' + c s_R' + k s_R = -m x_g'' - mu sgn m (g + y_g'')."""
    cfg = load_config(sets=["machine.type=rigid", "building.storeys=0", "isolators.machine.mu=0.2"])
    parts = build_parts(cfg)
    sys_ = assemble(parts, "rotor-rfbi-structure-rfbi", 0.0)
    iso = parts.isolators["machine"]
    m = parts.machine_mass + parts.machine_mat_mass
    for sgn in (SLIP_POS, SLIP_NEG):
        ph = sys_.phase((STICK, sgn))  # (building, machine)
        assert ph.free.tolist() == [1]
        np.testing.assert_allclose(ph.M, [[m]], rtol=1e-14)
        np.testing.assert_allclose(ph.Bu, [[-m, -0.2 * sgn * m, -0.2 * sgn * m * G]], rtol=1e-14)
        np.testing.assert_allclose(ph.Ax, [[-iso.stiffness / m, -iso.damping / m]], rtol=1e-14)
        np.testing.assert_allclose(ph.Au, [[-1.0, -0.2 * sgn, -0.2 * sgn * G]], rtol=1e-14)


def test_sliding_phase_with_a_rotor_carries_its_vertical_inertia():
    """With a rotor the mass row of a sliding machine isolator gains mu sgn n (n = r_y^T M^R on q)."""
    parts = build_parts(load_config())
    sys_ = assemble(parts, "rotor-rfbi-structure", 100.0)
    assert np.abs(sys_.normal).max() > 0
    mu = parts.isolators["machine"].mu
    stick, slide = sys_.phase((STICK,)), sys_.phase((SLIP_NEG,))
    f = slide.free
    r = int(np.nonzero(f == sys_.layout.s_R)[0][0])
    expected = sys_.M[np.ix_(f, f)].copy()
    expected[r] -= mu * sys_.normal[f]
    np.testing.assert_allclose(slide.M, expected, rtol=1e-14, atol=0)
    assert not np.allclose(slide.M, slide.M.T)  # the friction term makes it non-symmetric
    assert sys_.layout.s_R not in stick.free and len(stick.free) == len(f) - 1


def test_dissipated_power_is_mu_n_abs_v_while_slipping(iso):
    v = np.array([0.1, 0.5, 2.0])
    normal = np.array([900.0, 1000.0, 1100.0])
    np.testing.assert_allclose(iso.dissipated_power(SLIP_POS, v, normal), MU * normal * np.abs(v), rtol=1e-15)
    np.testing.assert_allclose(iso.dissipated_power(SLIP_NEG, -v, normal), MU * normal * np.abs(v), rtol=1e-15)
    assert iso.dissipated_power(STICK, v, normal) is None
    assert iso.dissipated_power(FREE, v, normal) is None
