"""`rfbi report`: the findings are computed from the tables (change a table, the verdict
changes), the document renders, and a tiny end-to-end report is written."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rfbi_cli.model.eigen import EigenResult
from rfbi_cli.report import findings as fnd
from rfbi_cli.report.document import Bullets, Document, Heading, Image, Para, Table, to_html, to_markdown

from ..conftest import assert_input_error
from ..plots.test_plot import CONFS, MU, TS, friction_frame, rfbi  # noqa: F401 (rfbi: a fixture)

PEAK = "peak_disk_acc_g"


def verdict(fn, *tables) -> str:
    return fn(*tables).verdict


# ------------------------------------------------------------------- friction (Figures 4-5)

def test_friction_trend_verdicts_follow_the_table():
    frame = friction_frame()
    assert verdict(fnd.friction_raises_acceleration, frame) == fnd.AGREES
    flipped = frame.copy()
    iso = flipped["configuration"] != "fixed"
    flipped.loc[iso, PEAK] = flipped.loc[iso, PEAK] / (1 + 20 * flipped.loc[iso, MU]) ** 2
    assert verdict(fnd.friction_raises_acceleration, flipped) == fnd.DISAGREES
    one = frame.copy()
    sel = one["configuration"] == "rotor-rfbi-structure"
    one.loc[sel, PEAK] = 1.0 - one.loc[sel, MU]
    assert verdict(fnd.friction_raises_acceleration, one) == fnd.PARTLY


def test_machine_slip_trends():
    frame = friction_frame()   # the slip falls with mu in both machine-isolated configurations
    assert verdict(fnd.friction_lowers_machine_slip, frame) == fnd.AGREES
    assert verdict(fnd.no_trend_double_isolation_slip, frame) == fnd.DISAGREES   # a systematic trend
    noisy = frame.copy()
    sel = noisy["configuration"] == "rotor-rfbi-structure-rfbi"
    rising = noisy[TS] <= 0.5                               # up with mu at two periods, down at two
    noisy.loc[sel, "peak_slip_machine_m"] = np.where(rising[sel], noisy.loc[sel, MU], 1 - noisy.loc[sel, MU])
    assert verdict(fnd.no_trend_double_isolation_slip, noisy) == fnd.AGREES


def test_isolation_reduction_and_small_friction_flatness():
    frame = friction_frame()
    f = fnd.isolation_reduces(frame)
    assert f.verdict == fnd.AGREES and "`rotor-rfbi-structure`" in f.computed
    same = frame.copy()
    fixed = same[same["configuration"] == "fixed"].set_index(["case_index"])[PEAK]
    same[PEAK] = same["case_index"].map(fixed)          # every configuration = fixed
    assert verdict(fnd.isolation_reduces, same) == fnd.DISAGREES
    assert verdict(fnd.small_friction_flat, frame) == fnd.DISAGREES   # isolated = fixed x 0.22: fixed's shape
    flat = frame.copy()
    iso = flat["configuration"] != "fixed"
    flat.loc[iso, PEAK] = 0.05 + 2 * flat.loc[iso, MU]                 # independent of T_s
    assert verdict(fnd.small_friction_flat, flat) == fnd.AGREES


def test_figure4_exceptions_found_where_the_paper_has_them():
    periods = (0.5, 0.8, 1.0, 1.2, 1.5)
    frame = friction_frame(periods=periods, mus=(0.01, 0.15, 0.2))
    assert verdict(fnd.figure4_exceptions, frame) == fnd.DISAGREES     # isolated always below fixed
    up = frame.copy()
    fixed = up[up["configuration"] == "fixed"].set_index("case_index")[PEAK]
    sel = up["configuration"].isin(fnd.MACHINE_ISOLATED) & (up[MU] >= 0.15)
    up.loc[sel, PEAK] = up.loc[sel, "case_index"].map(fixed) * 1.2
    f = fnd.figure4_exceptions(up)
    assert f.verdict == fnd.AGREES, f.computed
    assert f.numbers["hits"] == f.numbers["paper_points"]
    late = frame.copy()
    sel = late["configuration"].isin(fnd.MACHINE_ISOLATED) & (late[MU] == 0.2) & (late[TS] == 1.5)
    late.loc[sel, PEAK] = 5.0                              # exceptions, but not at the paper's periods
    assert verdict(fnd.figure4_exceptions, late) == fnd.DISAGREES     # listed as a secondary reading only


def test_gradual_and_double_isolation():
    frame = friction_frame(mus=(0.01, 0.05, 0.1, 0.15, 0.2))
    assert verdict(fnd.friction_influence_gradual, frame) == fnd.AGREES          # linear in mu
    jump = frame.copy()
    iso = jump["configuration"] != "fixed"
    jump.loc[iso, PEAK] = np.where(jump.loc[iso, MU] >= 0.15, 1.0, 0.1)
    assert verdict(fnd.friction_influence_gradual, jump) == fnd.DISAGREES
    best = frame.copy()
    sel = best["configuration"] == "rotor-rfbi-structure-rfbi"
    best.loc[sel, PEAK] *= 0.5
    assert verdict(fnd.double_isolation_best_short, best) == fnd.AGREES
    worst = frame.copy()
    sel = worst["configuration"] == "rotor-rfbi-structure-rfbi"
    worst.loc[sel, PEAK] *= 2.0
    assert verdict(fnd.double_isolation_best_short, worst) == fnd.DISAGREES


# ------------------------------------------------------------------- mass ratio, shaft, bearings

def mass_frame(sensitive: bool) -> pd.DataFrame:
    rows = []
    for t in (0.2, 1.0):
        for m in (0.01, 0.2):
            for r in (5.0, 20.0, 50.0, 200.0):
                for conf in CONFS:
                    peak = 0.5 + m
                    if sensitive and conf != "fixed":
                        peak *= r / 50.0
                    rows.append({"configuration": conf, TS: t, MU: m, "building.total_mass_ratio": r, PEAK: peak})
    return pd.DataFrame(rows)


def test_mass_ratio_verdict_follows_the_table():
    assert verdict(fnd.mass_ratio_insignificant, mass_frame(False)) == fnd.AGREES
    f = fnd.mass_ratio_insignificant(mass_frame(True))
    assert f.verdict == fnd.DISAGREES and "most sensitive" in f.computed and f.note


def scaled_frame(param: str, factor_of: dict[str, float], periods=(0.1, 0.15, 0.5, 1.0)) -> pd.DataFrame:
    """``param`` in {changed, 1}: the peak with the changed value is ``factor_of[conf]`` times the base."""
    changed = 0.01 if param != "machine.bearing_damping_scale" else 1 / 3
    rows = []
    for scale in (changed, 1.0):
        for t in periods:
            for conf in CONFS:
                base = 1.0 if conf == "fixed" else 0.4
                rows.append({"configuration": conf, param: scale, TS: t, MU: 0.1, "status": "ok",
                             PEAK: base * (factor_of.get(conf, 1.0) if scale == changed else 1.0)})
    return pd.DataFrame(rows)


def test_shaft_bearing_verdicts_follow_the_tables():
    up = {c: 1.5 for c in CONFS}
    down = {c: 0.7 for c in CONFS}
    ei = "machine.shaft.ei_scale"
    assert verdict(fnd.flexible_shaft_increases, scaled_frame(ei, up)) == fnd.AGREES
    assert verdict(fnd.flexible_shaft_increases, scaled_frame(ei, down)) == fnd.DISAGREES
    assert verdict(fnd.flexible_shaft_increases, scaled_frame(ei, {"fixed": 1.5})) == fnd.PARTLY
    c = "machine.bearing_damping_scale"
    assert verdict(fnd.bearing_damping_matters, scaled_frame(c, up)) == fnd.AGREES
    assert verdict(fnd.bearing_damping_matters, scaled_frame(c, down)) == fnd.DISAGREES
    k = "machine.bearing_stiffness_scale"
    assert verdict(fnd.bearing_rigidity_insignificant, scaled_frame(k, {})) == fnd.AGREES
    assert verdict(fnd.bearing_rigidity_insignificant, scaled_frame(k, up)) == fnd.DISAGREES


def test_reduction_factors_compare_with_the_paper():
    def frame(factors: dict[str, float], mu: float = 0.2) -> pd.DataFrame:
        rows = [{"configuration": "fixed", TS: 0.15, MU: mu, "machine.shaft.ei_scale": 0.01, PEAK: 2.0}]
        rows += [{"configuration": c, TS: 0.15, MU: mu, "machine.shaft.ei_scale": 0.01, PEAK: 2.0 / f}
                 for c, f in factors.items()]
        return pd.DataFrame(rows)

    f = fnd.reduction_factors(frame(fnd.PAPER_FACTORS))
    assert f.verdict == fnd.AGREES
    assert f.numbers["factors"][0.2]["rotor-rfbi-structure"] == pytest.approx(1.60)
    wrong = {"rotor-structure-rfbi": 3.0, "rotor-rfbi-structure": 2.0, "rotor-rfbi-structure-rfbi": 1.2}
    assert verdict(fnd.reduction_factors, frame(wrong)) == fnd.DISAGREES      # reductions, in the wrong order
    ordered = {"rotor-structure-rfbi": 1.2, "rotor-rfbi-structure": 3.0, "rotor-rfbi-structure-rfbi": 4.0}
    assert verdict(fnd.reduction_factors, frame(ordered)) == fnd.PARTLY       # the paper's order, not its numbers
    amplified = {c: 0.8 for c in fnd.PAPER_FACTORS}
    assert verdict(fnd.reduction_factors, frame(amplified)) == fnd.DISAGREES
    # the supplementary table at another mu can supply the agreeing case
    assert verdict(fnd.reduction_factors, pd.concat([frame(wrong, 0.1), frame(fnd.PAPER_FACTORS, 0.01)])) == fnd.AGREES


# ------------------------------------------------------------------- speed (Figures 10-11)

def eigen_table(conf: str, threshold: float | None) -> EigenResult:
    rpm = np.array([500.0, 3000.0])
    mr = np.array([-1.0, 1.0]) if threshold else np.array([-1.0, -0.5])
    modes = pd.DataFrame({"rpm": rpm, "mode": 1, "damped_frequency_hz": 10.0, "whirl": "forward", "max_real_part": mr})
    return EigenResult.from_frame(modes, {"configuration": conf, "threshold_speed_rpm": threshold,
                                          "threshold_status": "found" if threshold else "stable"})


def eigen_set(thresholds: dict[str, float | None]) -> dict[str, EigenResult]:
    return {c: eigen_table(c, t) for c, t in thresholds.items()}


def test_threshold_findings_follow_the_eigen_tables():
    paper = eigen_set({"fixed": 2150.0, "rotor-structure-rfbi": 2152.0, "rotor-rfbi-structure": 2140.0,
                       "rotor-rfbi-structure-rfbi": 1990.0})
    assert verdict(fnd.threshold_speed, paper) == fnd.AGREES
    assert verdict(fnd.thresholds_like_fixed, paper) == fnd.AGREES
    model = eigen_set({"fixed": 2152.0, "rotor-structure-rfbi": 2152.0, "rotor-rfbi-structure": 1992.0,
                       "rotor-rfbi-structure-rfbi": 1992.0})
    f = fnd.thresholds_like_fixed(model)
    assert f.verdict == fnd.PARTLY and "model-choices" in f.note
    far = eigen_set({"fixed": 2600.0, "rotor-structure-rfbi": 2600.0})
    assert verdict(fnd.threshold_speed, far) == fnd.DISAGREES
    assert verdict(fnd.threshold_speed, eigen_set({"rotor-structure-rfbi": 2300.0})) == fnd.PARTLY


def speed_frame(peak_2300: float, bounded: bool, status: str) -> pd.DataFrame:
    return pd.DataFrame({"configuration": "rotor-structure-rfbi", "machine.speed_rpm": [1200.0, 2300.0],
                         PEAK: [0.4, peak_2300], "bounded": [True, bounded], "status": ["ok", status],
                         "message": ["", "x"], "uplift_building": [False, False],
                         "min_normal_building_n": [1e5, 1e5]})


def test_instability_and_histories_follow_the_tables():
    eig = eigen_set({c: 2152.0 for c in ("rotor", "fixed", "rotor-structure-rfbi")})
    sym = eigen_set({c: None for c in eig})
    unbounded = speed_frame(100.0, False, "diverged")
    assert verdict(fnd.speed_histories, unbounded) == fnd.AGREES
    assert verdict(fnd.instability_cause, eig, sym, unbounded) == fnd.AGREES
    bounded = speed_frame(0.5, True, "ok")
    assert verdict(fnd.speed_histories, bounded) == fnd.PARTLY
    assert verdict(fnd.instability_cause, eig, sym, bounded) == fnd.PARTLY
    still_unstable = eigen_set({c: 2000.0 for c in eig})      # symmetrised stiffness did not cure it
    assert verdict(fnd.instability_cause, eig, still_unstable, unbounded) == fnd.PARTLY
    assert verdict(fnd.speed_histories, None) == fnd.MISSING


def test_compute_findings_marks_missing_tables():
    found = fnd.compute_findings({"friction": friction_frame()})
    by_key = {f.key: f for f in found}
    assert by_key["C1a"].verdict == fnd.AGREES
    assert by_key["C2"].verdict == fnd.MISSING and by_key["F10-threshold"].verdict == fnd.MISSING
    assert len(found) == len(fnd.FINDINGS) and all(f.title for f in found)


# ------------------------------------------------------------------- the document and the command

def test_document_renders_markdown_and_html():
    doc = Document("T")
    doc.add(Heading("A <b>"), Para("x `code` & y"), Bullets(["one", "two"]), Table(["h|1", "v"], [["a", "agrees"]]),
            Image("f.png", "cap"))
    md = to_markdown(doc)
    assert md.startswith("# T\n") and "## A <b>" in md and "| h\\|1 | v |" in md and "![cap](f.png)" in md
    page = to_html(doc, fnd.VERDICTS)
    assert "<h2 id=\"a-b\">A &lt;b&gt;</h2>" in page and "<code>code</code> &amp; y" in page
    assert '<td class="agrees">agrees</td>' in page and '<img src="f.png"' in page


def test_html_has_a_viewport_and_alt_texts_without_code_marks():
    doc = Document("T")
    doc.add(Image("f.png", "`peak_disk_acc_g` against `building.period`"))
    page = to_html(doc)
    assert '<meta name="viewport" content="width=device-width, initial-scale=1">' in page.split("</head>")[0]
    assert 'alt="peak_disk_acc_g against building.period"' in page
    assert "<figcaption><code>peak_disk_acc_g</code> against" in page  # the caption keeps its code
    assert "![peak_disk_acc_g against building.period](f.png)" in to_markdown(doc)


STUDY = """\
name: friction
description: a tiny friction study
configurations: [fixed, rotor-rfbi-structure]
set:
  excitation.duration: 2.0
