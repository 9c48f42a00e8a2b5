"""Every finding's verdict flips with its tables: one table that should agree, one that should
disagree (and, where the issue named a defect, the table that used to pass wrongly).

The tables are synthetic: each is built so that the criterion (rfbi_cli/report/findings/criteria.py)
holds or fails by a clear margin, except the "defect" tables, which sit just short of the
minimum effect size (a 0.1% increase is not "raises").
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rfbi_cli.report import findings as fnd

from ..plots.test_plot import CONFS, MU, TS, friction_frame
from .test_report import eigen_set, mass_frame, scaled_frame, speed_frame

PEAK = "peak_disk_acc_g"
X = "building.total_mass_ratio"


def with_counts(frame: pd.DataFrame, n: int, slip: float = 0.01, residual: float = 0.001) -> pd.DataFrame:
    f = frame.copy()
    iso = f["configuration"] != "fixed"
    f["stick_to_slip_machine"] = np.where(iso, n, 0)
    f["slip_to_stick_machine"] = np.where(iso, n, 0)
    f["peak_slip_machine_m"] = np.where(iso, slip, 0.0)
    f["peak_slip_building_m"] = np.where(iso, slip, 0.0)
    f["residual_slip_machine_m"] = np.where(iso, residual, 0.0)
    f["residual_slip_building_m"] = np.where(iso, residual, 0.0)
    return f


def set_peak(frame: pd.DataFrame, confs, fn) -> pd.DataFrame:
    """``fn(row)`` as the peak of the rows of ``confs``."""
    f = frame.copy()
    sel = f["configuration"].isin(confs)
    f.loc[sel, PEAK] = [fn(r) for _, r in f[sel].iterrows()]
    return f


def like_fixed(frame: pd.DataFrame, factor: float = 1.0, where=lambda r: True) -> pd.DataFrame:
    fixed = frame[frame["configuration"] == "fixed"].set_index("case_index")[PEAK]
    return set_peak(frame, fnd.ISOLATED, lambda r: fixed[r["case_index"]] * factor if where(r) else r[PEAK])


def exceeding(factor: float) -> pd.DataFrame:
    frame = friction_frame(periods=(0.5, 0.8, 1.0, 1.2, 1.5), mus=(0.01, 0.15, 0.2))
    fixed = frame[frame["configuration"] == "fixed"].set_index("case_index")[PEAK]
    return set_peak(frame, fnd.MACHINE_ISOLATED,
                    lambda r: fixed[r["case_index"]] * factor if r[MU] >= 0.15 else r[PEAK])


def humps(periods, centres, width=0.12) -> dict[float, float]:
    return {t: 0.2 + sum(np.exp(-((t - c) / width) ** 2) for c in centres) for t in periods}


def spectrum(centres) -> pd.DataFrame:
    periods = np.round(np.arange(0.1, 2.01, 0.1), 3)
    shape = humps(periods, centres)
    return set_peak(friction_frame(periods=tuple(periods)), ["fixed"], lambda r: shape[r[TS]])


def fine_mass(peak_at) -> pd.DataFrame:
    rows = []
    for t in (0.2, 1.0):
        for m in (0.01, 0.2):
            for r in np.arange(5.0, 201.0, 5.0):
                for conf in CONFS:
                    rows.append({"configuration": conf, TS: t, MU: m, X: r, PEAK: peak_at(conf, t, m, r)})
    return pd.DataFrame(rows)


def resonant(conf, t, m, r):
    if conf == "rotor-rfbi-structure" and t == 1.0 and m == 0.01:
        return 1.0 + 2.0 * np.exp(-((r - 50) / 5) ** 2) + (1.0 if r >= 110 else 0.0)
    return 1.0


def flex_frame(peaks: dict[str, dict[float, float]], mu=0.2) -> pd.DataFrame:
    rows = [{"configuration": c, TS: t, MU: mu, "machine.shaft.ei_scale": s, PEAK: v, "status": "ok"}
            for c, by_t in peaks.items() for t, v in by_t.items() for s in (0.01, 1.0)]
    return pd.DataFrame(rows)


def damping_frame(large_cut: float, long_change: float) -> pd.DataFrame:
    rows = []
    p = "machine.bearing_damping_scale"
    for t in (0.1, 0.15, 0.5, 1.5, 2.0):
        for c in CONFS:
            light = (2.0 if t <= 0.15 else 0.5) * (1.0 if c == "fixed" else 0.5)
            heavy = light * (1 - large_cut) if t <= 0.15 else light * (1 + long_change if t > 1 else 1.0)
            rows += [{"configuration": c, TS: t, MU: 0.2, p: 1 / 3, PEAK: light, "status": "ok"},
                     {"configuration": c, TS: t, MU: 0.2, p: 1.0, PEAK: heavy, "status": "ok"}]
    return pd.DataFrame(rows)


def factors(f: dict[str, float], mu: float = 0.2) -> pd.DataFrame:
    rows = [{"configuration": "fixed", TS: 0.15, MU: mu, "machine.shaft.ei_scale": 0.01, PEAK: 2.0}]
    rows += [{"configuration": c, TS: 0.15, MU: mu, "machine.shaft.ei_scale": 0.01, PEAK: 2.0 / v} for c, v in f.items()]
    return pd.DataFrame(rows)


def rigidity_two_mu(exception_ratio: float) -> pd.DataFrame:
    k = "machine.bearing_stiffness_scale"
    rows = []
    for m in (0.01, 0.2):
        for t in (0.2, 0.5, 1.0):
            for c in CONFS:
                r = exception_ratio if (c == "rotor-rfbi-structure" and m == 0.01) else 1.0
                rows += [{"configuration": c, TS: t, MU: m, k: 1.0, PEAK: 1.0, "status": "ok"},
                         {"configuration": c, TS: t, MU: m, k: 0.01, PEAK: r, "status": "ok"}]
    return pd.DataFrame(rows)


def noisy_slip() -> pd.DataFrame:
    f = friction_frame()
    sel = f["configuration"] == "rotor-rfbi-structure-rfbi"
    rising = f[TS] <= 0.5
    f.loc[sel, "peak_slip_machine_m"] = np.where(rising[sel], f.loc[sel, MU], 1 - f.loc[sel, MU])
    return f


def rotor_at(*hz: float) -> dict:
    """The rotor's whirl frequencies at its operating speed, as ``shaft_checks`` gives them."""
    return {"rpm": 880.0, "frequencies_hz": list(hz), "threshold_rpm": 2150.0}


