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
come back: the table's columns, their order and dtypes, every count and status, the text
``rfbi run`` prints, and every float to the last bit on a machine whose arithmetic is
recorded with the goldens (on another, within 1e-6: the last bits are the CPU's as well as
the code's; tests/golden_data.py). Only wall times (and the package version) may differ.
"""

from __future__ import annotations

import json
import math
import warnings

import pandas as pd
import pyarrow.parquet as pq
import pytest

from .golden_data import ATOL, GOLDEN, RTOL, fingerprint, fresh, numbers_digest, recorded_digest, stored


@pytest.fixture(scope="module")
def computed(tmp_path_factory):
    """The goldens' study and run computed here (one sweep and one run for the module)."""
    tmp = tmp_path_factory.mktemp("golden")
    return fresh(tmp), tmp / "golden"


def _close(got, want, where: str = "") -> None:
    """``got`` equals ``want``: numbers within RTOL (ATOL), everything else identical."""
    if isinstance(want, dict):
        assert isinstance(got, dict) and got.keys() == want.keys(), where
        for k in want:
            _close(got[k], want[k], f"{where}.{k}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want)):
            _close(g, w, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(got, bool) and isinstance(got, (int, float)):
        assert (math.isnan(got) and math.isnan(want)) or math.isclose(got, want, rel_tol=RTOL, abs_tol=ATOL), \
            (where, got, want)
    else:
        assert got == want, (where, got, want)


def test_sweep_table_and_run_equal_the_goldens(computed):
    """On any machine: every count, status, name and text identical, every number within
    RTOL (another CPU rounds differently in the last bits: tests/golden_data.py)."""
    (table, run, text), out = computed
    want, want_run, want_text = stored()
    assert list(table.columns) == list(want.columns)
    assert [str(t) for t in table.dtypes] == [str(t) for t in want.dtypes]
    pd.testing.assert_frame_equal(table, want, check_exact=False, rtol=RTOL, atol=ATOL)
    # the Arrow schema a plain reader sees: the same names and types, in order
    part = next(out.glob("*.parquet"))
    types = {f.name: str(f.type) for f in pq.read_schema(part)}
    assert types == json.loads((GOLDEN / "schema.json").read_text())
    assert text == want_text
    _close(run, want_run)


def test_numbers_are_bit_identical_on_a_recorded_machine(computed):
    """On a machine whose arithmetic is recorded with the goldens (tests/data/golden/
    machines.json): every number to the last bit, by the digest recorded for it. On the
    machine that wrote the goldens that digest is theirs."""
    (table, run, _), _ = computed
    want = recorded_digest()
    if want is None:
        warnings.warn(f"the golden numbers were compared within {RTOL:g} only: this machine's arithmetic "
                      f"is not recorded in {GOLDEN.name}/machines.json ({fingerprint()}); "
                      "record it with `python -m tests.golden_data` where the code is known good")
        pytest.skip("this machine's arithmetic is not recorded with the goldens")
    assert numbers_digest(table, run["cases"]) == want, "a number moved in its last bits on this machine"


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

    table, run, _ = stored()
    assert GOLDEN_NUMBERS.get(MODEL_REVISION) == numbers_digest(table, run["cases"]), (
        "the golden numbers changed: bump MODEL_REVISION and record their digest here")
