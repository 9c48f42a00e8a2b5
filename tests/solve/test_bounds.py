"""Guarantees between samples: the interpolation bound, the bounded searches, and runs
whose events and peaks no longer depend on the sampling step (issue 12)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.units import rpm_to_rad_s as speed_rad_s
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.simulate import coupled_system, solver_options
from rfbi_cli.config import load_config
from rfbi_cli.model.system import assemble
from rfbi_cli.solve.exact import Exact
from rfbi_cli.solve.exact.bounds import weights
from rfbi_cli.solve.exact.modal import ModalPhase
from rfbi_cli.solve.kernels import first_negative, peak_search

#: Guaranteed peaks: relative error target, and the slips' absolute one [m].
GUARANTEED = ("disk_acc", "machine_floor_acc", "journal_0", "drift_1")
SLIPS = ("slip_machine", "slip_building")


def solve(sets, configuration, **opts):
    """One run the way ``rfbi run`` makes it (the reduced rotor basis unless ``solver.rotor_modes=full``)."""
    cfg = load_config(sets=sets)
    system = coupled_system(build_parts(cfg), configuration, speed_rad_s(cfg.machine.speed_rpm), cfg.solver.rotor_modes)
    return Exact(replace(solver_options(cfg), **opts)).solve(system, make_excitation(cfg, None))


@pytest.mark.parametrize("key", [(0,), (1,), (-1,)])
def test_interpolation_bound_covers_every_output_on_a_dense_grid(key):
    """|g - straight line through its ends| <= B for every output, from random states and inputs."""
    cfg = load_config()
    system = assemble(build_parts(cfg), "rotor-rfbi-structure", speed_rad_s(cfg.machine.speed_rpm))
    m = ModalPhase.build(system, key)
    rng = np.random.default_rng(7)
    for trial in range(3):
        eta0 = m.Vinv @ (rng.normal(size=len(m.lam)) * 1e-3)
        u0, s = np.array([*rng.normal(size=2), 1.0]), np.array([*rng.normal(size=2) * 30, 0.0])
        b0, b1 = m.Bm @ u0, m.Bm @ s
        for a, d in [(0.0, 1e-3), (0.0037, 1e-4), (0.001, 1e-2)]:
            tt = np.linspace(a, a + d, 4001)
            Y = (m.Cm @ m.eta_at(eta0, b0, b1, tt)).real + m.Du @ (u0[:, None] + s[:, None] * tt[None, :])
            line = Y[:, :1] + (Y[:, -1:] - Y[:, :1]) * ((tt - a) / d)[None, :]
            err = np.abs(Y - line).max(axis=1)
            ea = m.eta_at(eta0, b0, b1, a)[m.red, 0]
            W = weights(m.lam[m.red], ea[:, None], b0[m.red], b1[m.red], np.array([a]), np.array([d]))
            B = (np.abs(m.Cm_red) @ W)[:, 0]
            assert np.all(err <= B * (1 + 1e-9) + 1e-13 * np.abs(Y).max(axis=1)), (key, a, d)


def one_mode(lam, amp, const):
    """Arguments of the kernels for g(tau) = const + Re(amp e^{lam tau}) as one reduced mode."""
    lam_a = np.array([lam])
    e0 = np.array([amp + 0j])
    zero = np.zeros(1, dtype=complex)
    sm = np.ones(1, dtype=complex)
    su = np.array([0.0, 0.0, 0.0])
    return lam_a, e0, zero, zero, sm, su, float(const), np.array([0.0, 0.0, 1.0]), np.zeros(3)


def test_first_negative_finds_a_dip_between_two_positive_samples():
    """A lightly damped 2 kHz mode over a constant dips below zero for a few microseconds
    at one crest between two positive samples 1 ms apart."""
    lam = -20.0 + 2j * np.pi * 2000.0
    lam_a, e0, c0, c1, sm, su, so, u0, slope = one_mode(lam, 1.0, 0.985)

    def g(t):
        return so + (np.exp(lam * t) * e0[0]).real

    ga, gb = g(0.0004), g(0.0014)
    assert ga > 0 and gb > 0
    found, lo, hi = first_negative(0.0004, 0.0014, ga, gb, lam_a, e0, c0, c1, sm, su, so,
                                   np.abs(sm), u0, slope, 1e-13, 0.0)
    tt = np.linspace(0.0004, 0.0014, 200001)
    first = tt[np.argmax(g(tt) < 0)]
    assert g(tt).min() < 0 and np.mean(g(tt) < 0) < 0.01  # a short dip
    assert found and g(lo) >= 0 > g(hi)
    assert lo - 1e-8 <= first <= hi + 1e-8
    # no dip: the same mode over a constant a hair above its amplitude there
    so2 = 0.9855
    assert (so2 + (np.exp(lam * tt)).real).min() > 0
    found, _, _ = first_negative(0.0004, 0.0014, so2 - so + ga, so2 - so + gb, lam_a, e0, c0, c1, sm, su, so2,
                                 np.abs(sm), u0, slope, 1e-13, 0.0)
    assert not found


def flat_start(k, amp, lam, const):
    """Kernel arguments for ``g(s) = k s^2 + Re(amp (e^{lam s} - 1)) - Re(amp lam) s``: zero
    value and slope at the start (a slip that begins at the friction limit), ``g''(0) = 2k +
    Re(amp lam^2)``; a zero mode carries the polynomial part, ``const`` the offset."""
    lam_a = np.array([0j, lam])
    e0 = np.array([-const - amp.real + 0j, amp])
    c0 = np.array([-(amp * lam).real + 0j, 0j])
    c1 = np.array([2.0 * k + 0j, 0j])
    sm = np.ones(2, dtype=complex)

    def g(t):
        return k * t * t + (amp * (np.exp(lam * t) - 1.0)).real - (amp * lam).real * t

    return (lam_a, e0, c0, c1, sm, np.zeros(3), float(const), np.abs(sm), np.array([0.0, 0.0, 1.0]),
            np.zeros(3)), g


def test_first_negative_from_a_flat_start_against_a_dense_grid():
    """Functions that start at zero with zero slope (the cubic minorant's case: g'' and a
    bound of the third derivative prune the pieces at the start): a sign change the dense
    grid sees is found, bracketed around its first negative sample, and none is reported
    where the grid sees none, over random mixtures of a slow parabola and a lightly damped
    fast mode."""
    rng = np.random.default_rng(12)
    d, xtol = 1e-3, 1e-12
    tt = np.linspace(0.0, d, 200001)
    seen = {"found": 0, "none": 0}
    # first, g'' > 0 at the start from the fast mode itself and a dip one period later (the
    # damping's share of the slope): a cubic bound too small would prune it
    cases = [(-100.0 + 2j * np.pi * f, -0.1 + 0j, 0.0, 0.3) for f in (1100.0, 1500.0, 2500.0, 3300.0)]
    for trial in range(150):
        f = rng.uniform(300.0, 3000.0)
        amp = 10.0 ** rng.uniform(-4, 0) * np.exp(2j * np.pi * rng.uniform())
        k = rng.choice([-1.0, 1.0, 1.0]) * 10.0 ** rng.uniform(2, 8)
        cases.append((-rng.uniform(5.0, 200.0) + 2j * np.pi * f, amp, k, rng.uniform(-1.0, 1.0)))
    for trial, (lam, amp, k, const) in enumerate(cases):
        args, g = flat_start(k, amp, lam, const)
        y = g(tt)
        scale = np.abs(y).max() + abs(amp)
        e0 = args[1]
        ends = abs(const) + np.abs(e0).sum() + abs(e0[0] + args[2][0] * d + k * d * d) + abs(amp * np.exp(lam * d))
        noise = 2 * 64 * 2.2e-16 * ends  # twice the rounding first_negative allows (its terms at both ends)
        beyond = tt > 1e-9
        if -1e-9 * scale < y[beyond].min() < 0.0:
            continue  # too close to zero for the grid to decide
        found, lo, hi = first_negative(0.0, d, 0.0, float(g(d)), *args, xtol, 0.0)
        if y[beyond].min() >= 0.0:
            assert not found, trial
            seen["none"] += 1
        else:
            first = tt[beyond][np.argmax(y[beyond] < -noise)]  # the first sample beyond the rounding
            assert found and g(hi) < 0.0 <= g(lo) + noise, trial
            assert lo - 5e-9 <= first, (trial, lo, first)  # nothing clearly negative before the bracket
            after = (tt >= lo) & (y < 0.0)
            assert tt[np.argmax(after)] <= hi + 5e-9, (trial, lo, hi)  # its sign change is inside
            seen["found"] += 1
    assert seen["found"] > 20 and seen["none"] > 20, seen


def test_peak_search_finds_the_crest_between_samples():
    """The maximum of |Re(e^{lam t})| on a sub-interval holding one crest, to the tolerance."""
    lam = -30.0 + 2j * np.pi * 1500.0
    lam_a, e0, c0, c1, sm, su, so, u0, slope = one_mode(lam, 1.0, 0.0)
    lo, hi = 0.0011, 0.0021
    tt = np.linspace(lo, hi, 400001)
    want = np.abs((np.exp(lam * tt)).real).max()
    ends = max(abs(np.exp(lam * lo).real), abs(np.exp(lam * hi).real))
    assert ends < 0.99 * want
    best, t_best = peak_search(lo, hi, lam_a, e0, c0, c1, sm[None, :], np.zeros((1, 3)), np.zeros(1), u0, slope,
                               0.0, -1.0, 1e-9, 0.0)
    assert best == pytest.approx(want, rel=2e-9)
    assert lo <= t_best <= hi


def test_default_case_finds_every_event_of_the_fine_grid():
    """rotor-rfbi-structure at the defaults: 199 events, as the 16x finer sub-grid and Newmark
    found (the 1 ms sampling found 197), and its peaks within 0.05% of that fine grid, at 10
    check points per input interval and at the default 2."""
    # the sampling code path before issue 12 at substeps 160 (160 and 640 agree to 1e-6)
    fine = {"disk_acc": 3.734583314437892, "machine_floor_acc": 6.622493982806469,
            "journal_0": 1.7169409506238494e-05, "slip_machine": 0.04772566311117801,
            "drift_1": 0.0028469711803113663}
    runs = [solve([], "rotor-rfbi-structure", check_points=n) for n in (10, 2)]
    for r in runs:
        assert r.status == "ok" and r.events == 199
        for name, v in fine.items():
            assert r.peaks[name][0] == pytest.approx(v, rel=5e-4), name
    for name in fine:
        assert runs[1].peaks[name][0] == pytest.approx(runs[0].peaks[name][0], rel=1e-8), name


def check_sampling_independent(sets, configuration, points):
    """Runs at each number of ``check_points`` per input interval: the same events,
    transitions and guaranteed peaks."""
    runs = [solve(sets, configuration, check_points=n) for n in points]
    ref = runs[-1]
    for r in runs[:-1]:
        assert r.status == ref.status == "ok"
        assert r.events == ref.events
        assert {k: c.total for k, c in r.transitions.items()} == {k: c.total for k, c in ref.transitions.items()}
        for name in GUARANTEED:
            assert r.peaks[name][0] == pytest.approx(ref.peaks[name][0], rel=1e-7), name
        for name in SLIPS:
            assert abs(r.peaks[name][0] - ref.peaks[name][0]) <= 1e-9, name
        assert r.min_normal == pytest.approx(ref.min_normal, rel=1e-8)


def test_the_least_normal_force_is_bounded_between_samples():
    """The least normal force of each isolator is searched between samples like a peak: at
    one check point per input interval (10 ms) it is at or below every value of a dense
    exact history (200 points per interval, the numpy path's own samples), and within the
    tolerance of its least. Sampled only, as before, the machine's in rotor-rfbi-structure
    (its least between two of the coarse samples) stayed 5.8e-4 above it."""
    sets = ["excitation.duration=3"]
    for configuration in ("rotor-rfbi-structure", "rotor-rfbi-structure-rfbi"):
        coarse = solve(sets, configuration, check_points=1)
        dense = solve(sets, configuration, substeps=200, history=True)
        assert coarse.events == dense.events > 5
        for name, n_min in coarse.min_normal.items():
            sampled = float(np.min(dense.history[f"normal_{name}"]))
            assert n_min <= sampled * (1 + 1e-9), (configuration, name)
            assert n_min >= sampled * (1 - 1e-6), (configuration, name)
            assert dense.min_normal[name] == pytest.approx(n_min, rel=1e-9), (configuration, name)


def test_worst_friction_run_does_not_depend_on_the_sampling_step():
    """The friction study's worst-sampled run (its peak from bearing modes ringing after the
    stick-slip events): 3, 10 and 40 points per input interval, the same events and peaks."""
    sets = ["building.period=1.85", "isolators.machine.mu=0.05", "isolators.building.mu=0.05",
            "excitation.duration=4"]
    check_sampling_independent(sets, "rotor-rfbi-structure-rfbi", (3, 10, 40))


@pytest.mark.slow
@pytest.mark.parametrize("period,mu", [(1.85, 0.05), (1.0, 0.01), (0.4, 0.1), (1.5, 0.05), (0.2, 0.2)])
def test_friction_runs_do_not_depend_on_the_sampling_step(period, mu):
    sets = [f"building.period={period}", f"isolators.machine.mu={mu}", f"isolators.building.mu={mu}"]
    for configuration in ("rotor-rfbi-structure", "rotor-rfbi-structure-rfbi"):
        check_sampling_independent(sets, configuration, (4, 10, 40))


def test_a_slip_starting_at_the_friction_limit_does_not_chatter():
    """The flexible shaft (EI/100) on the full rotor model, T_s 0.15 s, mu 0.20: its
    eigenvectors are ill-conditioned enough that a slip entered at the friction limit has,
    in its modes, a velocity of -1e-13 m/s. Counted as a sign change it ended the slip at
    once, the next instant slipped again, and the run failed as chattering at 5.506 s.
    Within the phase's representation error it is rounding: the run goes on, and every
    event changes a phase (events = transitions)."""
    sets = ["solver.rotor_modes=full", "machine.shaft.ei_scale=0.01", "building.period=0.15",
            "isolators.machine.mu=0.2", "isolators.building.mu=0.2", "excitation.duration=6"]
    r = solve(sets, "rotor-rfbi-structure")
    assert r.status == "ok", r.message
    assert r.events == sum(c.total for c in r.transitions.values())
    assert r.t_end == pytest.approx(6.0)


def test_of_two_overlapping_brackets_the_earlier_root_is_the_event():
    """T_s 0.4 s, mu 0.1, both isolators: in one 2.5 ms sub-interval (4 check points) the
    building's stick limit is crossed at 1.80911 s and the machine's at 1.80930 s. Their
    brackets overlap; choosing the narrower one took the machine's event first and lost the
    building's (148 events against 149 at 40). The earlier root decides."""
    sets = ["solver.rotor_modes=full", "building.period=0.4", "isolators.machine.mu=0.1",
            "isolators.building.mu=0.1", "excitation.duration=2.2"]
    check_sampling_independent(sets, "rotor-rfbi-structure-rfbi", (4, 40))