SHAFT = rotor_at(7.15)


def transitions(at_exceedances: int, elsewhere: int, slip_at_exceedances: bool = True) -> pd.DataFrame:
    """Machine-isolated peaks 1.2x fixed at mu = 0.2, T_s = 0.8 and 1.0 s only; the machine isolator's
    transition counts there and at the other points."""
    frame = friction_frame(periods=(0.5, 0.8, 1.0, 1.2, 1.5), mus=(0.01, 0.2))
    fixed = frame[frame["configuration"] == "fixed"].set_index("case_index")[PEAK]
    hit = (frame[MU] == 0.2) & frame[TS].isin([0.8, 1.0]) & frame["configuration"].isin(fnd.MACHINE_ISOLATED)
    frame.loc[hit, PEAK] = [1.2 * fixed[i] for i in frame.loc[hit, "case_index"]]
    iso = frame["configuration"].isin(fnd.MACHINE_ISOLATED)
    n = np.where(hit, at_exceedances, elsewhere)
    for col in ("stick_to_slip_machine", "slip_to_stick_machine", "reversals_machine"):
        frame[col] = np.where(iso, n, 0)
    if not slip_at_exceedances:
        frame.loc[hit, "slip_to_stick_machine"] = 0
    return frame


def heavier_amplifies(conf, t, m, r):
    """Isolated over fixed falls as the building gets heavier (a smaller mass ratio amplifies)."""
    return 1.0 if conf == "fixed" else 0.5 + 1.0 / r


def lighter_amplifies(conf, t, m, r):
    return 1.0 if conf == "fixed" else 0.5 + r / 400


