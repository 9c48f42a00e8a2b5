"""`rfbi run`: the default case, its outputs, and bad input."""

from __future__ import annotations

import json
import re

import pandas as pd
import pytest

from ..conftest import ROOT, assert_input_error

PEAK_COLUMNS = [
    "peak_disk_acc_m_s2", "peak_disk_acc_g", "peak_disk_acc_time_s", "peak_floor_acc_m_s2", "peak_floor_acc_g",
    "peak_slip_machine_m", "peak_slip_building_m", "residual_slip_machine_m", "residual_slip_building_m",
    "peak_drift_m", "peak_drift_storey", "peak_drift_ratio", "peak_journal_ratio",
    "journal_contact",
    "peak_disk1_acc_m_s2", "peak_disk1_acc_g",
    "peak_bearing1_force_n", "peak_bearing1_journal_m", "peak_bearing1_journal_ratio",
    "peak_bearing2_force_n", "peak_bearing2_journal_m", "peak_bearing2_journal_ratio",
    "linear_stable", "linear_max_real_1_s", "linear_linearisation",
    "transitions_machine", "stick_to_slip_machine", "slip_to_stick_machine", "reversals_machine",
    "min_normal_machine_n", "uplift_machine",
    "transitions_building", "stick_to_slip_building", "slip_to_stick_building", "reversals_building",
    "min_normal_building_n", "uplift_building",
    "bounded", "status", "message", "steps", "events", "wall_time_s",
]


def test_run_default_case_every_configuration(cli, tmp_path):
    out, hist = tmp_path / "peaks.json", tmp_path / "history.parquet"
    proc = cli("run", "--out", str(out), "--history", str(hist))
    assert proc.returncode == 0, proc.stderr
    for c in ("fixed", "rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi"):
        assert c in proc.stdout
    assert "peak disk acceleration [g]" in proc.stdout
    assert "input PGA: horizontal" in proc.stdout
    assert "peak storey drift ratio" not in proc.stdout  # no building.storey_height: no ratio
    assert "journal / clearance is nan" not in proc.stdout  # fluid-film bearings have a clearance
    data = json.loads(out.read_text())
    assert set(data["cases"]) == {"fixed", "rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi"}
    fixed = data["cases"]["fixed"]
    assert list(fixed) == PEAK_COLUMNS
    # the paper's headline: every isolated configuration lowers the disk's peak acceleration
    for c in ("rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi"):
        assert data["cases"][c]["peak_disk_acc_m_s2"] < 0.5 * fixed["peak_disk_acc_m_s2"]
        assert data["cases"][c]["bounded"] is True
    assert fixed["transitions_machine"] == 0 and fixed["peak_slip_machine_m"] == 0
    frame = pd.read_parquet(hist)
    assert frame.groupby("configuration").size().min() == 4001  # 20 s at 5 ms
    for col in ("time_s", "ground_acc_x_m_s2", "ground_acc_y_m_s2", "slip_machine_m", "slip_machine_vel_m_s",
                "phase_machine", "floor_3_acc_m_s2", "disk_acc_m_s2", "bearing1_journal_x_m", "bearing1_journal_y_m", "disk1_acc_m_s2",
                "drift_3_m", "normal_machine_n"):
        assert col in frame.columns
    iso = frame[frame.configuration == "rotor-rfbi-structure"]
    assert set(iso.phase_machine) >= {"stick", "slip+", "slip-"}
    page = (ROOT / "docs" / "commands.md").read_text()
    for col in PEAK_COLUMNS:
        col = re.sub(r"^peak_(disk|bearing)\d+_", r"peak_\1{K}_", col)  # documented once for every K
        assert f"`{col}`" in page, f"{col} is not documented in docs/commands.md"
    _history_columns_carry_their_units(frame.columns)


def _history_columns_carry_their_units(columns) -> None:
    """Every column of a history table is of a kind of HISTORY_COLUMNS (documented in the
    generated reference) and names its unit: a channel written under its bare name fails."""
    from rfbi_cli.outputs import HISTORY_COLUMNS, history_column

    page = (ROOT / "docs" / "reference" / "output-columns.md").read_text()
    for col in columns:
        assert history_column(col) == col, f"{col} is a channel's bare name, not a column with its unit"
        kind = next((h for h in HISTORY_COLUMNS if h.column_pattern.fullmatch(col)), None)
        assert kind is not None, f"history column {col} is of no documented kind"
        assert kind.unit != "-" or col == "configuration" or col.startswith("phase_"), col
        assert f"`{kind.column}`" in page, f"{kind.column} is not in docs/reference/output-columns.md"


