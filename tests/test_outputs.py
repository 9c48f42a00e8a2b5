"""The row schema (`rfbi_cli.outputs`): one description of a result row, and the tables
and printouts that follow it."""

from __future__ import annotations

import json
import subprocess
import sys

import pyarrow.parquet as pq
import pytest

from rfbi_cli.model.system import ISOLATOR_NAMES
from rfbi_cli.outputs import (ALWAYS_KEPT, COLUMNS, DTYPES, KEY_COLUMNS, KEY_NAMES, OUTPUT_COLUMNS, OUTPUT_NAMES,
                              RESULT_STATUSES, ROLES, isolator_column, output_columns, run_table)
from rfbi_cli.plots.common import axis_label, unit_of
from rfbi_cli.study.spec import load_study
from rfbi_cli.study.sweep import sweep_study
from rfbi_cli.study.worker import failed_row

from .conftest import ROOT, write_study

GOLDEN = ROOT / "tests" / "data" / "golden"

#: Written out on purpose: the per-isolator quantities a row holds for every isolator.
PER_ISOLATOR = ["peak_slip_{}_m", "residual_slip_{}_m", "transitions_{}", "stick_to_slip_{}", "slip_to_stick_{}",
                "reversals_{}", "min_normal_{}_n", "uplift_{}"]

TINY = """\
name: tiny
set:
  excitation.duration: 0.5
configurations: [fixed, rotor-rfbi-structure-rfbi]
sweep:
  grid:
    - isolators.machine.mu: [0.05, 0.2]
"""


@pytest.fixture(scope="module")
def tiny_parts(tmp_path_factory):
    """The parts of a tiny sweep with every output, and of one that keeps one output."""
    base = tmp_path_factory.mktemp("tiny")
    full = load_study(write_study(base, TINY))
    sweep_study(full, base / "full", jobs=1, progress=False)
    some = load_study(write_study(base, TINY + "outputs: [peak_disk_acc_g, uplift_machine]\n", "some.yaml"))
    sweep_study(some, base / "some", jobs=1, progress=False)
    return [sorted((base / d).glob("part-*.parquet")) for d in ("full", "some")]


def test_the_schema_is_the_table_a_sweep_writes(tiny_parts):
    full, _ = tiny_parts
    assert len(full) == 1
    schema = pq.read_schema(full[0])
    assert schema.names == list(KEY_NAMES) + ["isolators.machine.mu"] + list(OUTPUT_NAMES)
    for f in schema:
        if f.name == "isolators.machine.mu":
            continue
        col = COLUMNS[f.name]
        assert str(f.type) == col.dtype, f.name
        assert f.metadata[b"unit"].decode() == col.unit, f.name
        assert f.metadata[b"label"].decode() == col.label, f.name
        assert f.metadata[b"role"].decode() == col.role, f.name
    # the units a reader finds, for a few columns checked by hand
    units = {f.name: f.metadata[b"unit"].decode() for f in schema if f.metadata}
    assert units["peak_disk_acc_m_s2"] == "m/s^2" and units["peak_disk_acc_g"] == "g"
    assert units["min_normal_building_n"] == "N" and units["peak_slip_machine_m"] == "m"
    assert units["transitions_machine"] == "-" and units["wall_time_s"] == "s"


def test_a_sweep_that_keeps_some_outputs_keeps_what_became_of_each_run(tiny_parts):
    _, some = tiny_parts
    schema = pq.read_schema(some[0])
    assert schema.names == (list(KEY_NAMES) + ["isolators.machine.mu", "peak_disk_acc_g", "uplift_machine"]
                            + ["bounded", "status", "message", "steps", "events", "wall_time_s"])
    assert list(ALWAYS_KEPT) == ["bounded", "status", "message", "steps", "events", "wall_time_s"]
    rows = pq.read_table(some[0]).to_pylist()
    assert {r["status"] for r in rows} <= set(RESULT_STATUSES) and all(isinstance(r["steps"], int) for r in rows)


def test_the_schema_matches_the_golden_table():
    golden = json.loads((GOLDEN / "schema.json").read_text())
    params = ["building.period", "isolators.machine.mu", "isolators.building.mu"]
    from rfbi_cli.outputs import RENAMED

    want = [(RENAMED.get(k, k), v) for k, v in golden.items() if k not in params]  # renamed after 0.1.0
    assert [(c.name, c.dtype) for c in KEY_COLUMNS + OUTPUT_COLUMNS] == want


