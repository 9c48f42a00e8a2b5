"""Runs far off the model's range (1 or 100 rpm: fluid-film bearings unstable at once) stop
as ``diverged``, silently (no numpy RuntimeWarning), with the peaks reached *up to* the
divergence: the journals within their limit, every peak finite and moderate."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.units import rpm_to_rad_s
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.config import load_config
from rfbi_cli.model.system import assemble
from rfbi_cli.solve import SolverOptions
from rfbi_cli.solve.base import PeakTracker
from rfbi_cli.solve.exact import Exact
from rfbi_cli.solve.newmark import Newmark

from ..conftest import run_cli


def _solve(method, rpm: float, **opts):
    cfg = load_config(sets=[f"machine.speed_rpm={rpm}", "excitation.duration=4"])
    system = assemble(build_parts(cfg), "rotor-rfbi-structure", rpm_to_rad_s(rpm))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning fails the test
        return method(SolverOptions(**opts)).solve(system, make_excitation(cfg)), system


@pytest.mark.parametrize("method,opts,rpm", [
    (Newmark, {}, 1.0), (Newmark, {}, 100.0), (Exact, {"compiled": False}, 1.0),
    # the numpy path at 100 rpm takes 30-40 s before it diverges (its Python event loop);
    # the compiled path at 100 rpm is the next test's
    pytest.param(Exact, {"compiled": False}, 100.0, marks=pytest.mark.slow)])
def test_a_run_far_off_range_diverges_with_the_peaks_before_it(method, opts, rpm):
    res, system = _solve(method, rpm, **opts)
    assert res.status == "diverged", res.message
    limit = 100 * max(b.clearance for b in system.parts.rotor.bearings if b.clearance)
    for name, (value, _) in res.peaks.items():
        assert np.isfinite(value), name
        if name.startswith("journal_") and name.count("_") == 1:  # the orbit radius
            assert value <= np.sqrt(2) * limit, (name, value)
        elif name.startswith("journal_"):
            assert value <= limit, (name, value)


@pytest.mark.parametrize("rpm", [1.0, 100.0])
def test_the_compiled_exact_run_reports_peaks_before_the_divergence(rpm):
    """The compiled loop tests the limits at every sample before it takes it into the peaks."""
    res, system = _solve(Exact, rpm)
    assert res.status == "diverged"
    limit = 100 * max(b.clearance for b in system.parts.rotor.bearings if b.clearance)
    assert all(v <= np.sqrt(2) * limit for n, (v, _) in res.peaks.items() if n.startswith("journal_"))


def test_the_cli_prints_no_runtime_warning_for_a_diverging_case():
    proc = run_cli("run", "--set", "machine.speed_rpm=1", "--set", "excitation.duration=2",
                   "--configuration", "rotor-rfbi-structure")
    assert "diverged" in proc.stdout, proc.stdout
    assert "RuntimeWarning" not in proc.stderr and "Warning" not in proc.stderr, proc.stderr


def test_the_tracker_keeps_the_samples_before_the_first_beyond_the_limits():
    tr = PeakTracker(["journal_0_x", "journal_0_y", "acc"], limits=[(0, 1, 1.0)])
    t = np.arange(5.0)
    Y = np.array([[0.1, 0.5, 2.0, 0.1, 0.1],   # beyond the limit at t = 2
                  [0.0, 0.2, 0.0, 0.0, 0.0],
                  [1.0, 3.0, 1e269, 7.0, 0.0]])
    tr.update(t, Y)
    peaks = tr.as_dict()
    assert peaks["acc"] == (3.0, 1.0) and peaks["journal_0_x"] == (0.5, 1.0)
    assert peaks["journal_0"][0] == pytest.approx(np.hypot(0.5, 0.2))
    tr.update(t, np.zeros((3, 5)) + 0.01)  # nothing after the divergence counts
    tr.offer(2, 9.0, 50.0)
    assert tr.as_dict()["acc"] == (3.0, 1.0)
    nan = PeakTracker(["acc"], limits=[]).peak  # without limits: as before
    assert nan.tolist() == [0.0]
