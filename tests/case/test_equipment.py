"""Equipment demand beyond the heaviest disk: every disk's and every bearing's peaks."""

from __future__ import annotations

import numpy as np
import pytest

from rfbi_cli.case.simulate import run_case
from rfbi_cli.config import load_config
from rfbi_cli.outputs import COLUMNS, OUTPUT_NAMES, equipment_columns
from rfbi_cli.units import G

CONFS = ["fixed", "rotor-rfbi-structure-rfbi"]


def test_the_heaviest_disk_column_equals_the_peak_disk_acceleration():
    cfg = load_config(["configs/paper.yaml"], ["excitation.duration=3.0"])
    for case in run_case(cfg, CONFS):
        row = case.row
        assert row["peak_disk1_acc_m_s2"] == row["peak_disk_acc_m_s2"]
        assert row["peak_disk1_acc_g"] == row["peak_disk_acc_g"]
        assert row["peak_bearing1_journal_ratio"] == pytest.approx(row["peak_journal_ratio"], rel=1e-9) or \
            row["peak_bearing2_journal_ratio"] == pytest.approx(row["peak_journal_ratio"], rel=1e-9)
        assert max(row["peak_bearing1_journal_ratio"], row["peak_bearing2_journal_ratio"]) == row["peak_journal_ratio"]


def test_every_disk_has_its_peak_and_a_lighter_disk_is_not_the_heaviest(tmp_path):
    """Two disks of unequal mass on a stepped pump shaft: disk 2 is the heaviest, so the
    old column is disk 2's; each disk's peak (refined between samples, at the default
    substeps) is the largest of its own history sampled 8 times finer."""
    sets = ["excitation.duration=3.0", "excitation.taper=0.5", "machine.disks.1.mass=400.0"]
    cases = run_case(load_config(["configs/example-pump.yaml"], sets), CONFS)
    fine = run_case(load_config(["configs/example-pump.yaml"], sets + ["solver.substeps=80"]), CONFS, history=True)
    for case, ref in zip(cases, fine):
        row, h = case.row, ref.result.history
        assert row["peak_disk2_acc_m_s2"] == row["peak_disk_acc_m_s2"]
        for k in (1, 2):
            sampled = np.max(np.abs(h[f"disk_{k - 1}_acc"]))
            assert sampled * (1 - 1e-12) <= row[f"peak_disk{k}_acc_m_s2"] <= sampled * (1 + 1e-4), (k, case.configuration)
        assert row["peak_disk1_acc_g"] == row["peak_disk1_acc_m_s2"] / G
    # on the sliding machine the two impellers' peaks differ: each column is its own disk's
    assert abs(cases[1].row["peak_disk1_acc_m_s2"] / cases[1].row["peak_disk2_acc_m_s2"] - 1) > 0.03


def test_bearing_force_is_k_times_the_journal_displacement(tmp_path):
    """Linear bearings without damping, kxx != kyy, a stiffness scale: the force is
    scale * K x of the journal, computed here from the history of its displacement."""
    sets = ["excitation.duration=3.0", "excitation.taper=0.5", "machine.bearing_stiffness_scale=0.5",
            "solver.substeps=80"]  # a dense history: the peaks, located between samples, sit just above it
    for k in (0, 1):
        sets += [f"machine.bearings.{k}.cxx=0.0", f"machine.bearings.{k}.cyy=0.0",
                 f"machine.bearings.{k}.kxx={2.0e8 + k * 1e8}", f"machine.bearings.{k}.kyy={1.0e8}"]
    cfg = load_config(["configs/example-pump.yaml"], sets)
    for case in run_case(cfg, CONFS, history=True):
        h = case.result.history
        for k in (0, 1):
            kxx, kyy = 0.5 * (2.0e8 + k * 1e8), 0.5 * 1.0e8
            force = np.hypot(kxx * h[f"journal_{k}_x"], kyy * h[f"journal_{k}_y"])
            # the solver's peak is located between the history's samples (the bounds of issue 12):
            # never below the sampled maximum, and close above it at 80 samples per interval
            peak, sampled = case.row[f"peak_bearing{k + 1}_force_n"], force.max()
            assert sampled * (1 - 1e-12) <= peak <= sampled * (1 + 1e-5)
            peak, sampled = case.row[f"peak_bearing{k + 1}_journal_m"], np.hypot(h[f"journal_{k}_x"], h[f"journal_{k}_y"]).max()
            assert sampled * (1 - 1e-12) <= peak <= sampled * (1 + 1e-5)
            assert np.isnan(case.row[f"peak_bearing{k + 1}_journal_ratio"])  # a linear bearing has no clearance


def test_the_columns_scheme_covers_any_number_of_disks_and_bearings():
    cols = equipment_columns(3, 4)
    names = [c.name for c in cols]
    assert names[:2] == ["peak_disk1_acc_m_s2", "peak_disk1_acc_g"] and "peak_disk3_acc_g" in names
    assert names[-3:] == ["peak_bearing4_force_n", "peak_bearing4_journal_m", "peak_bearing4_journal_ratio"]
    for c in cols:
        assert COLUMNS[c.name] == c and c.name in COLUMNS
    assert "peak_disk0_acc_g" not in COLUMNS and "peak_disk2_acc_kg" not in COLUMNS
    assert {"peak_disk1_acc_g", "peak_bearing2_force_n"} <= set(OUTPUT_NAMES)  # the default machine's
    assert "peak_disk2_acc_g" not in OUTPUT_NAMES


def test_a_rigid_machine_has_no_equipment_values():
    cfg = load_config([], ["machine.type=rigid", "excitation.duration=1.0"])
    row = run_case(cfg, ["fixed"])[0].row
    assert all(np.isnan(row[c.name]) for c in equipment_columns(1, 2))


def test_bearing_force_channels_are_the_rotor_bearing_matrices_rows():
    """The fluid-film bearings (K and C full 2x2, speed dependent, both scaled): each force
    channel is the row of the rotor's own assembled bearing matrices at the speed."""
    from rfbi_cli.case.build import build_parts
    from rfbi_cli.model.rotor import UX, UY, dof
    from rfbi_cli.model.system import assemble
    from rfbi_cli.units import rpm_to_rad_s

    cfg = load_config(["configs/paper.yaml"], ["machine.bearing_stiffness_scale=0.01",
                                               "machine.bearing_damping_scale=0.3"])
    parts = build_parts(cfg)
    omega = rpm_to_rad_s(cfg.machine.speed_rpm)
    system = assemble(parts, "rotor-rfbi-structure-rfbi", omega)
    K, C = parts.rotor.bearing_matrices(omega)
    outs = {o.name: o for o in system.outputs}
    q = system.layout.q
    for k, b in enumerate(parts.rotor.bearings):
        for r, comp in enumerate((UX, UY)):
            o = outs[f"bearing_{k}_force_{'xy'[r]}"]
            row = dof(b.node, comp)
            np.testing.assert_allclose(o.z[q], K[row], rtol=1e-14, atol=0)
            np.testing.assert_allclose(o.v[q], C[row], rtol=1e-14, atol=0)
            assert not o.a.any() and not o.u.any() and not o.refine
        assert np.abs(K[dof(b.node, UX), dof(b.node, UY)]) > 0  # cross-coupled: a test of the full row
