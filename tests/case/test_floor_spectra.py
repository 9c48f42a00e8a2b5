"""Floor response spectra of a run (rfbi_cli/case/floor_spectra.py) against independent solutions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.floor_spectra import floor_spectra
from rfbi_cli.case.simulate import run_case
from rfbi_cli.config import load_config
from rfbi_cli.config.schema import Spectra
from rfbi_cli.units import G

SDOF = """\
machine: {type: rigid}
building: {storeys: 1, period: 0.5, damping: 0.04}
excitation:
  horizontal: {record: null, harmonic: {amplitude: 2.0, frequency: 1.5}}
  vertical: null
  duration: 4.0
"""


def _oscillator_peak(t: np.ndarray, acc: np.ndarray, period: float, zeta: float) -> float:
    """max |x| of x'' + 2 zeta w x' + w^2 x = -acc(t), by solve_ivp (DOP853), with the input
    ramped to zero over one last interval and the free vibration after it followed."""
    w = 2 * np.pi / period
    h = t[-1] - t[-2]
    tt = np.append(t, [t[-1] + h, t[-1] + h + 3 * period])
    aa = np.append(acc, [0.0, 0.0])

    def rhs(s, y):
        return [y[1], -2 * zeta * w * y[1] - w * w * y[0] - np.interp(s, tt, aa)]

    sol = solve_ivp(rhs, (tt[0], tt[-1]), [0.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-13,
                    max_step=min(h, period / 50), dense_output=True)
    grid = np.linspace(tt[0], tt[-1], 200_001)
    return float(np.max(np.abs(sol.sol(grid)[0])))


def test_floor_spectrum_of_a_linear_sdof_building_under_harmonic_input_matches_an_independent_solve(tmp_path):
    """One storey, fixed base, rigid machine on the floor: the floor's absolute acceleration
    solved here (solve_ivp on the SDOF building), then each oscillator on it."""
    (tmp_path / "sdof.yaml").write_text(SDOF)
    cfg = load_config([tmp_path / "sdof.yaml"])
    exc = make_excitation(cfg)
    case = run_case(cfg, ["fixed"], history=True, excitation=exc)[0]
    periods, zeta = [0.1, 0.5, 1.0], 0.05
    spec = Spectra(periods=periods, damping=[zeta], locations=["ground", "floor", "floor_1"])
    fs = floor_spectra(case.result.history, exc, spec)
    parts = case.system.parts
    mass = float(parts.building.floor_masses[0] + parts.machine_mass + parts.machine_mat_mass)
    k = float(parts.building.stiffness_matrix[0, 0])
    c = float(parts.building.damping_matrix[0, 0])
    t, ag = exc.t, exc.ax

    def building(s, y):
        return [y[1], -(c * y[1] + k * y[0]) / mass - np.interp(s, t, ag)]

    sol = solve_ivp(building, (t[0], t[-1]), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-14,
                    max_step=float(np.min(np.diff(t))), t_eval=t)
    floor_acc = -(c * sol.y[1] + k * sol.y[0]) / mass  # absolute: u'' + a_g
    for j, T in enumerate(periods):
        w2 = (2 * np.pi / T) ** 2
        ref_floor = w2 * _oscillator_peak(t, floor_acc, T, zeta) / G
        assert fs.sa_g[1, 0, j] == pytest.approx(ref_floor, rel=2e-4), T
    np.testing.assert_array_equal(fs.sa_g[1], fs.sa_g[2])  # floor N is floor 1 here
    # the building (loaded period about 0.7 s, near the input's 0.67 s) amplifies the input
    loaded = 2 * np.pi / np.sqrt(k / mass)
    assert 0.6 < loaded < 0.8 and fs.sa_g[1, 0, 1] > 3 * fs.sa_g[0, 0, 1]


@pytest.fixture(scope="module")
def paper_runs():
    cfg = load_config(["configs/paper.yaml"], ["excitation.duration=4.0"])
    exc = make_excitation(cfg)
    return cfg, exc, run_case(cfg, ["fixed", "rotor-structure-rfbi", "rotor-rfbi-structure"], history=True,
                              excitation=exc)


def test_spectrum_at_a_very_short_period_is_the_peak_absolute_acceleration(paper_runs):
    """ZPA: Sa(T -> 0) of the floor equals the run's (refined) peak floor acceleration; T = 0
    is the largest sampled value, below it by less than the sampling misses. (Where the
    floor carries the machine's isolator its acceleration jumps at a stick or a slip, and a
    stiff oscillator overshoots a jump: not a case for this limit.)"""
    _, exc, cases = paper_runs
    spec = Spectra(periods=[0.0, 0.002], damping=[0.05], locations=["ground", "floor"])
    for case in cases[:2]:  # fixed, rotor-structure-rfbi
        fs = floor_spectra(case.result.history, exc, spec)
        peak = case.row["peak_floor_acc_g"]
        assert fs.sa_g[1, 0, 1] == pytest.approx(peak, rel=1e-3), case.configuration
        assert peak * (1 - 1e-4) <= fs.sa_g[1, 0, 0] * (1 + 1e-4) + 1e-3 * peak
        assert fs.sa_g[1, 0, 0] <= peak * (1 + 1e-12)
        assert fs.sa_g[0, 0, 0] == pytest.approx(np.max(np.abs(exc.ax)) / G, rel=1e-12)


def test_mat_spectrum_is_the_floor_spectrum_without_a_machine_isolator(paper_runs):
    _, exc, cases = paper_runs
    spec = Spectra(periods="0.05:3:12", damping=[0.02, 0.05], locations=["floor", "mat"])
    by = {c.configuration: floor_spectra(c.result.history, exc, spec).sa_g for c in cases}
    for conf in ("fixed", "rotor-structure-rfbi"):  # the mat is held to floor N
        np.testing.assert_allclose(by[conf][1], by[conf][0], rtol=1e-12, atol=0)
    assert not np.allclose(by["rotor-rfbi-structure"][1], by["rotor-rfbi-structure"][0], rtol=1e-2)


def test_floor_spectra_converge_with_a_finer_output_step():
    """The history is sampled at solver.substeps points per input interval (exact values);
    between them the spectrum takes it as linear. 10 (the default) against 20 and 40."""
    spec = Spectra(periods="0.03:3:15", damping=[0.05], locations=["floor", "mat"])
    sa = {}
    for sub in (10, 20, 40):
        cfg = load_config(["configs/paper.yaml"], ["excitation.duration=4.0", f"solver.substeps={sub}"])
        exc = make_excitation(cfg)
        case = run_case(cfg, ["rotor-rfbi-structure-rfbi"], history=True, excitation=exc)[0]
        sa[sub] = floor_spectra(case.result.history, exc, spec).sa_g
    err10 = np.max(np.abs(sa[10] / sa[40] - 1))
    err20 = np.max(np.abs(sa[20] / sa[40] - 1))
    assert err10 < 5e-3 and err20 < 0.6 * err10, (err10, err20)