FIVE = (0.01, 0.05, 0.1, 0.15, 0.2)
PAPER_EIGEN = {"fixed": 2150.0, "rotor-structure-rfbi": 2152.0, "rotor-rfbi-structure": 2140.0,
               "rotor-rfbi-structure-rfbi": 1990.0}

#: key -> (function, [argument tuples that agree], [argument tuples that disagree, including the tables
#: that passed only by a defect]). ``each(a, b)`` is [(a,), (b,)]: one-table cases.
def each(*frames) -> list[tuple]:
    return [(f,) for f in frames]


RSR, RRS, RRSR = fnd.ISOLATED
EI, CB, KB = "machine.shaft.ei_scale", "machine.bearing_damping_scale", "machine.bearing_stiffness_scale"
EIG3 = ("rotor", "fixed", "rotor-structure-rfbi")

CASES = {
    "C1a": (fnd.friction_raises_acceleration, each(friction_frame()),
            each(set_peak(friction_frame(), fnd.ISOLATED, lambda r: 1 / (1 + r[MU])),
                 set_peak(friction_frame(), fnd.ISOLATED, lambda r: 0.5 * (1 + 0.001 * r[MU])))),  # +0.02%: not "raises"
    "C1b": (fnd.friction_lowers_machine_slip, each(friction_frame()),
            each(friction_frame().assign(peak_slip_machine_m=lambda f: f[MU]))),
    "C1c": (fnd.no_trend_double_isolation_slip, each(noisy_slip()), each(friction_frame())),
    "C1d": (fnd.friction_influence_gradual, each(friction_frame(mus=FIVE)),
            each(set_peak(friction_frame(mus=FIVE), fnd.ISOLATED, lambda r: 1.0 if r[MU] >= 0.15 else 0.1))),
    "C1e": (fnd.small_friction_flat, each(set_peak(friction_frame(), fnd.ISOLATED, lambda r: 0.05 + 2 * r[MU])),
            each(friction_frame())),
    "F4-reduction": (fnd.isolation_reduces, each(friction_frame()), each(like_fixed(friction_frame()))),
    "F4-tuning": (fnd.tuning_region_best, each(set_peak(friction_frame(), [RRS], lambda r: 0.5 * r[PEAK])),
                  each(like_fixed(friction_frame()))),
    "F4-long-periods": (fnd.long_periods_little_change, each(like_fixed(friction_frame(), where=lambda r: r[TS] > 1)),
                        each(friction_frame())),
    "F4-double-isolation": (fnd.double_isolation_best_short,
                            each(set_peak(friction_frame(mus=FIVE), [RRSR], lambda r: 0.5 * r[PEAK])),
                            each(set_peak(friction_frame(mus=FIVE), [RRSR], lambda r: 2 * r[PEAK]))),
    "F4-exceptions": (fnd.figure4_exceptions, each(exceeding(1.2)),
                      each(exceeding(0.9), exceeding(1.01))),                    # +1%: not an exceedance
    "F4-mechanism": (fnd.exceedance_mechanism,
                     [(transitions(10, 2), None, None, None, fine_mass(heavier_amplifies))],
                     [(transitions(0, 0), None, None, None, fine_mass(lighter_amplifies)),     # no stick-slip at all
                      (transitions(2, 2, slip_at_exceedances=False), None, None, None,
                       fine_mass(lighter_amplifies))]),
    "F4-fixed-peaks": (fnd.fixed_dominant_peaks,
                       [(spectrum([0.4, 1.2]),), (spectrum([0.4, 1.2]), rotor_at(1 / 0.4, 1 / 1.2))],
                       [(spectrum([0.8]),), (friction_frame(),),
                        (spectrum([0.4, 1.2]), rotor_at(7.15, 21.97))]),  # two peaks, neither tuned to the rotor
    "F5-slip-small": (fnd.slips_insignificant, each(with_counts(friction_frame(), 1)),
                      each(with_counts(friction_frame(), 1, slip=0.26, residual=0.066))),
    "cost": (fnd.double_isolation_unnecessary, each(friction_frame()), each(like_fixed(friction_frame()))),
    "C2": (fnd.mass_ratio_insignificant, each(mass_frame(False)), each(mass_frame(True))),
    "F6a-constant": (fnd.rotor_structure_rfbi_constant, each(mass_frame(False)), each(mass_frame(True))),
    "F6b-resonance": (fnd.resonance_and_jump, each(fine_mass(resonant)),
                      each(fine_mass(lambda c, t, m, r: 2.0 - r / 200))),
    "F6-compare": (fnd.period_comparisons, each(fine_mass(lambda c, t, m, r: 1.5 if t == 1.0 else 1.0)),
                   each(fine_mass(lambda *a: 1.0), fine_mass(lambda c, t, m, r: 1.001 if t == 1.0 else 1.0))),
    "C3a": (fnd.flexible_shaft_increases, each(scaled_frame(EI, {c: 1.5 for c in CONFS})),
            each(scaled_frame(EI, {c: 0.7 for c in CONFS}), scaled_frame(EI, {c: 1.001 for c in CONFS}))),
    "F7-factors": (fnd.reduction_factors, each(factors(fnd.PAPER_FACTORS)),
                   each(factors({c: 0.8 for c in fnd.PAPER_FACTORS}),
                        factors({RSR: 3.0, RRS: 2.0, RRSR: 1.2}),                # reductions, in the wrong order
                        factors({RSR: 1.02, RRS: 1.03, RRSR: 1.04}))),           # 2-4% "reductions": not partly
    "F7-single-peak": (fnd.flexible_single_peak,
                       each(flex_frame({c: humps((0.1, 0.15, 0.2, 0.25, 0.3, 0.35), [0.2], 0.04) for c in CONFS})),
                       each(flex_frame({c: humps((0.1, 0.15, 0.2, 0.25, 0.3, 0.35), [0.15, 0.3], 0.03)
                                        for c in CONFS}))),
    "F7-exceed": (fnd.flexible_exceedances,
                  each(flex_frame({"fixed": {0.2: 1.0, 0.5: 1.0}, **{c: {0.2: 1.2, 0.5: 0.5} for c in fnd.ISOLATED}})),
                  each(flex_frame({"fixed": {0.2: 1.0, 0.5: 1.0}, **{c: {0.2: 1.01, 0.5: 0.5} for c in fnd.ISOLATED}}))),
    "C3b": (fnd.bearing_damping_matters, each(scaled_frame(CB, {c: 1.5 for c in CONFS})),
            each(scaled_frame(CB, {c: 0.7 for c in CONFS}),
                 scaled_frame(CB, {c: 1.001 for c in CONFS}))),                   # +0.1%: not "raises"
    "F9-large-peaks": (fnd.damping_large_peaks, each(damping_frame(0.15, 0.0)),
                       each(damping_frame(0.0, 0.0), damping_frame(0.15, 0.3))),
    "C3c": (fnd.bearing_rigidity_insignificant, each(scaled_frame(KB, {}), rigidity_two_mu(0.7)),
            each(scaled_frame(KB, {c: 1.5 for c in CONFS}))),
    "C4": (fnd.instability_cause,
           [(eigen_set({c: 2152.0 for c in EIG3}), eigen_set({c: None for c in EIG3}),
             speed_frame(100.0, False, "diverged"))],
           [(eigen_set({c: None for c in EIG3}), eigen_set({c: 2000.0 for c in EIG3}), speed_frame(0.5, True, "ok"))]),
    "F10-threshold": (fnd.threshold_speed, each(eigen_set(PAPER_EIGEN)), each(eigen_set({RSR: 2600.0}))),
    "F10-other-shaft": (fnd.other_shaft_check,
                        [(friction_frame(), friction_frame(), SHAFT, SHAFT)],
                        [(friction_frame(), with_counts(like_fixed(friction_frame(), 2.0), 0, slip=0.3, residual=0.1),
                          SHAFT, SHAFT),
                         (friction_frame(), friction_frame(), SHAFT, {**SHAFT, "threshold_rpm": 2300.0})]),
    "F10-same": (fnd.thresholds_like_fixed, each(eigen_set(PAPER_EIGEN)),
                 each(eigen_set({"fixed": 2150.0, RSR: 1800.0, RRS: 1800.0, RRSR: 2150.0}))),
    "F11": (fnd.speed_histories, each(speed_frame(100.0, False, "diverged")),
            each(speed_frame(0.3, True, "ok").assign(status=["diverged", "ok"], bounded=[False, True]))),
}

