"""The suite study's finding (S-ranking) on tables whose answer is known by construction."""

from __future__ import annotations

import itertools

import pandas as pd
import pytest

from rfbi_cli.report.findings import AGREES, CRITERIA, DISAGREES, FINDINGS, MISSING, PARTLY, compute_findings
from rfbi_cli.report.findings.suite import ranking, ranking_over_records

CONFS = ("fixed", "rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi")


def _table(records: dict[str, dict[str, float]]) -> pd.DataFrame:
    """Per record, a peak per configuration (the same at every T_s and mu)."""
    rows = []
    for (rec, peaks), ts, mu in itertools.product(records.items(), (0.2, 0.4, 1.0, 2.0), (0.05, 0.2)):
        for conf in CONFS:
            rows.append({"record": rec, "configuration": conf, "building.period": ts, "isolators.machine.mu": mu,
                         "peak_disk_acc_g": peaks[conf], "status": "ok"})
    return pd.DataFrame(rows)


GOOD = {"fixed": 1.0, "rotor-structure-rfbi": 0.6, "rotor-rfbi-structure": 0.5, "rotor-rfbi-structure-rfbi": 0.4}
SWAPPED = {**GOOD, "rotor-rfbi-structure": 0.3}  # another configuration is the lowest
ABOVE = {**GOOD, "rotor-structure-rfbi": 0.97}  # isolation within 5% of fixed: not "below"


def test_ranking_parts_on_one_record():
    r = ranking(_table({"a": GOOD}))
    assert r["holds"] and r["lowest_short"] == "rotor-rfbi-structure-rfbi"
    assert r["ratios"] == pytest.approx({"rotor-structure-rfbi": 0.6, "rotor-rfbi-structure": 0.5,
                                         "rotor-rfbi-structure-rfbi": 0.4})
    assert not ranking(_table({"a": SWAPPED}))["holds"]
    assert not ranking(_table({"a": ABOVE}))["holds"]  # 0.97 > 1 - 0.05


@pytest.mark.parametrize(("records", "verdict", "share"), [
    ({f"r{i}": GOOD for i in range(8)}, AGREES, 1.0),
    ({**{f"r{i}": GOOD for i in range(6)}, "x": SWAPPED, "y": ABOVE}, AGREES, 0.75),  # 6 of 8, mean holds
    ({**{f"r{i}": GOOD for i in range(5)}, "x": SWAPPED, "y": ABOVE, "z": SWAPPED}, PARTLY, 0.625),
    ({"a": GOOD, "b": SWAPPED, "c": SWAPPED, "d": SWAPPED}, DISAGREES, 0.25),  # the mean's lowest is swapped too
])
def test_verdict_from_the_share_of_records_and_the_mean(records, verdict, share):
    f = ranking_over_records(_table(records))
    assert f.verdict == verdict and f.numbers["share"] == pytest.approx(share)
    assert f.criterion == CRITERIA["S-ranking"].rule and "75%" in f.criterion


def test_registered_and_missing_without_a_suite_table():
    assert (ranking_over_records, ("suite",)) in FINDINGS
    assert ranking_over_records(None).verdict == MISSING
    assert ranking_over_records(_table({"a": GOOD}).drop(columns="record")).verdict == MISSING
    found = {f.key: f for f in compute_findings({})}
    assert found["S-ranking"].verdict == MISSING