def event_sequence(monkeypatch, sets, configuration, compiled):
    """A run and its events in order: (time, phases before, switching row, phases after),
    as the run records them (``ExactRun.log_events``: the numpy path at
    :meth:`~rfbi_cli.solve.exact.events.EventHandling.after_event`, the compiled event
    path in its loop)."""
    from rfbi_cli.solve.exact import ExactRun

    seen = []
    original = ExactRun._finish

    def spy(self):
        seen.extend(self.event_log)
        return original(self)

    monkeypatch.setattr(ExactRun, "_finish", spy)
    monkeypatch.setattr(ExactRun, "log_events", 100000)
    res = solve(sets, configuration, compiled=compiled)
    monkeypatch.undo()
    return res, seen


@pytest.mark.parametrize("sets,configuration,n_events", [
    # the default case: two of its short slips lie between samples (the bounds find them)
    ([], "rotor-rfbi-structure", 199),
    # the friction study's run with the most events
    (["building.period=0.1", "isolators.machine.mu=0.05", "isolators.building.mu=0.05"],
     "rotor-rfbi-structure-rfbi", 487),
])
def test_compiled_event_path_equals_the_python_one_event_by_event(monkeypatch, sets, configuration, n_events):
    """The compiled event path (the event located in the kernel, its left limit, the phases
    resolved and the new one entered in compiled code) against the numpy path: the same
    events in the same order, each between the same phases by the same switching function
    at the same time (to the location tolerance), and the same peaks to 1e-9."""
    fast, ev_fast = event_sequence(monkeypatch, sets, configuration, True)
    slow, ev_slow = event_sequence(monkeypatch, sets, configuration, False)
    assert fast.status == slow.status == "ok"
    assert len(ev_fast) == len(ev_slow) == fast.events == slow.events == n_events
    assert [e[1:] for e in ev_fast] == [e[1:] for e in ev_slow]
    # the two paths round the closed form differently: near a slip's end the velocity's zero is
    # flat and its time moves by up to 2e-10 s (of a 20 s run)
    assert np.allclose([e[0] for e in ev_fast], [e[0] for e in ev_slow], rtol=0.0, atol=1e-9)
    for name, (v, _) in slow.peaks.items():
        assert fast.peaks[name][0] == pytest.approx(v, rel=1e-9, abs=1e-15), name
    assert slow.min_normal == pytest.approx(fast.min_normal, rel=1e-9)
