"""The exact solver's event path in compiled code (solve/event_kernels.py, exact/event_loop.py)
against the numpy path it replaces: the same events, transitions, statuses and peaks."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.simulate import coupled_system, solver_options
from rfbi_cli.config import load_config
from rfbi_cli.model.isolators import ISOLATOR_TYPES
from rfbi_cli.model.isolators.base import compiled_law
from rfbi_cli.solve.base import Excitation
from rfbi_cli.solve.exact import Exact, ExactRun
from rfbi_cli.solve.exact import event_loop
from rfbi_cli.units import rpm_to_rad_s as speed_rad_s

from .test_bounds import event_sequence

CONFIGURATIONS = ("rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi")


def run(sets, configuration, monkeypatch, path, excitation=None, **opts):
    """One run on ``path``: ``loop`` (the compiled event path), ``events`` (compiled
    sampling, events in Python) or ``numpy``; returns the result and whether the loop ran."""
    cfg = load_config(sets=sets)
    system = coupled_system(build_parts(cfg), configuration, speed_rad_s(cfg.machine.speed_rpm), cfg.solver.rotor_modes)
    exc = excitation if excitation is not None else make_excitation(cfg, None)
    used = []
    original = event_loop.EventLoop.__init__

    def spy(self, *a, **k):
        used.append(True)
        original(self, *a, **k)

    monkeypatch.setattr(event_loop.EventLoop, "__init__", spy)
    monkeypatch.setattr(ExactRun, "event_loop", path == "loop")
    res = Exact(replace(solver_options(cfg), compiled=path != "numpy", **opts)).solve(system, exc)
    monkeypatch.undo()
    return res, bool(used)


def assert_same(fast, slow, rel=1e-8):
    """Statuses, event, step and transition counts identical; every peak within ``rel``."""
    assert fast.status == slow.status
    assert fast.events == slow.events
    assert fast.steps == slow.steps
    for name, c in slow.transitions.items():
        f = fast.transitions[name]
        assert (f.stick_to_slip, f.slip_to_stick, f.reversals, f.uplifts) == \
            (c.stick_to_slip, c.slip_to_stick, c.reversals, c.uplifts), name
    for name, (v, _) in slow.peaks.items():
        assert fast.peaks[name][0] == pytest.approx(v, rel=rel, abs=1e-15), name
    assert fast.min_normal == pytest.approx(slow.min_normal, rel=1e-9)
    assert fast.t_end == pytest.approx(slow.t_end, abs=1e-9)


def test_every_rfbi_law_type_declares_the_compiled_law_and_lead_rubber_does_not():
    """The support flag of the isolator interface: the RFBI's Coulomb law (and the types that
    share it) run on the compiled event path; the series-slider laws (declaring none, or
    None) fall back."""
    for name in ("rfbi", "pure_friction", "friction_pendulum", "lrb"):
        assert compiled_law(ISOLATOR_TYPES[name]) == event_loop.COULOMB_LAW, name
    for name in ("lead_rubber", "edf"):
        assert compiled_law(ISOLATOR_TYPES[name]) is None, name


def test_the_compiled_event_path_equals_the_numpy_one_on_a_short_friction_grid(monkeypatch):
    """A few friction-study points over 6 s (stick-slip in both isolators, reversals): the
    compiled event path against the numpy reference."""
    n = 0
    for period, mu in [(0.1, 0.05), (1.0, 0.01), (1.85, 0.05)]:
        sets = [f"building.period={period}", f"isolators.machine.mu={mu}", f"isolators.building.mu={mu}",
                "excitation.duration=6"]
        for configuration in CONFIGURATIONS:
            fast, used = run(sets, configuration, monkeypatch, "loop")
            slow, _ = run(sets, configuration, monkeypatch, "numpy")
            assert used
            assert_same(fast, slow)
            n += fast.events
    assert n > 200


@pytest.mark.slow
def test_the_compiled_event_path_equals_the_numpy_one_on_a_reduced_friction_study(monkeypatch):
    """The friction study (studies/friction.yaml: 20 s of El Centro) on a reduced grid of
    its building periods and friction coefficients, every configuration with an isolator:
    the same statuses, event, step and transition counts, every peak within 1e-8."""
    for period in (0.1, 0.45, 1.0, 1.85):
        for mu in (0.01, 0.05, 0.2):
            sets = [f"building.period={period}", f"isolators.machine.mu={mu}", f"isolators.building.mu={mu}"]
            for configuration in CONFIGURATIONS:
                fast, used = run(sets, configuration, monkeypatch, "loop")
                slow, _ = run(sets, configuration, monkeypatch, "numpy")
                assert used
                assert_same(fast, slow)


def test_a_full_candidate_store_and_entry_table_are_emptied_without_changing_anything(monkeypatch):
    """The loop returns to have its candidates turned into segments when its store or its
    table of phase entries is full (here after every event): bit-identical results."""
    sets = ["building.period=0.1", "isolators.machine.mu=0.05", "isolators.building.mu=0.05", "excitation.duration=4"]
    base, _ = run(sets, "rotor-rfbi-structure-rfbi", monkeypatch, "loop")
    monkeypatch.setattr(event_loop.EventLoop, "store_factor", 1)
    monkeypatch.setattr(event_loop.EventLoop, "entries", 3)
    small, used = run(sets, "rotor-rfbi-structure-rfbi", monkeypatch, "loop")
    assert used and base.events > 50
    assert small.peaks == base.peaks and small.events == base.events and small.steps == base.steps


def test_an_input_interval_of_another_length_is_taken_by_the_python_path_in_between(monkeypatch):
    """A record whose step changes half way: the loop hands the intervals of the other
    length to the Python path and takes the run back after them (the state handed both
    ways), and the result is the numpy path's."""
    cfg = load_config(sets=["isolators.machine.mu=0.05", "isolators.building.mu=0.05", "excitation.duration=4"])
    exc = make_excitation(cfg, None)
    t_half = exc.t[len(exc.t) // 2]
    fine = np.arange(t_half, exc.t[-1] + 1e-12, (exc.t[1] - exc.t[0]) / 2)
    t = np.concatenate([exc.t[exc.t < t_half], fine])
    irregular = Excitation(t, np.interp(t, exc.t, exc.ax), np.interp(t, exc.t, exc.ay), "irregular")
    fast, used = run([], "rotor-rfbi-structure-rfbi", monkeypatch, "loop", excitation=irregular)
    slow, _ = run([], "rotor-rfbi-structure-rfbi", monkeypatch, "numpy", excitation=irregular)
    assert used and fast.events > 20
    assert_same(fast, slow)


def test_a_lead_rubber_isolator_falls_back_to_the_python_event_path(monkeypatch):
    """An isolator whose law is not compiled: the run does not use the compiled event path,
    and it agrees with the numpy path as before."""
    sets = ["isolators.machine.type=lead_rubber", "isolators.machine.period=1.2649",
            "isolators.machine.yield_ratio=0.05",
            "excitation.duration=4"]
    fast, used = run(sets, "rotor-rfbi-structure-rfbi", monkeypatch, "loop")
    slow, _ = run(sets, "rotor-rfbi-structure-rfbi", monkeypatch, "numpy")
    assert not used
    assert fast.events == slow.events > 5
    for name, (v, _) in slow.peaks.items():
        assert fast.peaks[name][0] == pytest.approx(v, rel=1e-8, abs=1e-15), name


def test_phases_are_decomposed_only_when_entered(monkeypatch):
    """The loop returns for a decomposition only of a phase it enters: phases only tried at
    an event (their force rows packed) are never diagonalised."""
    from rfbi_cli.solve.exact.modal import ModalPhase

    built = []
    original = ModalPhase._decompose.__func__

    def spy(cls, system, key, ph):
        built.append(key)
        return original(cls, system, key, ph)

    monkeypatch.setattr(ModalPhase, "_decompose", classmethod(spy))
    res, log = event_sequence(monkeypatch, ["isolators.machine.mu=0.05", "isolators.building.mu=0.05",
                                            "excitation.duration=6"], "rotor-rfbi-structure-rfbi", True)
    entered = {(0, 0)} | {after for _, _, _, after in log}
    assert len(log) == res.events > 20
    assert set(built) == entered and len(built) == len(entered)


def test_the_cached_march_is_dropped_when_kernels_py_changes(monkeypatch, tmp_path):
    """numba keys march's cache by its own file, yet march compiles kernels.advance into
    itself: a changed kernels.py (its digest beside the cache) drops the cached march
    once; an unchanged one keeps it."""
    from rfbi_cli.solve import event_kernels

    flushed = []

    class FakeCache:
        cache_path = str(tmp_path)

        def flush(self):
            flushed.append(True)

    compiled = event_kernels._compiled_here()
    assert event_kernels.march in compiled and event_kernels.enter in compiled and len(compiled) >= 10
    for dispatcher in compiled:
        monkeypatch.setattr(dispatcher, "_cache", FakeCache())
    stamp = tmp_path / "event_kernels.kernels-digest"
    stamp.write_text("a digest of another kernels.py")
    event_kernels._flush_if_kernels_changed()
    assert flushed == [True] * len(compiled)  # every cached kernel of the module, not march alone
    current = stamp.read_text()
    assert current != "a digest of another kernels.py" and len(current) == 40
    event_kernels._flush_if_kernels_changed()
    assert flushed == [True] * len(compiled) and stamp.read_text() == current


def test_uplift_and_landing_resolve_alike_in_compiled_code_and_in_python(monkeypatch):
    """A vertical input beyond g lifts the block off and lands it again (the uplift and
    landing rules, the free phase): the compiled resolution as the Python one, on the same
    compiled sampling. (The numpy path's sampling locates one landing of this run a
    rounding apart, finds it marginal and lands 6e-5 s later: 29 events against 26, on
    main's compiled path as on this one.)"""
    sets = ["machine.type=rigid", "building.storeys=0", "isolators.machine.mu=0.2",
            "excitation.horizontal={harmonic: {amplitude: 3.0, frequency: 1.0}}",
            "excitation.vertical={harmonic: {amplitude: 12.0, frequency: 2.0}}", "excitation.duration=3.0"]
    fast, used = run(sets, "rotor-rfbi-structure", monkeypatch, "loop")
    slow, _ = run(sets, "rotor-rfbi-structure", monkeypatch, "events")
    assert used and fast.transitions["machine"].uplifts > 2
    assert_same(fast, slow)


@pytest.mark.parametrize("machine,building", [("rfbi", "friction_pendulum"), ("lrb", "rfbi")])
def test_the_other_coulomb_law_types_run_on_the_compiled_event_path_alike(monkeypatch, machine, building):
    """The friction pendulum and the laminated rubber bearing (which never switches) share
    the RFBI's law: the compiled event path, equal to the numpy one."""
    params = {"pure_friction": ["mu=0.05"], "friction_pendulum": ["period=2.5", "mu=0.05"],
              "lrb": ["period=2.0", "damping=0.05"], "rfbi": ["mu=0.05"]}
    sets = ["excitation.duration=5"]
    for site, kind in (("machine", machine), ("building", building)):
        sets += [f"isolators.{site}.type={kind}"] + [f"isolators.{site}.{p}" for p in params[kind]]
    fast, used = run(sets, "rotor-rfbi-structure-rfbi", monkeypatch, "loop")
    slow, _ = run(sets, "rotor-rfbi-structure-rfbi", monkeypatch, "numpy")
    assert used and fast.events > 10
    assert_same(fast, slow)


def test_a_pure_friction_run_leaves_the_compiled_event_path_and_equals_the_numpy_one(monkeypatch):
    """A slider without spring or damper has phases whose slip is integrated (docs/model.md):
    the compiled event path and sampling loop do not carry that integral, so such a run has
    its sliding phases sampled in Python (the compiled kernels for the rest): equal to numpy."""
    sets = ["excitation.duration=5", "isolators.machine.type=pure_friction", "isolators.machine.mu=0.05",
            "isolators.building.type=friction_pendulum", "isolators.building.period=2.5", "isolators.building.mu=0.05"]
    fast, used = run(sets, "rotor-rfbi-structure-rfbi", monkeypatch, "loop")
    slow, _ = run(sets, "rotor-rfbi-structure-rfbi", monkeypatch, "numpy")
    assert not used and fast.events > 10
    assert_same(fast, slow, rel=1e-9)