# the suite study (issue 15): the ranking over records, on tables of test_suite_finding
from .test_suite_finding import GOOD, SWAPPED, _table as _suite_table  # noqa: E402

CASES["S-ranking"] = (fnd.ranking_over_records, each(_suite_table({f"r{i}": GOOD for i in range(8)})),
                      each(_suite_table({"a": GOOD, "b": SWAPPED, "c": SWAPPED, "d": SWAPPED})))


def test_every_finding_has_a_flip_case_and_a_criterion():
    keys = {fn(*(None for _ in needs)).key for fn, needs in fnd.FINDINGS}
    assert keys == set(CASES) == set(fnd.CRITERIA)


@pytest.mark.parametrize("key", sorted(CASES))
def test_verdict_flips(key):
    fn, agree, disagree = CASES[key]
    for args in agree:
        f = fn(*args)
        assert f.key == key and f.verdict == fnd.AGREES, (f.computed, f.effect)
        assert f.criterion and f.effect, "each finding shows its criterion and effect size"
        assert not f.physics                                        # only where tool and paper differ
    for args in disagree:
        g = fn(*args)
        assert g.verdict == fnd.DISAGREES, (g.computed, g.effect)


def test_secondary_readings_never_change_a_verdict():
    # mass ratio: every isolated curve varies only below 20 (flat over the heavier buildings)
    def low_only(c, t, m, r):
        return 1.0 + (1.0 if (c != "fixed" and r < 20) else 0.0)
    f = fnd.mass_ratio_insignificant(fine_mass(low_only))
    assert f.verdict == fnd.DISAGREES and "100% of the curves are flat over the heavier" in f.secondary
    # exceedances away from the paper's points are listed, not counted
    frame = friction_frame(periods=(0.5, 0.8, 1.0, 1.2, 1.5), mus=(0.01, 0.15, 0.2))
    late = set_peak(frame, fnd.MACHINE_ISOLATED, lambda r: 5.0 if (r[MU] == 0.2 and r[TS] == 1.5) else r[PEAK])
    g = fnd.figure4_exceptions(late)
    assert g.verdict == fnd.DISAGREES and "1.5" in g.secondary


