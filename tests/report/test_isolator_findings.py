"""The isolator comparison's findings (rfbi_cli/report/findings/isolators.py) on synthetic
tables whose answers are known by construction: each verdict flipped by one change."""

from __future__ import annotations

import itertools

import pandas as pd
import pytest

from rfbi_cli.report.findings import AGREES, COMPARISON_CRITERIA, DISAGREES, MISSING, PARTLY, compute_comparisons
from rfbi_cli.report.findings import isolators as iso

CONFS = ("rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi")
TYPES = ("rfbi", "pure_friction", "lrb", "lead_rubber", "edf", "friction_pendulum")
PERIODS = (0.2, 0.5, 0.8, 1.1)
#: per type: (peak over fixed, peak slip [m], residual [m]): the RFBI lowest, friction types
#: moving less than rubber ones, pure friction leaving the largest offset
GOOD = {"rfbi": (0.3, 0.10, 0.02), "pure_friction": (0.4, 0.12, 0.20), "friction_pendulum": (0.35, 0.11, 0.03),
        "lrb": (0.5, 0.30, 0.05), "lead_rubber": (0.6, 0.32, 0.08), "edf": (0.55, 0.31, 0.04)}


def table(values=GOOD, only: tuple[str, ...] = CONFS, base=GOOD, record: str | None = None) -> pd.DataFrame:
    """Rows of the comparison study; ``values`` apply to the configurations ``only``, ``base``
    to the others (the fixed peak 2.0 at every T_s)."""
    rows = []
    for ts, t in itertools.product(PERIODS, TYPES):
        rows.append({"configuration": "fixed", "building.period": ts, iso.TYPE: t, "peak_disk_acc_g": 2.0,
                     "peak_slip_machine_m": 0.0, "peak_slip_building_m": 0.0, "residual_slip_machine_m": 0.0,
                     "residual_slip_building_m": 0.0, "status": "ok"})
        for conf in CONFS:
            r, d, q = (values if conf in only else base)[t]
            rows.append({"configuration": conf, "building.period": ts, iso.TYPE: t, "peak_disk_acc_g": 2.0 * r,
                         "peak_slip_machine_m": d, "peak_slip_building_m": d * 0.5, "residual_slip_machine_m": -q,
                         "residual_slip_building_m": q * 0.5, "status": "ok"})
    out = pd.DataFrame(rows)
    if record is not None:
        out["record"] = record
    return out


def suite(tables: list[pd.DataFrame]) -> pd.DataFrame:
    return pd.concat([t.assign(record=f"r{i}") for i, t in enumerate(tables)], ignore_index=True)


def with_(changes: dict[str, tuple[float, float, float]]) -> dict:
    return {**GOOD, **changes}


def test_measures_read_the_configuration_s_isolators():
    m = iso.measures(table())
    row = m[(m["configuration"] == "rotor-structure-rfbi") & (m[iso.TYPE] == "lrb")].iloc[0]
    assert row["ratio"] == pytest.approx(0.5)
    assert row["displacement"] == pytest.approx(0.15) and row["residual"] == pytest.approx(0.025)  # the building's
    both = m[(m["configuration"] == "rotor-rfbi-structure-rfbi") & (m[iso.TYPE] == "lrb")].iloc[0]
    assert both["displacement"] == pytest.approx(0.30) and both["residual"] == pytest.approx(0.05)  # the larger


def test_all_agree_on_the_good_table():
    found = {f.key: f for f in compute_comparisons({"isolators": table(), "isolators-suite": suite([table()] * 8)})}
    assert {k: f.verdict for k, f in found.items()} == {k: AGREES for k in iso.KEYS}
    for k, f in found.items():
        assert f.criterion == COMPARISON_CRITERIA[k].rule


@pytest.mark.parametrize("only, verdict", [(CONFS, DISAGREES), (CONFS[:1], PARTLY)])
def test_rfbi_best_flips_when_another_type_is_lower(only, verdict):
    low = table(with_({"lrb": (0.2, 0.30, 0.05)}), only)
    assert iso.rfbi_best(low).verdict == verdict
    tie = table(with_({"lrb": (0.29, 0.30, 0.05)}))  # within 5%: a tie, still best
    assert iso.rfbi_best(tie).verdict == AGREES


def test_slip_cost_flips_with_the_share_of_pairs():
    assert iso.slip_cost(table()).verdict == AGREES
    one = table(with_({"edf": (0.55, 0.10, 0.04)}))  # edf moves as little as the sliders: 6 of 9 pairs hold
    f = iso.slip_cost(one)
    assert f.verdict == PARTLY and f.numbers["share"] == pytest.approx(6 / 9)
    allsame = table(with_({t: (GOOD[t][0], 0.10, GOOD[t][2]) for t in iso.RUBBER_TYPES}))
    assert iso.slip_cost(allsame).verdict == DISAGREES


