"""The compiled loop's candidate buffer (solve/kernels.py): the sub-intervals whose bound
could beat a reported peak or the least normal force are stored there, and the loop must
empty it (or return) before an interval could overflow it."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rfbi_cli.solve.kernels import _candidates

from ..conftest import run_cli

#: A run whose candidates filled the buffer within one interval's room: both isolators
#: lead-rubber (the compiled sampling, events in Python), a suite record, 10 s. Before the
#: room counted the least normal forces' candidates, the buffer overflowed and the worker
#: died (exit code -11, heap corruption).
STUDY = """\
name: overflow
set:
  excitation.duration: 10.0
  isolators.machine.type: lead_rubber
  isolators.machine.period: 1.2649
  isolators.machine.damping: 0.0253
  isolators.machine.post_yield_ratio: 0.1
  isolators.machine.yield_ratio: 0.1111
  isolators.building.type: lead_rubber
  isolators.building.period: 1.2649
  isolators.building.damping: 0.0253
  isolators.building.post_yield_ratio: 0.1
  isolators.building.yield_ratio: 0.1111
configurations: [rotor-rfbi-structure-rfbi]
suite:
  records: [RSN753_LOMAP_CLS090-hor2]
  scale: lsq
  target: asce7:sds=1.0,sd1=0.6,tl=8
  range: [0.1, 2.0]
  bounds: [0.25, 15.0]
sweep:
  grid:
    - building.period: [0.5]
"""


def test_a_run_that_fills_the_candidate_buffer_ends_ok(tmp_path):
    study = tmp_path / "overflow.yaml"
    study.write_text(STUDY)
    proc = run_cli("sweep", str(study), "--out", str(tmp_path / "out"), "--jobs", "1", "--quiet")
    assert proc.returncode == 0, proc.stderr
    row = pd.read_parquet(tmp_path / "out").iloc[0]
    assert row["status"] == "ok", row["message"]
    assert row["events"] > 10


def test_a_candidate_past_the_buffer_raises_instead_of_writing_beyond_it():
    """The guard behind the loop's room check: a full buffer is an error, never a write
    past its end (which corrupted the heap)."""
    m, cap = 2, 3
    y = np.array([5.0, -1.0])  # a channel above its peak and a normal force below its least value
    w = np.ones(m)
    bufs = (np.zeros(cap, np.int64), np.zeros(cap, np.int64), np.zeros(cap), np.zeros(cap), np.zeros(cap),
            np.zeros(cap), np.zeros((cap, m), complex))
    ncand = np.array([cap - 1])
    args = (0, 0.0, 0.0, 1.0, y.copy(), y.copy(), w, float(w.sum()), np.array([0]), np.zeros(0, np.int64),
            np.zeros(0, np.int64), np.array([1]), np.ones((2, m)), np.ones(2), np.array([1.0, 0.0]), np.zeros(0),
            np.array([0.0]), np.zeros(m), np.zeros(m))
    with pytest.raises(IndexError, match="candidate buffer is full"):
        _candidates(*args, *bufs, ncand)
    assert ncand[0] == cap  # the last free place was taken, nothing beyond it