sweep:
  grid:
    - building.period: [0.2, 0.5]
    - zip:
        isolators.machine.mu: [0.05, 0.2]
        isolators.building.mu: [0.05, 0.2]
"""


def test_tiny_report_end_to_end(tmp_path):
    from rfbi_cli.report import build_report

    studies = tmp_path / "studies"
    studies.mkdir()
    (studies / "friction.yaml").write_text(STUDY)
    out, results = tmp_path / "report", tmp_path / "results"
    quick = {"tolerance": 1000.0, "tail": 1.0, "duration": 1.0}            # the time-domain check, cheap
    res = build_report(studies, out, results_dir=results, rpm=np.array([1000.0, 2000.0, 2500.0]), jobs=1,
                       time_check=quick)
    md = (out / "index.md").read_text()
    assert "## The paper's findings" in md and "## Run metadata" in md
    for ref in res.figures:
        assert (out / ref.file).is_file() and f"]({ref.file})" in md
    names = {r.file for r in res.figures}
    assert {"friction-disk-acceleration.png", "eigen-campbell-stability.png"} <= names
    by_key = {f.key: f for f in res.findings}
    assert by_key["C2"].verdict == fnd.MISSING                  # no mass-ratio study here
    assert by_key["C1a"].verdict in (fnd.AGREES, fnd.PARTLY, fnd.DISAGREES)
    assert by_key["F10-threshold"].verdict != fnd.MISSING
    assert (results / "friction").is_dir() and (results / "eigen" / "fixed.parquet").is_file()
    assert "<h2 id=\"the-paper-s-findings\">" in (out / "index.html").read_text()
    assert (results / "eigen" / "stability.json").is_file() and "time domain" in md
    assert "Criterion:" in md and "Effect size:" in md and "Seismic Protection of Flexible Rotating" in md
    again = build_report(studies, out, results_dir=results, rpm=np.array([1000.0, 2000.0, 2500.0]), jobs=1,
                         time_check=quick)
    assert all(s.sweep.ran == 0 for s in again.sweeps)           # resumed: nothing reruns
    assert [f.verdict for f in again.findings] == [f.verdict for f in res.findings]


def test_report_bad_input(tmp_path, rfbi):  # noqa: F811 (the fixture)
    assert_input_error(rfbi("report", str(tmp_path / "none"), "--out", str(tmp_path / "r")), "no such study")
    (tmp_path / "empty").mkdir()
    assert_input_error(rfbi("report", str(tmp_path / "empty"), "--out", str(tmp_path / "r")), "no study files")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "x.yaml").write_text("name: x\nsweep:\n  building.perio: [0.2]\n")
    assert_input_error(rfbi("report", str(tmp_path / "bad"), "--out", str(tmp_path / "r")), "x.yaml",
                       "building.period")


def test_the_critical_speed_table_leaves_out_building_modes():
    from types import SimpleNamespace

    from rfbi_cli.model.eigen import CriticalSpeed
    from rfbi_cli.report.build import critical_table

    crit = [CriticalSpeed(836.0, 5, 13.9, "forward", 0.01), CriticalSpeed(1159.0, 6, 19.3, "backward", 0.98)]
    table = critical_table({"rotor-structure-rfbi": SimpleNamespace(critical_speeds=crit)})
    assert table.rows == [["`rotor-structure-rfbi`", "1159 (B, mode 6)"]]


def test_rows_unstable_or_in_contact_are_listed_per_study():
    from types import SimpleNamespace

    from rfbi_cli.report.build import linear_rows_table

    flex = pd.DataFrame({"configuration": ["fixed", "fixed", "fixed", "rotor-structure-rfbi"],
                         "linear_stable": [False, True, False, True],
                         "linear_max_real_1_s": [0.002, -1.0, 0.007, -0.5],
                         "journal_contact": [False, False, True, False]})
    calm = flex.assign(linear_stable=True, journal_contact=False)
    table = linear_rows_table({"shaft": SimpleNamespace(frame=flex), "calm": SimpleNamespace(frame=calm)})
    assert table.rows == [["`shaft`", "`fixed`", "2 of 3", "0.007", "1"]]