def test_agreement_by_construction_is_labelled():
    f = fnd.threshold_speed(eigen_set(PAPER_EIGEN))
    assert f.verdict == fnd.AGREES and "chosen" in f.by_construction
    assert not fnd.thresholds_like_fixed(eigen_set(PAPER_EIGEN)).by_construction


def test_differences_say_which_is_more_plausible():
    f = fnd.bearing_damping_matters(scaled_frame("machine.bearing_damping_scale", {c: 1.001 for c in CONFS}))
    assert f.verdict == fnd.DISAGREES and "More plausible" in f.physics and "Settle it" in f.physics


def test_the_resonance_needs_a_fine_grid():
    assert fnd.resonance_and_jump(mass_frame(True)).verdict == fnd.MISSING      # mass ratios 5, 20, 50, 200


def test_partly_when_some_parts_hold():
    assert fnd.bearing_rigidity_insignificant(rigidity_two_mu(1.0)).verdict == fnd.PARTLY   # the exception did not drop
    assert fnd.resonance_and_jump(fine_mass(lambda *a: 1.0)).verdict == fnd.PARTLY       # flat, but no peak or jump
    assert fnd.speed_histories(speed_frame(0.3, True, "ok")).verdict == fnd.PARTLY
    assert fnd.figure4_exceptions(exceeding(1.2).pipe(
        lambda f: set_peak(f, [RRS], lambda r: 0.3 if r[TS] != 0.5 else r[PEAK]))).verdict == fnd.PARTLY


def test_time_domain_thresholds_are_a_secondary_reading():
    model = eigen_set({"fixed": 2152.0, RSR: 2152.0, RRS: 1992.0, RRSR: 1992.0})
    stability = {"time": {c: {"low": 2150.0, "high": 2175.0, "status": "found"} for c in fnd.ISOLATED},
                 "linearised": {c: {"stick": 2152.0} for c in fnd.ISOLATED}}
    bare, timed = fnd.thresholds_like_fixed(model), fnd.thresholds_like_fixed(model, stability)
    assert bare.verdict == timed.verdict == fnd.PARTLY
    assert not bare.secondary and "2162 rpm" in timed.secondary and "`stick`" in timed.secondary


