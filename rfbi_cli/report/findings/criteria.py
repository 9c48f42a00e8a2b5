"""The criteria of every finding, declared as data before any result is read.

Each claim of the paper gets one :class:`Criterion`: the rule that turns the results
tables into a verdict, with its minimum effect size (a claim that something "raises" the
peak needs it at least 5% higher, not 0.1%). The functions of the study modules read their
thresholds from here and nowhere else; the report prints each criterion beside its
finding. A rule thought of after the results were seen is a ``secondary`` reading: it is
printed, but it never changes the verdict.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Criterion:
    """The rule of one finding.

    Attributes
    ----------
    key : str
        The finding's key.
    rule : str
        The rule, in words, as the report prints it.
    min_effect : float
        The smallest effect that counts (a relative change, a share, a correlation: the
        rule says which); 0 where the rule is a tolerance instead.
    tolerance : float
        A tolerance the rule uses (a relative distance to the paper's number), 0 if none.
    secondary : str
        A reading added after the results were seen: shown, never part of the verdict.
    """

    key: str
    rule: str
    min_effect: float = 0.0
    tolerance: float = 0.0
    secondary: str = ""


#: Shared thresholds (each used by the criteria below).
TREND = 0.8            # |Spearman rho| of a systematic trend
NO_TREND = 0.5         # |rho| below this: no systematic trend
CONSIDERABLE = 0.8     # isolated/fixed at most this: considerably lower (20% or more)
MATERIAL = 0.05        # the smallest relative change that counts as "raises", "lowers", "exceeds"
ROUND_OFF = 1e-6       # values this close (relative) are one result: round-off, not a ranking
                       # (added 2026-12-24, after the data: see report/findings/isolators.py)
INSIGNIFICANT = 0.10   # a change of at most 10%: no significant effect
FLAT_SPREAD = 0.25     # (max - min)/median at most this: a flat curve
IN_GENERAL = 0.6       # "in general": at 60% or more of the periods
NUMBER_TOL = 0.25      # a number agrees within 25% of the paper's
SPEED_TOL = 0.03       # a speed agrees within 3%
SAME_SPEED = 0.02      # two speeds are almost identical within 2%
PROMINENCE = 0.20      # a dominant peak stands 20% of the curve's maximum above its neighbouring minima
SLIP_SMALL_M = 0.05    # an insignificant slip: peak at most 5 cm
RESIDUAL_SMALL_M = 0.01  # and a residual offset at most 1 cm
SHORT_PERIOD = 0.5     # the high-amplification range T_s < 0.5 s (the paper's)
LONG_PERIOD = 1.0      # the higher-period range T_s > 1.0 s (the paper's)


def _c(key: str, rule: str, **kw: float | str) -> Criterion:
    return Criterion(key, rule, **kw)  # type: ignore[arg-type]


_ALL = [
    # friction (Figures 4-5, Conclusion 1)
    _c("C1a", f"agrees when, for every isolated configuration, the median over T_s of Spearman's rank correlation "
              f"between mu and the peak is >= {TREND:g} and the peak at the largest mu is at least "
              f"{100 * MATERIAL:.0f}% above that at the smallest (median over T_s); partly for some; disagrees for none.",
       min_effect=MATERIAL),
    _c("C1b", f"agrees when the median rank correlation between mu and the peak machine slip of `rotor-rfbi-structure` "
              f"is <= -{TREND:g} and the slip at the largest mu is at least {100 * MATERIAL:.0f}% below that at the "
              "smallest; otherwise disagrees.", min_effect=MATERIAL),
    _c("C1c", f"agrees when the median |rank correlation| between mu and the machine slip of "
              f"`rotor-rfbi-structure-rfbi` is < {NO_TREND:g}; disagrees when >= {TREND:g}; partly between."),
    _c("C1d", "agrees when, for every isolated configuration, no single step of the mu grid takes more than half "
              "of the total change of the median peak; partly for some; disagrees for none."),
    _c("C1e", f"agrees when the coefficient of variation over T_s at the smallest mu is <= {FLAT_SPREAD:g} for "
              "every isolated configuration; partly for some; disagrees for none."),
    _c("F4-reduction", f"agrees when the median isolated/fixed ratio over T_s <= 1 s is <= {CONSIDERABLE:g} for "
                       "every isolated configuration; partly for some; disagrees for none.",
       min_effect=1 - CONSIDERABLE),
    _c("F4-tuning", f"tuning region: the periods where the `fixed` peak is at least 70% of its maximum. Agrees when "
                    f"every isolated median ratio there is <= {CONSIDERABLE:g} and `rotor-rfbi-structure`'s is the "
                    f"lowest ('especially'); partly when all are <= {CONSIDERABLE:g} but another is lowest; "
                    "disagrees otherwise.", min_effect=1 - CONSIDERABLE),
    _c("F4-long-periods", "agrees when, for every isolated configuration, the reduction 1 - median ratio at "
                          "T_s > 1 s is at most half of that at T_s <= 1 s; partly for some; disagrees for none."),
    _c("F4-double-isolation", "agrees when `rotor-rfbi-structure-rfbi` has the lowest isolated peak at >= 75% of "
                              "the (T_s < 0.5 s, mu) points, partly from 40%, disagrees below."),
    _c("F4-exceptions", f"an exceedance is an isolated peak at least {100 * MATERIAL:.0f}% above `fixed`. Agrees "
                        "when at least half of the paper's stated (mu, T_s) points of `rotor-rfbi-structure` on this "
                        "grid are exceedances and `rotor-rfbi-structure-rfbi` has some at mu >= 0.15; partly when at "
                        "least one of the paper's points is; disagrees when none is.", min_effect=MATERIAL,
       secondary="exceedances elsewhere, or smaller than 5%, are listed but do not count"),
    _c("F4-mechanism", "the paper's mechanism, in three parts, over every study that runs `fixed` beside the "
                       "machine-isolated configurations along T_s (friction, shaft_flexibility, bearing_damping, "
                       "bearing_rigidity; a group is one study, configuration, mu and scale). An exceedance is an "
                       f"isolated peak at least {100 * MATERIAL:.0f}% above `fixed`. (a) Stick-slip: at every "
                       "exceedance the machine isolator went from stick to slip and back (`stick_to_slip_machine` "
                       "and `slip_to_stick_machine` >= 1). (b) The transitions impart the energy: in at least "
                       f"{100 * IN_GENERAL:.0f}% of the groups with exceedances and other points, the median number "
                       "of transitions (`stick_to_slip_machine + slip_to_stick_machine + reversals_machine`) at the "
                       f"exceedances is at least {100 * MATERIAL:.0f}% above that at the group's other points. (c) "
                       "The machine-isolator interaction grows with the machine's mass: over the mass-ratio study's "
                       "machine-isolated curves (configuration x T_s x mu) the median of Spearman's rank correlation "
                       f"between the mass ratio and the isolated/fixed ratio is <= -{NO_TREND:g} (a heavier machine, "
                       "a smaller mass ratio, amplifies more). Agrees when every part that can be judged holds and "
                       "all three can; partly when some hold; disagrees when none does; a part without data (no "
                       "exceedance, no mass-ratio table) is not judged; not computed when no part can be.",
       min_effect=MATERIAL),
    _c("F4-fixed-peaks", f"(i) the `fixed` spectrum has at least two local maxima standing at least "
                         f"{100 * PROMINENCE:.0f}% of its maximum above the neighbouring minima, and (ii) its largest "
                         "peak (the highest interior local maximum over T_s; the ends of the grid do not count) lies "
                         "within 15% of a building period whose first frequency is a rotor frequency at the "
                         "operating speed (T_s = 1/f for a whirl frequency f of the rotor on a rigid base at "
                         "`machine.speed_rpm`). Agrees when both hold; disagrees otherwise (when the rotor's "
                         "frequencies are not available only (i) is judged).", tolerance=0.15),
    _c("F5-slip-small", f"'insignificant' slips: agrees when every peak machine and building slip is <= "
                        f"{100 * SLIP_SMALL_M:g} cm and every residual offset <= {100 * RESIDUAL_SMALL_M:g} cm; partly "
                        f"when the peaks are <= {100 * 2 * SLIP_SMALL_M:g} cm; disagrees otherwise.",
       min_effect=SLIP_SMALL_M),
    # mass ratio (Figure 6, Conclusion 2)
    _c("C2", f"a curve over the mass ratio is flat when (max - min)/median <= {FLAT_SPREAD:g}. Agrees when >= 75% of "
             "the isolated curves (configuration x T_s x mu) are flat over the whole range, partly from 40%, "
             "disagrees below.",
       secondary="added after the results were seen: the share of curves flat over the heavier buildings (mass "
                 "ratio >= 20) only; printed, not part of the verdict"),
    _c("F6a-constant", f"agrees when every `rotor-structure-rfbi` curve is flat ((max - min)/median <= "
                       f"{FLAT_SPREAD:g}) over the whole mass-ratio range; partly when >= half are; disagrees below."),
    _c("F6b-resonance", "`rotor-rfbi-structure`, mu = 0.01, T_s = 1.0 s: a dominant peak at a mass ratio in 40-60 "
                        f"(a local maximum standing >= {100 * PROMINENCE:.0f}% of the curve's maximum above the "
                        "minima on either side), and an upward jump at 100-120 (one grid step rising >= 10%), "
                        f"almost constant beyond (spread <= {INSIGNIFICANT:g}). Agrees when all three hold, partly "
                        "when one or two, disagrees when none. Needs a grid step <= 10."),
    _c("F6-compare", "the paper's two comparisons: `rotor-rfbi-structure-rfbi` (mu 0.2) higher at T_s = 1.0 s than "
                     "at 0.2 s for mass ratios > 50; `rotor-rfbi-structure` (mu 0.01) higher at T_s = 1.0 s than at "
                     f"0.2 s for 45-55. Each holds when at >= 80% of the points the ratio is >= {1 + MATERIAL:g}. "
                     "Agrees when both hold, partly when one, disagrees when none.", min_effect=MATERIAL),
    # shaft and bearings (Figures 7-9, Conclusion 3)
    _c("C3a", f"'raises': the EI/100 peak at least {100 * MATERIAL:.0f}% above the EI peak at >= "
              f"{100 * IN_GENERAL:.0f}% of T_s, per configuration; agrees for all, partly for some, disagrees for none.",
       min_effect=MATERIAL),
    _c("F7-factors", f"agrees when at one mu each fixed/isolated factor at T_s = 0.15 s is within "
                     f"{100 * NUMBER_TOL:.0f}% of the paper's (1.33, 1.60, 2.12), in the same order; partly when "
                     f"at one mu the order is the paper's and every factor is >= {1 + INSIGNIFICANT:g} (a "
                     "material reduction, the double isolation best); disagrees otherwise.",
       tolerance=NUMBER_TOL, min_effect=INSIGNIFICANT),
    _c("F7-single-peak", f"with EI/100 at mu = 0.20, every configuration's spectrum over T_s < 0.4 s has exactly "
                         f"one local maximum standing >= {100 * PROMINENCE:.0f}% of its maximum above its "
                         "neighbours; agrees for all, partly for some, disagrees for none."),
    _c("F7-exceed", f"with EI/100, agrees when some isolated peak exceeds `fixed` by >= {100 * MATERIAL:.0f}% "
                    "(an 'exception'); disagrees when none does.", min_effect=MATERIAL),
    _c("C3b", f"'raises': the C/3 peak at least {100 * MATERIAL:.0f}% above the C peak at >= "
              f"{100 * IN_GENERAL:.0f}% of T_s, per configuration; agrees for all, partly for some, disagrees for none.",
       min_effect=MATERIAL),
    _c("F9-large-peaks", f"'slight reductions in the large peaks, none at long periods': at the periods where the "
                         f"C/3 `fixed` peak is at least 70% of its maximum, C lowers the median peak by "
                         f"{100 * MATERIAL:.0f}-30%, and at T_s > 1 s changes it by < {100 * MATERIAL:.0f}% "
                         "(median); agrees when both hold for every configuration, partly for some, disagrees for "
                         "none.", min_effect=MATERIAL),
    _c("C3c", f"no significant influence: median |K/100 / K - 1| <= {100 * INSIGNIFICANT:.0f}% per configuration, "
              "except `rotor-rfbi-structure` at mu = 0.01 where the paper says the peak 'drops noticeably' "
              f"(median ratio <= {1 - INSIGNIFICANT:g}); agrees when every configuration behaves as the paper "
              "says, partly for some, disagrees for none.", min_effect=INSIGNIFICANT),
    _c("cost", "'if cost matters, rotor-RFBI-structure-RFBI may be unnecessary': agrees when "
               f"`rotor-structure-rfbi`'s median isolated/fixed ratio (friction study) is <= {CONSIDERABLE:g} and the "
               f"double isolation lowers it by less than {100 * INSIGNIFICANT:.0f} points more; partly when only "
               "the first holds; disagrees otherwise.", min_effect=INSIGNIFICANT),
    # speed (Figures 10-11, Conclusion 4)
    _c("F10-other-shaft", "a check of the agreement by construction: a second shaft (`studies/other_shaft.yaml`: "
                          "solid, 0.30 m across instead of 0.229 m, 2.945 m long instead of 2.1 m, its length chosen "
                          "the same way, for a `rotor-structure-rfbi` threshold of 2150 rpm at T_s = 0.2 s, mu = 0.1) "
                          "runs the friction study's grid. Agrees when its threshold is within "
                          f"{100 * SPEED_TOL:.0f}% of 2150 rpm and at least 80% of the friction study's findings get "
                          "the verdict they get with the default shaft (each computed from the friction table and the "
                          "rotor's frequencies alone); partly from 50%; disagrees below, or when the threshold is "
                          f"more than {100 * SPEED_TOL:.0f}% off (then it is not the same threshold).",
       min_effect=0.8, tolerance=SPEED_TOL,
       secondary="added after the friction comparison was seen, before these runs: the mass-ratio, shaft and bearing "
                 "studies rerun with the second shaft (`other_shaft_<study>`, derived by the report), and every "
                 "finding that reads only those tables, the friction table and the rotor's frequencies compared "
                 "the same way; the share that keeps its verdict is printed, not part of the verdict"),
    _c("C4", "agrees when every configuration has a threshold speed, none survives the bearings' stiffness "
             "symmetrised, and the time response is bounded below and unbounded above the threshold; partly for "
             "some of these; disagrees for none."),
    _c("F10-threshold", f"agrees within {100 * SPEED_TOL:.0f}% of 2150 rpm, partly within {300 * SPEED_TOL:.0f}%. "
                        "By construction: the default shaft was chosen to give this threshold.",
       tolerance=SPEED_TOL),
    _c("F10-same", f"two thresholds are almost identical within {100 * SAME_SPEED:.0f}%; agrees when each isolated "
                   "configuration is (or is not) as the paper says, partly for some, disagrees for none.",
       tolerance=SAME_SPEED),
    _c("F11", "agrees when the 1200 rpm run is bounded (status ok) and the 2300 rpm run unbounded with a peak at "
              "least 10 times larger; partly for one of them; disagrees for none.", min_effect=10.0),
]

#: Finding key -> its criterion.
CRITERIA: dict[str, Criterion] = {c.key: c for c in _ALL}

#: Findings that agree by construction (a default chosen to give the paper's number).
BY_CONSTRUCTION = {
    "F10-threshold": "the default shaft's length was chosen so that the threshold speed of `rotor-structure-rfbi` "
                     "is the paper's 2150 rpm (docs/model.md section 2): this agreement is not a test of the model.",
}

#: Findings that check this reproduction rather than a claim of the paper (counted in the verdicts,
#: and named so beside them).
CHECKS = {
    "F10-other-shaft": "a check of the agreement by construction of F10-threshold, not a claim of the paper",
}

# --------------------------------------------------------------------------- over records (issue 15)
# The suite study (studies/suite.yaml): the friction study over records. Written, like the
# others, before its results were read.
MOST_RECORDS = 0.75    # "holds over records": for at least 75% of the records ...
HALF_RECORDS = 0.5     # ... partly: for at least half of them
_SUITE = [
    _c("S-ranking", "the paper's ranking of the configurations by peak disk acceleration (Figure 4: the three "
                    f"isolated systems below fixed, each median isolated/fixed ratio over T_s <= {LONG_PERIOD:g} s "
                    f"and every mu at most {1 - MATERIAL:g}; and `rotor-rfbi-structure-rfbi` the lowest of the three, "
                    f"by its median over T_s < {SHORT_PERIOD:g} s and every mu) is checked for each record and for the "
                    "suite's mean (per point, over the records). Agrees when it holds for the mean and for at least "
                    f"{100 * MOST_RECORDS:.0f}% of the records; partly when it holds for the mean or for at least "
                    f"{100 * HALF_RECORDS:.0f}% of them; disagrees otherwise.", min_effect=MATERIAL),
]
CRITERIA.update({c.key: c for c in _SUITE})

# --------------------------------------------------------------------------- isolator types (issue 16)
# The isolator comparison (studies/isolators.yaml, studies/isolators_suite.yaml;
# rfbi_cli/report/findings/isolators.py). Expectations a practitioner brings to the choice,
# not claims of the paper; written before the suite's results were read (the El Centro
# table of the revision before the EDF's series law was known). The ratio of a row is its
# peak disk acceleration over fixed's at the same T_s and record; the judged tables are El
# Centro's and, where the suite study exists, the suite's mean (per T_s, over the records).
_ISOLATORS = [
    _c("I-rfbi-best", "per judged table and isolated configuration, the median over T_s of each type's ratio; the "
                      f"RFBI is best there when its median is at most {100 * MATERIAL:.0f}% above the lowest type's "
                      "(a tie counts). Agrees when it is best in every (table, configuration) pair; partly in some; "
                      "disagrees in none.", min_effect=MATERIAL),
    _c("I-slip-cost", "per judged table and isolated configuration, each type's largest peak isolator displacement "
                      "over T_s (the larger peak slip of the configuration's isolators); a (friction type, rubber type) "
                      f"pair holds when the friction type's is at least {100 * MATERIAL:.0f}% below the rubber type's "
                      "(friction: rfbi, pure_friction, friction_pendulum; rubber: lrb, lead_rubber, edf). Agrees when "
                      f"every pair holds; partly when at least {100 * HALF_RECORDS:.0f}% do; disagrees otherwise.",
       min_effect=MATERIAL),
    _c("I-residual", "per judged table and isolated configuration, each type's median over T_s of the residual "
                     "offset (the larger |residual slip| of the configuration's isolators); holds when pure "
                     f"friction's is the largest, at least {100 * MATERIAL:.0f}% above the next type's. Agrees in every "
                     "pair; partly in some; disagrees in none.", min_effect=MATERIAL),
    _c("I-records", "per isolated configuration, the best type (the lowest median ratio over T_s) on El Centro, on "
                    "the suite's mean and on each record of the suite; holds when El Centro's best is the mean's and "
                    f"the mean's best is the best on at least {100 * MOST_RECORDS:.0f}% of the records. Types whose "
                    f"medians agree within {ROUND_OFF:g} (relative) are one result and all count as best (an EDF whose plate "
                    "never slides is the LRB to round-off). Agrees in every configuration; partly in some; "
                    "disagrees in none; not computed without the suite study."),
]
#: Kept apart from :data:`CRITERIA` (the paper's findings): the comparison is reported in its own section.
COMPARISON_CRITERIA: dict[str, Criterion] = {c.key: c for c in _ISOLATORS}