def test_every_column_has_a_unit_a_label_a_role_and_a_type():
    from rfbi_cli.outputs import RECORD_COLUMNS, RENAMED

    assert len(COLUMNS) == len(KEY_COLUMNS) + len(RECORD_COLUMNS) + len(OUTPUT_COLUMNS)  # no name twice
    assert not set(c.name for c in RECORD_COLUMNS) & set(OUTPUT_NAMES)  # a study without a suite keeps its rows
    for c in COLUMNS.values():
        assert c.unit.strip() and c.label.strip(), c
        assert c.role in ROLES and c.dtype in DTYPES, c
        # a column's quantity is its name, but per isolator and for the columns renamed after 0.1.0
        assert (c.isolator is None) == (c.quantity == c.name or RENAMED.get(c.quantity) == c.name), c


def test_per_isolator_columns_for_each_isolator_name():
    for iso in ISOLATOR_NAMES:
        for template in PER_ISOLATOR:
            assert template.format(iso) in OUTPUT_NAMES, (iso, template)
            assert COLUMNS[template.format(iso)].isolator == iso
    # generated from the list: a third site gets its own, one site has no others
    three = [c.name for c in output_columns(("machine", "building", "pendulum"))]
    assert [t.format("pendulum") for t in PER_ISOLATOR] == [n for n in three if "pendulum" in n]
    assert len(three) == len(OUTPUT_NAMES) + len(PER_ISOLATOR)
    one = [c.name for c in output_columns(("machine",))]
    assert not [n for n in one if "building" in n]
    assert len(one) == len(OUTPUT_NAMES) - len(PER_ISOLATOR)
    assert isolator_column("peak_slip", "pendulum").label == "peak pendulum slip s_pendulum"


def test_failed_row_has_every_column():
    row = failed_row("timeout", "killed after 600 s", 600.0)
    assert list(row) == list(OUTPUT_NAMES)
    assert row["status"] == "timeout" and row["message"] == "killed after 600 s"
    assert row["bounded"] is False and row["wall_time_s"] == 600.0
    assert all(row[c] is None for c in OUTPUT_NAMES if c not in ("status", "message", "bounded", "wall_time_s"))


def test_the_printout_and_the_plots_take_their_labels_from_the_schema():
    text = {name: label for label, name, _ in run_table()}
    assert text["peak_slip_building_m"] == "peak building slip s_s [m]"
    assert text["peak_journal_ratio"] == "peak journal / clearance [-]"
    assert text["transitions_machine"] == "transitions machine"
    from rfbi_cli.case.simulate import SHOWN_WHEN_SET

    printed = iter(line[:32].rstrip() for line in (GOLDEN / "run.txt").read_text().splitlines())
    # every row of the schema's run table, in order (the drift ratio only with a storey height)
    assert all(any(p == t for p in printed) for t, name, _ in run_table() if name not in SHOWN_WHEN_SET)
    assert axis_label("min_normal_machine_n") == "least normal force on the machine isolator [N]"
    assert unit_of("peak_floor_acc_m_s2") == "m/s²" and unit_of("peak_drift_ratio") == "-"