@pytest.mark.parametrize("only, verdict", [(CONFS, DISAGREES), (CONFS[1:2], PARTLY)])
def test_residual_flips_when_another_type_keeps_as_much(only, verdict):
    same = table(with_({"lead_rubber": (0.6, 0.32, 0.195)}), only)  # within 5% of pure friction's
    assert iso.residual_largest(same).verdict == verdict


def test_record_independence_flips_with_el_centro_and_the_records():
    good = suite([table()] * 8)
    assert iso.record_independent(table(), good).verdict == AGREES
    # El Centro's best is the LRB: it differs from the suite's mean
    assert iso.record_independent(table(with_({"lrb": (0.1, 0.30, 0.05)})), good).verdict == DISAGREES
    # on 3 of 8 records another type is best (5 of 8 < 75%); the mean's best stays the RFBI
    other = table(with_({"lrb": (0.25, 0.30, 0.05)}))
    mixed = suite([table()] * 5 + [other] * 3)
    assert iso.record_independent(table(), mixed).verdict == DISAGREES
    # only in one configuration
    other1 = table(with_({"lrb": (0.25, 0.30, 0.05)}), CONFS[:1])
    assert iso.record_independent(table(), suite([table()] * 5 + [other1] * 3)).verdict == PARTLY
    assert iso.record_independent(table(), suite([table()] * 6 + [other] * 2)).verdict == AGREES  # 75%


def test_missing_tables_are_not_computed():
    found = compute_comparisons({})
    assert [f.verdict for f in found] == [MISSING] * 4
    assert iso.record_independent(table(), None).verdict == MISSING
    assert iso.rfbi_best(table()).verdict == AGREES  # the suite is optional for the others


def test_the_report_table_orders_types_and_joins_periods():
    rows = iso.comparison_rows(table(), None)
    first = [r for r in rows if r[1] == "`rotor-rfbi-structure`"]
    assert [r[2] for r in first] == ["`rfbi`", "`friction_pendulum`", "`pure_friction`", "`lrb`", "`edf`",
                                     "`lead_rubber`"]
    assert first[0][4] == "0.2-1.1" and first[1][4] == "-"
    assert first[0][3] == "0.30 (0.30)" and first[3][5] == "0.300"


def test_the_report_section_renders_the_table_and_each_verdict():
    from types import SimpleNamespace

    from rfbi_cli.report.build import isolator_section
    from rfbi_cli.report.document import Document, to_markdown

    tables = {"isolators": table(), "isolators-suite": suite([table()] * 8)}
    doc = Document("t")
    isolator_section(doc, compute_comparisons(tables), {k: SimpleNamespace(frame=v) for k, v in tables.items()})
    md = to_markdown(doc)
    assert "## Isolator types compared" in md or "# Isolator types compared" in md
    assert "| suite mean | `rotor-rfbi-structure` | `rfbi` |" in md
    for key in iso.KEYS:
        assert f"{key}: agrees" in md
    assert "The expectation (isolator comparison" in md and "Criterion: " in md


