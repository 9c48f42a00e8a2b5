"""The paper's findings, each checked against the results tables.

One module per study holds its findings: :mod:`.friction` (Figures 4-5), :mod:`.mass_ratio`
(Figure 6), :mod:`.machine` (shaft and bearings, Figures 7-9), :mod:`.speed` (Figures 10-11),
:mod:`.other_shaft` (the friction study with a second shaft of the same threshold speed),
:mod:`.suite` (the friction study over records); :mod:`.isolators` compares the isolator
types (not claims of the paper: its own section of the report, :data:`COMPARISONS`).
Every function takes tables (a results table of one study, or eigen tables) and returns a
:class:`Finding`: the paper's claim, what this tool computes (with the numbers), a verdict
computed from the numbers (never written by hand), its effect size and, where the tool
and the paper differ, a note.

The criteria are data (:mod:`.criteria`), written before any result is read: each has a
minimum effect size ("raises" is at least 5% higher), a claim that fails its criterion
``disagrees``, and a rule thought of after the results is a *secondary* reading that is
printed but never changes a verdict.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from .base import *  # noqa: F401,F403 (the package's public names)
from .base import (AGREES, ALL, DISAGREES, FIXED, ISOLATED, MACHINE_ISOLATED, MISSING, MU, PARTLY, PEAK, SLIP,  # noqa: F401
                   TITLES, TS, VERDICTS, Finding, all_some_none, ratio_between, ratio_to, trend_over_mu)
from .criteria import BY_CONSTRUCTION, CHECKS, COMPARISON_CRITERIA, CRITERIA, Criterion  # noqa: F401
from .friction import (PAPER_EXCEPTIONS, double_isolation_best_short, double_isolation_unnecessary,  # noqa: F401
                       exceedance_mechanism, exceedances, figure4_exceptions, fixed_dominant_peaks,
                       friction_influence_gradual, friction_lowers_machine_slip, friction_raises_acceleration,
                       isolation_reduces, long_periods_little_change, no_trend_double_isolation_slip,
                       slips_insignificant, small_friction_flat, tuning_region_best)
from .machine import (PAPER_FACTORS, bearing_damping_matters, bearing_rigidity_insignificant,  # noqa: F401
                      damping_large_peaks, flexible_exceedances, flexible_shaft_increases, flexible_single_peak,
                      reduction_factors)
from .mass_ratio import (mass_ratio_insignificant, period_comparisons, resonance_and_jump,  # noqa: F401
                         rotor_structure_rfbi_constant)
from .other_shaft import other_shaft_check  # noqa: F401
from .suite import ranking_over_records  # noqa: F401
from .isolators import COMPARISONS, compute_comparisons  # noqa: F401
from .speed import (PAPER_SAME_AS_FIXED, instability_cause, speed_histories, threshold_speed,  # noqa: F401
                    thresholds_like_fixed)

#: Every finding, in the report's order: (function, the tables it takes).
FINDINGS: list[tuple[Callable[..., Finding], tuple[str, ...]]] = [
    (friction_raises_acceleration, ("friction",)),
    (friction_lowers_machine_slip, ("friction",)),
    (no_trend_double_isolation_slip, ("friction",)),
    (friction_influence_gradual, ("friction",)),
    (small_friction_flat, ("friction",)),
    (isolation_reduces, ("friction",)),
    (long_periods_little_change, ("friction",)),
    (double_isolation_best_short, ("friction",)),
    (tuning_region_best, ("friction",)),
    (fixed_dominant_peaks, ("friction", "rotor_modes")),
    (figure4_exceptions, ("friction",)),
    (exceedance_mechanism, ("friction", "shaft_flexibility", "bearing_damping", "bearing_rigidity", "mass_ratio",
                            "mass_ratio_loaded")),
    (slips_insignificant, ("friction",)),
    (double_isolation_unnecessary, ("friction",)),
    (mass_ratio_insignificant, ("mass_ratio",)),
    (rotor_structure_rfbi_constant, ("mass_ratio",)),
    (resonance_and_jump, ("mass_ratio",)),
    (period_comparisons, ("mass_ratio",)),
    (flexible_shaft_increases, ("shaft_flexibility",)),
    (reduction_factors, ("shaft_flexibility",)),
    (flexible_single_peak, ("shaft_flexibility",)),
    (flexible_exceedances, ("shaft_flexibility",)),
    (bearing_damping_matters, ("bearing_damping",)),
    (damping_large_peaks, ("bearing_damping",)),
    (bearing_rigidity_insignificant, ("bearing_rigidity",)),
    (instability_cause, ("eigen", "eigen_symmetric", "speed")),
    (threshold_speed, ("eigen",)),
    (other_shaft_check, ("friction", "other_shaft", "rotor_modes", "other_shaft_modes", "other_shaft_pairs")),
    (thresholds_like_fixed, ("eigen", "stability")),
    (speed_histories, ("speed", "eigen")),
    (ranking_over_records, ("suite",)),
]


def compute_findings(tables: Mapping[str, Any]) -> list[Finding]:
    """Every finding from ``tables``: study name -> results table, ``eigen`` and
    ``eigen_symmetric`` -> {configuration: EigenResult}, ``rotor_modes`` and ``other_shaft_modes``
    -> :func:`~rfbi_cli.report.collect.shaft_checks` of each shaft; a missing table gives ``not computed``."""
    return [fn(*(tables.get(name) for name in needs)) for fn, needs in FINDINGS]