def _modules_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print(' '.join(sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    return set(out.stdout.split())


def test_the_schema_sits_low_and_ends_the_spec_sweep_cycle():
    mods = _modules_after("import rfbi_cli.outputs")
    ours = {m for m in mods if m.startswith("rfbi_cli.")}
    assert ours <= {"rfbi_cli.outputs", "rfbi_cli.errors", "rfbi_cli.units"} | {m for m in ours if m.startswith("rfbi_cli.model")}, ours
    assert "pyarrow" not in mods  # `rfbi run` does not pay for Arrow
    assert "rfbi_cli.study.sweep" not in _modules_after("import rfbi_cli.study.spec")


# --------------------------------------------------------------------------- history columns


def test_history_columns_name_their_units_and_old_names_are_read():
    """Every channel of a full-featured run (a rotor with bearings, both isolators, three
    storeys) lands in a column named with its unit; a table of the bare channel names (as
    written up to 0.1.0) is renamed to exactly the new table's columns."""
    import numpy as np

    from rfbi_cli.case.excitation import make_excitation
    from rfbi_cli.case.simulate import history_frame, run_case
    from rfbi_cli.config import load_config
    from rfbi_cli.outputs import HISTORY_COLUMNS, history_column, history_kind, history_renamed

    cfg = load_config(sets=["excitation.duration=0.3", "building.storeys=3"])
    exc = make_excitation(cfg)
    cases = run_case(cfg, ["fixed", "rotor-rfbi-structure-rfbi"], history=True, excitation=exc)
    frame = history_frame(cases, exc, cfg.solver.output_dt)
    channels = [c for c in cases[1].result.history if c != "time" and not c.startswith("stick_force_")]
    for ch in channels:
        kind = history_kind(ch)
        assert kind is not None and kind.channel != "{name}_acc", f"channel {ch} has no history column of its own"
        col = history_column(ch)
        assert col in frame.columns and (col != ch) == (kind.unit != "-"), (ch, col)
        assert history_column(col) == col  # a column's name is no channel's
    assert {"disk_acc_m_s2", "slip_machine_m", "slip_machine_vel_m_s", "slip_building_m", "floor_3_acc_m_s2",
            "drift_3_m", "bearing2_journal_y_m", "bearing1_force_x_n", "disk1_acc_m_s2", "normal_building_n",
            "ground_acc_y_m_s2"} <= set(frame.columns)
    old = frame.rename(columns={history_column(c): c for c in channels + ["ground_acc_x", "ground_acc_y"]})
    assert "disk_acc" in old.columns and "disk_acc_m_s2" not in old.columns
    back = old.rename(columns=history_renamed(list(old.columns)))
    assert list(back.columns) == list(frame.columns)
    assert np.array_equal(back["disk_acc_m_s2"], frame["disk_acc_m_s2"])
    assert history_renamed(list(frame.columns)) == {}
    # the first kind a column matches is its own (the last, any acceleration, matches all of them)
    for h in HISTORY_COLUMNS:
        example = h.column.format(iso="machine", k="2", c="x", name="rim")
        assert next(k for k in HISTORY_COLUMNS if k.column_pattern.fullmatch(example)) is h, example


def _zero_based(name: str) -> str:
    """A history column as tables numbering disks and bearings from 0 named it (written
    here independently of the library's templates)."""
    import re

    for new, old in ((r"bearing(\d+)_journal_([xy])_m", "journal_{}_{}_m"), (r"disk(\d+)_acc_m_s2", "disk_{}_acc_m_s2"),
                     (r"bearing(\d+)_force_([xy])_n", "bearing_{}_force_{}_n")):
        m = re.fullmatch(new, name)
        if m:
            return old.format(int(m.group(1)) - 1, *m.groups()[1:])
    return name


def test_disks_and_bearings_are_numbered_from_1_in_histories_as_in_the_peaks():
    """Two disks of different masses and two bearings: each history column K holds what peak
    column K reports (its largest value equals the peak, to the sampling), the two differ;
    a table written with the 0-based names of before is read as the same columns, and a
    new table is never shifted again."""
    import numpy as np

    from rfbi_cli.case.excitation import make_excitation
    from rfbi_cli.case.simulate import history_frame, run_case
    from rfbi_cli.config import load_config
    from rfbi_cli.outputs import history_renamed

    cfg = load_config(sets=["excitation.duration=1.0", "solver.output_dt=0.0005",
                            "machine.disks=[{node: 3, mass: 2000}, {node: 10, mass: 5670}]"])
    exc = make_excitation(cfg)
    case = run_case(cfg, ["fixed"], history=True, excitation=exc)[0]
    frame = history_frame([case], exc, cfg.solver.output_dt)
    row = case.row
    disk = [np.max(np.abs(frame[f"disk{k}_acc_m_s2"])) for k in (1, 2)]
    journal = [np.max(np.hypot(frame[f"bearing{k}_journal_x_m"], frame[f"bearing{k}_journal_y_m"])) for k in (1, 2)]
    for k in (1, 2):
        assert disk[k - 1] == pytest.approx(row[f"peak_disk{k}_acc_m_s2"], rel=5e-3)
        assert disk[k - 1] <= row[f"peak_disk{k}_acc_m_s2"] * (1 + 1e-9)
        assert journal[k - 1] == pytest.approx(row[f"peak_bearing{k}_journal_m"], rel=5e-3)
    # told apart: each further from the other's peak than the tolerance above
    assert abs(disk[0] / row["peak_disk2_acc_m_s2"] - 1) > 0.015 and abs(disk[1] / row["peak_disk1_acc_m_s2"] - 1) > 0.015
    assert abs(journal[0] / row["peak_bearing2_journal_m"] - 1) > 0.015
    assert row["peak_disk_acc_m_s2"] == row["peak_disk2_acc_m_s2"]  # the heaviest disk is disk 2
    old = frame.rename(columns=_zero_based)
    assert "journal_0_x_m" in old.columns and "disk_1_acc_m_s2" in old.columns and "bearing_1_force_y_n" in old.columns
    back = old.rename(columns=history_renamed(list(old.columns)))
    assert list(back.columns) == list(frame.columns)
    for col in frame.columns:
        assert back[col].equals(frame[col]), col
    assert history_renamed(list(frame.columns)) == {}  # a 1-based table is left as it is