def test_run_one_configuration_with_set(cli, tmp_path):
    out = tmp_path / "p.json"
    proc = cli("run", "--configuration", "rotor-rfbi-structure", "--set", "isolators.machine.mu=0.2",
               "--set", "excitation.duration=4", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert list(data["cases"]) == ["rotor-rfbi-structure"]
    assert data["config"]["isolators"]["machine"]["mu"] == 0.2


@pytest.mark.parametrize("args,needles", [
    (["--set", "excitation.horizontal.record=/nonexistent/record.AT2"], ["record.AT2", "not found"]),
    (["--set", "isolators.machine.mu=-0.1"], ["--set", "isolators.machine.mu", "expected a number in [0, 1e+06], got -0.1"]),
    (["--set", "building.period=0"], ["--set", "building.period", "expected a number in [0.0001, 100] s, got 0"]),
    (["--set", "building.perid=0.3"], ["building.perid", "did you mean 'building.period'"]),
    (["--set", "solver.method=rk4"], ["solver.method", "exact, newmark"]),
    (["--configuration", "rotor-on-roof"], ["--configuration", "expected one of"]),
])
def test_run_bad_input(cli, args, needles):
    assert_input_error(cli("run", *args), *needles)


def test_run_bad_case_file_line(cli, tmp_path):
    f = tmp_path / "case.yaml"
    f.write_text("building:\n  period: 0.2\nisolators:\n  machine:\n    mu: -1\n")
    assert_input_error(cli("run", str(f)), f"{f}:5: isolators.machine.mu:")
    g = tmp_path / "case2.yaml"
    g.write_text("excitation:\n  horizontal:\n    record: no-such-record\n")
    assert_input_error(cli("run", str(g)), f"{g}:3: excitation.horizontal.record:")


LINEAR_BEARINGS = """\
machine:
  bearings:
    - {type: linear, node: 0, kxx: 1.0e8, kyy: 1.0e8, cxx: 1.0e5, cyy: 1.0e5}
    - {type: linear, node: -1, kxx: 1.0e8, kyy: 1.0e8, cxx: 1.0e5, cyy: 1.0e5}
building:
  storey_height: 3.5
excitation:
  duration: 3
"""


def _printed_row(stdout: str, label: str, after: str | None = None) -> list[str]:
    """The values of the printed row ``label`` (the first after the row ``after``)."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(after)) if after else 0
    line = next(line for line in lines[start:] if line.startswith(label))
    return line[32:].split()


def test_run_printout_drift_ratio_pga_ratios_and_why_the_journal_ratio_is_nan(cli, tmp_path):
    from rfbi_cli.case.excitation import make_excitation
    from rfbi_cli.config import load_config
    from rfbi_cli.units import G

    case = tmp_path / "linear.yaml"
    case.write_text(LINEAR_BEARINGS)
    out = tmp_path / "p.json"
    proc = cli("run", str(case), "--configuration", "fixed", "--configuration", "rotor-rfbi-structure",
               "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())["cases"]
    fixed, iso = data["fixed"], data["rotor-rfbi-structure"]
    # the drift ratio row, peak drift over the storey height
    drift = [float(v) for v in _printed_row(proc.stdout, "peak storey drift ratio [-]")]
    assert drift == pytest.approx([fixed["peak_drift_m"] / 3.5, iso["peak_drift_m"] / 3.5], abs=6e-6)
    # isolated / fixed, under the disk's and the floor's peak
    disk = [float(v) for v in _printed_row(proc.stdout, "  ratio to fixed [-]", "peak disk acceleration [g]")]
    assert disk == pytest.approx([1.0, iso["peak_disk_acc_g"] / fixed["peak_disk_acc_g"]], abs=6e-5)
    floor = [float(v) for v in _printed_row(proc.stdout, "  ratio to fixed [-]", "peak floor-N acceleration [g]")]
    assert floor == pytest.approx([1.0, iso["peak_floor_acc_g"] / fixed["peak_floor_acc_g"]], abs=6e-5)
    # the input's PGA, from the record itself
    exc = make_excitation(load_config([case], []), tmp_path)
    pga = proc.stdout.split("input PGA: horizontal ")[1].split()[0]
    assert float(pga) == pytest.approx(abs(exc.ax).max() / G, abs=6e-5)
    # linear bearings: NaN, and the printout says why
    assert _printed_row(proc.stdout, "peak journal / clearance [-]") == ["nan", "nan"]
    assert "peak journal / clearance is nan: the bearings are linear" in proc.stdout