def test_the_mechanism_is_judged_in_parts():
    f = fnd.exceedance_mechanism(transitions(10, 2))                       # (c) without a mass-ratio table
    assert f.verdict == fnd.PARTLY and "(c) not judged" in f.effect and "(a) holds; (b) holds" in f.effect
    g = fnd.exceedance_mechanism(transitions(2, 2), None, None, None, fine_mass(heavier_amplifies))
    assert g.verdict == fnd.PARTLY and "(b) fails" in g.effect              # as many transitions elsewhere
    h = fnd.exceedance_mechanism(friction_frame().assign(stick_to_slip_machine=1, slip_to_stick_machine=1))
    assert h.verdict == fnd.MISSING                                         # no exceedance, no mass ratio
    # the exceedances of the shaft study count too (Figure 7's exceptions), grouped by EI scale
    shaft = transitions(10, 2).assign(**{"machine.shaft.ei_scale": 0.01})
    stiff = with_counts(friction_frame(periods=(0.5, 0.8, 1.0, 1.2, 1.5), mus=(0.01, 0.2)), 2)
    shaft = pd.concat([shaft, stiff.assign(**{"machine.shaft.ei_scale": 1.0})])    # EI: no exceedance
    k = fnd.exceedance_mechanism(None, shaft, None, None, fine_mass(heavier_amplifies))
    assert k.verdict == fnd.AGREES and "ei_scale 0.01" in k.computed


def test_the_resonance_part_needs_the_largest_interior_peak_tuned():
    tuned = fnd.fixed_dominant_peaks(spectrum([0.4, 1.2]), rotor_at(1 / 0.45))   # within 15% of 0.4 s
    assert tuned.verdict == fnd.AGREES and tuned.numbers["resonance"]
    off = fnd.fixed_dominant_peaks(spectrum([0.4, 1.2]), rotor_at(1 / 0.6, 1 / 0.8))
    assert off.verdict == fnd.DISAGREES and off.numbers["resonance"] is False
    # a spectrum falling from the grid's first period has no peak to explain
    falling = set_peak(friction_frame(periods=(0.1, 0.2, 0.3, 0.5)), ["fixed"], lambda r: 1 / r[TS])
    assert fnd.fixed_dominant_peaks(falling, rotor_at(10.0)).numbers["resonance"] is False


def test_the_other_shaft_compares_like_with_like():
    f = fnd.other_shaft_check(friction_frame(), like_fixed(friction_frame()), SHAFT, SHAFT)
    assert f.verdict == fnd.PARTLY and f.numbers["changed"]                 # 7 of 13 kept
    assert "F10-other-shaft" not in f.numbers["verdicts"]                   # it does not judge itself
    assert fnd.other_shaft_check(friction_frame(), None, SHAFT, SHAFT).verdict == fnd.MISSING
    # the other studies rerun: a secondary reading, never the verdict
    flat, humped = mass_frame(False), mass_frame(True)
    same = fnd.other_shaft_check(friction_frame(), friction_frame(), SHAFT, SHAFT, {"mass_ratio": (flat, flat)})
    moved = fnd.other_shaft_check(friction_frame(), friction_frame(), SHAFT, SHAFT, {"mass_ratio": (flat, humped)})
    assert same.verdict == moved.verdict == fnd.AGREES
    assert "C2" in same.numbers["secondary_verdicts"] and "`C2` agrees -> " not in same.secondary
    assert "`C2` agrees -> " in moved.secondary and "F10-threshold" not in moved.numbers["secondary_verdicts"]


def test_every_finding_can_say_which_is_more_plausible():
    from rfbi_cli.report.findings.base import PHYSICS

    missing = set(fnd.CRITERIA) - set(PHYSICS)
    assert not missing, missing
    assert all("Settle it" in text for text in PHYSICS.values())
