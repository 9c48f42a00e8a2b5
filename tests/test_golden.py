"""Behaviour-neutral guard: refactors change no number.

``tests/data/golden/`` holds a small corner of the friction study (three building periods
at the study's extremes and its worst-resolved T_s, two friction coefficients, all four
configurations, 3 s of El Centro) and the default ``rfbi run`` at 3 s. They were written
before the architecture work of issue 11 and held bit for bit through it; they were
regenerated once, on purpose, when the reduced rotor basis became the default (peaks moved
by at most 2.7e-6 relative, no event count changed), the acceleration columns took their
unit into their names and four stability and contact columns were added; and once more when
the exact solver's bounds between samples replaced its sampling (issue 12: two short slips of
`rotor-rfbi-structure` found, 15 -> 17 events; the journal ratio up to 1.2e-3 relative, every
other peak within 1e-9) and the per-disk and per-bearing columns were added; and in the last bits (7e-11 relative, the
same events) when the event was located in the compiled kernel; and in the last bits once more
(at most 4.1e-10 relative, the residual machine slip; every event, status and the printout
unchanged) when the whole event path moved into compiled code (issue 12) and the sampling
kernel lost its fastmath flags, with which a process that compiled the kernels rounded
differently from one that loaded them from numba's cache; and once more (revision 5) when
the bounds came to be checked first at 2 points per input interval instead of 10 (peaks
within 8e-10, the same events and steps) and the least normal forces came to be searched
between samples (the machine's up to 1.8e-4 lower). Every value must
come back bit-identical: the table's
columns, their order and dtypes, every float to the last bit, and the text ``rfbi run``
prints. Only wall times (and the package version) may differ.
"""

from __future__ import annotations

import json

import pandas as pd
import pyarrow.parquet as pq

from .conftest import ROOT, run_cli

GOLDEN = ROOT / "tests" / "data" / "golden"


def test_sweep_table_is_bit_identical(tmp_path):
    out = tmp_path / "golden"
    proc = run_cli("sweep", str(GOLDEN / "study.yaml"), "--out", str(out), "--jobs", "1", "--quiet")
    assert proc.returncode == 0, proc.stderr
    got = pd.read_parquet(out).sort_values(["case_index", "configuration_index"]).reset_index(drop=True)
    got = got.drop(columns=["wall_time_s"])
    want = pd.read_parquet(GOLDEN / "sweep.parquet")
    assert list(got.columns) == list(want.columns)
    assert [str(t) for t in got.dtypes] == [str(t) for t in want.dtypes]
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    # the Arrow schema a plain reader sees: the same names and types, in order
    part = next(out.glob("*.parquet"))
    types = {f.name: str(f.type) for f in pq.read_schema(part)}
    assert types == json.loads((GOLDEN / "schema.json").read_text())


def test_run_peaks_and_printout_are_bit_identical(tmp_path):
    out = tmp_path / "run.json"
    proc = run_cli("run", "--set", "excitation.duration=3", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == (GOLDEN / "run.txt").read_text()
    got = json.loads(out.read_text())
    want = json.loads((GOLDEN / "run.json").read_text())
    got.pop("package_version")
    for case in got["cases"].values():
        case.pop("wall_time_s")
    assert got == want


def _numbers_digest() -> str:
    """SHA-256 of the golden numbers: every column of the table but the run ids (which hold the
    revision), and the run's peaks."""
    import hashlib

    table = pd.read_parquet(GOLDEN / "sweep.parquet").drop(columns=["unit_id"])
    h = hashlib.sha256()
    for name in table.columns:
        h.update(name.encode())
        h.update(table[name].astype(str).str.cat(sep="\x1f").encode())
    run = json.loads((GOLDEN / "run.json").read_text())
    h.update(json.dumps(run["cases"], sort_keys=True).encode())
    return h.hexdigest()


#: The golden numbers of each model revision (rfbi_cli.study.ids.MODEL_REVISION).
GOLDEN_NUMBERS = {2: "837965da1de8d8d3502748853ea75e453a1dc4618bf03e4fb7be89c4726d13ad", 3: "e0e588f71ac024c8b02a895e29adc75446391a26fa7fc03a3a02f324e81a8871",
                  4: "35a0fa0f07461f8648808e546c0eb5ab44921db6a7281a68676ca06fdd1a8ada",
                  5: "36c8d5ca5cf8f8663118f3931e6880f3b632c6f2259b571c1b1871f0e2bbda2a",
                  6: "36c8d5ca5cf8f8663118f3931e6880f3b632c6f2259b571c1b1871f0e2bbda2a"}  # RFBI rows as at 5


def test_the_golden_numbers_belong_to_the_model_revision():
    """New golden numbers (a solver or model change that moves results) need a new
    MODEL_REVISION, or a resumed results directory would mix rows of the two versions: record
    the new digest under the bumped revision."""
    from rfbi_cli.study.ids import MODEL_REVISION

    assert GOLDEN_NUMBERS.get(MODEL_REVISION) == _numbers_digest(), (
        "the golden numbers changed: bump MODEL_REVISION and record their digest here")