def test_the_secondary_reading_of_records_counts_ties_and_never_changes_the_verdict():
    # the LRB and the EDF within 1% of each other: which one is "the" best flips with the record
    near = with_({"rfbi": (0.7, 0.10, 0.02), "lrb": (0.200, 0.30, 0.05), "edf": (0.201, 0.31, 0.04)})
    swapped = with_({"rfbi": (0.7, 0.10, 0.02), "lrb": (0.201, 0.30, 0.05), "edf": (0.200, 0.31, 0.04)})
    # (5 records of one order, 3 of the other: the mean's best is the LRB, 0.2004 against 0.2006;
    # 4 and 4 would tie the mean to round-off, where both count as best)
    f = iso.record_independent(table(near), suite([table(near)] * 5 + [table(swapped)] * 3))
    assert f.verdict == DISAGREES and f.numbers["tied"] == [True] * 3
    assert "holds in 3 of 3 configurations" in f.secondary
    rows = iso.comparison_rows(table(near), None)
    assert {r[2]: r[4] for r in rows if r[1] == "`rotor-rfbi-structure`"}["`edf`"] == "0.2-1.1"  # a tie is shown


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_tie_to_round_off_is_one_result_whichever_comes_out_lower(sign):
    """An EDF whose plate never slides is the LRB to round-off (1e-11 apart, the order
    changing with the machine's arithmetic): every finding reads the same in either order,
    and counts both as best; a real difference (1e-4) still ranks them."""
    def pair(d: float) -> dict:  # the LRB and the EDF the best, d apart (relative)
        return with_({"rfbi": (0.7, 0.10, 0.02), "lrb": (0.2, 0.30, 0.05), "edf": (0.2 * (1 + d), 0.31, 0.05 * (1 + d)),
                      "lead_rubber": (0.6, 0.32, 0.03)})

    found = {}
    for d in (sign * 1e-11, -sign * 1e-11):
        tables = {"isolators": table(pair(d)), "isolators-suite": suite([table(pair(-d))] * 3 + [table(pair(d))] * 5)}
        found[d] = {f.key: (f.verdict, f.computed, f.secondary, f.effect) for f in compute_comparisons(tables)}
    a, b = found.values()
    assert a == b
    verdict, observed = a["I-records"][:2]
    assert verdict == AGREES and "El Centro `edf` = `lrb`, suite mean `edf` = `lrb`, best on 8 of 8" in observed
    assert "lowest `edf` = `lrb` 0.20" in a["I-rfbi-best"][1]
    assert "next `edf` = `lrb` 0.050 m" in a["I-residual"][1]
    rows = iso.comparison_rows(table(pair(sign * 1e-11)), None)
    assert [r[2] for r in rows if r[1] == "`rotor-rfbi-structure`"][:2] == ["`edf`", "`lrb`"]  # by name
    # a difference the solver resolves is a ranking: the EDF 1e-4 above the LRB everywhere
    apart = {"isolators": table(pair(1e-4)), "isolators-suite": suite([table(pair(-1e-4))] * 3 + [table(pair(1e-4))] * 5)}
    f = iso.record_independent(apart["isolators"], apart["isolators-suite"])
    assert "El Centro `lrb`, suite mean `lrb`, best on 5 of 8" in f.computed and f.verdict == DISAGREES
    assert f.note == ""  # nothing tied: nothing said
    tied = iso.record_independent(table(pair(1e-11)), suite([table(pair(-1e-11))] * 3 + [table(pair(1e-11))] * 5))
    assert tied.note.startswith("Tied to round-off") and "El Centro `rotor-rfbi-structure`: `edf` = `lrb`, 1e-11 apart" in tied.note
    assert "on 24 (record, configuration) pairs of the suite" in tied.note



@pytest.mark.slow
def test_the_shipped_comparison_reads_the_same_under_round_off(tmp_path):
    """The whole isolator comparison (studies/isolators.yaml and isolators_suite.yaml, 1824
    rows) judged again with every peak, slip and residual moved by 1e-10 of itself, up or
    down at random (three draws): the round-off a machine's arithmetic may give. Every
    verdict, text and effect stays the same. The tables hold the tie this guards (the EDF
    and the LRB 1e-12 to 5e-11 apart on El Centro): before ties were one result, which of
    them came out best followed the draw, and I-records with it."""
    import numpy as np

    from rfbi_cli.report.collect import _with_constants
    from rfbi_cli.study.spec import load_study
    from rfbi_cli.study.store import ResultStore
    from rfbi_cli.study.sweep import sweep_study

    from ..conftest import ROOT

    tables = {}
    for name, file in (("isolators", "isolators.yaml"), ("isolators-suite", "isolators_suite.yaml")):
        study = load_study(ROOT / "studies" / file)
        out = tmp_path / name
        assert not sweep_study(study, out, jobs=2, progress=False).interrupted
        tables[name] = _with_constants(ResultStore(out).read(), study)
    ec = iso.summary(iso.measures(tables["isolators"]))
    assert any(len(iso.best_types(by_type)) > 1 for by_type in ec.values())  # the tie is there to be judged

    def judged(frames):
        return {f.key: (f.verdict, f.computed, f.effect, f.secondary) for f in compute_comparisons(frames)}

    base = judged(tables)
    columns = ["peak_disk_acc_g", "peak_slip_machine_m", "peak_slip_building_m", "residual_slip_machine_m",
               "residual_slip_building_m"]
    for seed in range(3):
        rng = np.random.default_rng(seed)
        moved = {}
        for name, frame in tables.items():
            frame = frame.copy()
            for c in columns:
                frame[c] = frame[c].to_numpy(float) * (1.0 + 1e-10 * rng.choice([-1.0, 1.0], len(frame)))
            moved[name] = frame
        assert judged(moved) == base, f"draw {seed}"
