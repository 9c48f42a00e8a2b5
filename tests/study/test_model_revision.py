"""A results directory written by an older model revision is rerun, not resumed."""

from __future__ import annotations

import pandas as pd

import rfbi_cli.study.ids as ids
from rfbi_cli.study.spec import load_study
from rfbi_cli.study.sweep import sweep_study

from ..conftest import ROOT, run_cli

STUDY = ROOT / "tests" / "data" / "golden" / "study.yaml"


def test_a_table_of_an_older_revision_runs_again(tmp_path, monkeypatch):
    out = tmp_path / "res"
    monkeypatch.setattr(ids, "MODEL_REVISION", ids.MODEL_REVISION - 1)
    import rfbi_cli.study.sweep as sweep
    monkeypatch.setattr(sweep, "MODEL_REVISION", ids.MODEL_REVISION)
    sweep_study(load_study(STUDY), out, jobs=1, progress=False)
    old_ids = set(pd.read_parquet(out).unit_id)
    monkeypatch.undo()
    proc = run_cli("sweep", str(STUDY), "--out", str(out), "--jobs", "1", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "21 ran, 0 reused" in proc.stdout + proc.stderr
    table = pd.read_parquet(out)
    assert not set(table.unit_id) & old_ids
    assert len(table) == 24 and not table.duplicated(["case_index", "configuration"]).any() and (table.status == "ok").all()
