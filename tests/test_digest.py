"""Digests and the ids built on them: the same in every process, run and release.

The case and unit ids are in the golden table (tests/data/golden), written before the
architecture work of issue 11: a plan of the golden study must reproduce every one.
"""

from __future__ import annotations

import pandas as pd

from rfbi_cli.digest import canonical, digest
from rfbi_cli.study.ids import case_id
from rfbi_cli.study.spec import load_study
from rfbi_cli.study.sweep import plan

from .conftest import ROOT

GOLDEN = ROOT / "tests" / "data" / "golden"


def test_digest_of_canonical_json():
    assert canonical({"b": 1, "a": [0.1, None, True]}) == '{"a":[0.1,null,true],"b":1}'
    assert digest({"b": 1, "a": 0.1}) == digest({"a": 0.1, "b": 1}) == "158d35d8b578c605"
    long = digest({"a": 0.1, "b": 1}, 40)
    assert len(long) == 40 and long.startswith("158d35d8b578c605")
    assert digest({"a": 0.1000000000000001}) != digest({"a": 0.1})  # every bit of a float counts
    assert digest({"a": 1.0}) != digest({"a": 1})  # and its type


def test_case_and_unit_ids_are_those_of_the_golden_table(tmp_path):
    want = pd.read_parquet(GOLDEN / "sweep.parquet")
    assert case_id({"building.period": 0.2, "isolators.machine.mu": 0.05, "isolators.building.mu": 0.05}) \
        == want.loc[want["case_index"] == 0, "case_id"].iloc[0] == "f442935ec2dadddd"
    p = plan(load_study(GOLDEN / "study.yaml"), tmp_path)
    got = pd.DataFrame([r for rows in p.rows.values() for r in rows])
    got = got.sort_values(["case_index", "configuration_index"]).reset_index(drop=True)
    cols = ["case_index", "case_id", "configuration", "unit_id"]
    pd.testing.assert_frame_equal(got[cols], want[cols], check_dtype=False)
    assert set(p.tasks) == set(want["unit_id"]) and len(p.tasks) == 21


def test_case_ids_written_directly_equal_the_digest():
    import math

    from rfbi_cli.study.ids import case_id

    cases = [{}, {"b": 1, "a": 0.1}, {"building.period": 1e-4, "x": -0.0, "y": 1e308, "z": 5e-324},
             {"s": "é\"\\\n", "t": True, "f": False, "n": None, "i": -7, "big": 10**30},
             {"ü": 1.5}, {"l": [1, 2.5]}, {"d": {"k": 1}}, {"nan": math.nan}, {"inf": -math.inf}, {1: 2}]
    for case in cases:
        assert case_id(case) == digest(case), case
