"""The isolator types compared (issue 16): which protects this machine best, where, and at
what displacement cost.

The tables are ``studies/isolators.yaml``'s (El Centro 1940, every type at both sites, the
four configurations over T_s; the column ``isolators.machine.type`` names the type) and
``studies/isolators_suite.yaml``'s (the same over the record suite: a ``record`` column).
These are not claims of the paper: each finding states an expectation a practitioner
brings to the choice, with a criterion (:data:`CRITERIA` of :mod:`.criteria`, written
before these studies' results were read; the El Centro table of the revision before the
EDF's series law was known, the suite's was not) and a verdict computed from the tables.
They are reported in their own section, apart from the paper's findings.

Measures, per row: the peak disk acceleration over that of ``fixed`` at the same T_s (and
record); the isolator displacement, the larger peak slip of the configuration's isolators;
the residual offset, the larger ``|residual slip|`` of its isolators.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .base import AGREES, DISAGREES, FIXED, ISOLATED, MISSING, PARTLY, PEAK, TS, Finding, all_some_none
from .criteria import HALF_RECORDS, MATERIAL, MOST_RECORDS, ROUND_OFF

TYPE = "isolators.machine.type"
#: The types whose isolators slide on friction, and those that carry the load on rubber.
FRICTION_TYPES = ("rfbi", "pure_friction", "friction_pendulum")
RUBBER_TYPES = ("lrb", "lead_rubber", "edf")
#: The sites each isolated configuration has an isolator at.
SITES = {"rotor-structure-rfbi": ("building",), "rotor-rfbi-structure": ("machine",),
         "rotor-rfbi-structure-rfbi": ("machine", "building")}
ELCENTRO, SUITE_MEAN = "El Centro", "suite mean"
KEYS = ("I-rfbi-best", "I-slip-cost", "I-residual", "I-records")
TITLES = {
    "I-rfbi-best": "the RFBI protects this machine best of the six types (peak disk acceleration)",
    "I-slip-cost": "the friction types cost less isolator displacement than the rubber types",
    "I-residual": "a pure-friction slider leaves the largest residual offset",
    "I-records": "the best isolator for this machine does not depend on the record",
}
SOURCE = "isolator comparison (issue 16), not a claim of the paper"
#: In the report's table, a type within 1% of the lowest ratio at a T_s counts as lowest there too
#: (a presentation choice: an EDF whose plate does not slide is the LRB to round-off).
TIED = 0.01
# ROUND_OFF (criteria): two types whose medians agree within it (relative) are one result, not
# a ranking. An EDF whose plate never slides is the LRB of its elastomer to round-off (their
# median ratios 1e-12 to 5e-11 apart on El Centro and on most records), and which of the two
# came out lower changed with the machine's arithmetic (an Intel Xeon, 2026-12-15, and an
# AMD EPYC, 2026-12-24), and with it the verdict of I-records (disagrees, then partly). The
# solver's peaks are within 1.5e-9 of a converged reference (docs/performance.md): 1e-6 is
# far above the round-off and far below a difference the tool resolves. Added after the
# tables were read, for that reason only; the criteria's thresholds are as they were.


def measures(frame: pd.DataFrame) -> pd.DataFrame:
    """The isolated rows with ``ratio`` (peak over fixed's at the same T_s and record),
    ``displacement`` and ``residual`` (the larger over the configuration's isolators)."""
    on = [TS] + (["record"] if "record" in frame.columns else [])
    ok = frame[(frame["status"] == "ok") & np.isfinite(frame[PEAK].to_numpy(float))]
    fixed = ok[ok["configuration"] == FIXED].groupby(on)[PEAK].max().rename("fixed_peak")
    iso = ok[ok["configuration"].isin(ISOLATED)].join(fixed, on=on)
    iso = iso.assign(ratio=iso[PEAK] / iso["fixed_peak"])
    disp = np.full(len(iso), np.nan)
    res = np.full(len(iso), np.nan)
    for conf, sites in SITES.items():
        sel = (iso["configuration"] == conf).to_numpy()
        if not sel.any():
            continue
        disp[sel] = np.max([iso.loc[sel, f"peak_slip_{s}_m"].to_numpy(float) for s in sites], axis=0)
        res[sel] = np.max([np.abs(iso.loc[sel, f"residual_slip_{s}_m"].to_numpy(float)) for s in sites], axis=0)
    return iso.assign(displacement=disp, residual=res)


def suite_mean(frame: pd.DataFrame) -> pd.DataFrame:
    """The measures averaged over the records, per configuration, type and T_s (the mean of
    the ratios: each record's peak over its own fixed-base peak)."""
    m = measures(frame)
    return m.groupby(["configuration", TYPE, TS], as_index=False)[["ratio", "displacement", "residual"]].mean()


def summary(m: pd.DataFrame) -> dict[str, dict[str, dict[str, float]]]:
    """Per isolated configuration and type, over T_s: the median and max ratio, the share of
    the T_s points where the type has the lowest ratio, the max and median displacement and
    the max and median residual offset."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for conf, g in m.groupby("configuration", sort=False):
        floor = g.groupby(TS)["ratio"].transform("min")
        lowest = g.loc[g["ratio"] <= (1 + TIED) * floor, [TS, TYPE]]  # ties shown for each type
        n_ts = max(1, g[TS].nunique())
        out[str(conf)] = {
            str(t): {"median_ratio": float(h["ratio"].median()), "max_ratio": float(h["ratio"].max()),
                     "best_share": float((lowest[TYPE] == t).sum()) / n_ts,
                     "best_periods": [float(x) for x in sorted(lowest.loc[lowest[TYPE] == t, TS])],
                     "grid": [float(x) for x in sorted(g[TS].unique())],
                     "max_displacement": float(h["displacement"].max()),
                     "median_displacement": float(h["displacement"].median()),
                     "max_residual": float(h["residual"].max()), "median_residual": float(h["residual"].median())}
            for t, h in g.groupby(TYPE, sort=False)}
    return {c: out[c] for c in ISOLATED if c in out}


def tables_of(isolators: pd.DataFrame | None, suite: pd.DataFrame | None) -> dict[str, dict]:
    """The summaries to judge: El Centro's, and the suite's mean where the suite table exists."""
    out = {}
    if isolators is not None and TYPE in isolators.columns:
        out[ELCENTRO] = summary(measures(isolators))
    if suite is not None and "record" in suite.columns and TYPE in suite.columns:
        out[SUITE_MEAN] = summary(suite_mean(suite))
    return out


def extreme(values: Mapping[str, float], largest: bool = False) -> tuple[str, ...]:
    """The keys of the lowest value (the largest with ``largest``) and of every value within
    :data:`ROUND_OFF` of it (relative), by name: a tie to round-off is not decided by it.

    Examples
    --------
    >>> extreme({"lrb": 0.1452729403745, "edf": 0.1452729403673, "rfbi": 0.72})
    ('edf', 'lrb')
    >>> extreme({"lrb": 0.1, "edf": 0.2}, largest=True)
    ('edf',)
    """
    sign = -1.0 if largest else 1.0
    low = min(sign * v for v in values.values())
    return tuple(sorted(k for k, v in values.items() if sign * v <= low + ROUND_OFF * abs(low)))


def ranked(values: Mapping[str, float]) -> list[str]:
    """The keys from the lowest value up, each group of values tied to round-off (within
    :data:`ROUND_OFF` of the group's lowest) by name."""
    out: list[str] = []
    rest = dict(values)
    while rest:
        group = extreme(rest)
        out += group
        for k in group:
            del rest[k]
    return out


def best_types(by_type: Mapping[str, Mapping[str, float]]) -> tuple[str, ...]:
    """The types with the lowest median ratio (more than one where they tie to round-off)."""
    return extreme({t: v["median_ratio"] for t, v in by_type.items()})


def _names(types: Sequence[str]) -> str:
    """``a`` or ``a` = `b`` (in backticks): the types of one result."""
    return " = ".join(f"`{t}`" for t in types)


def _judged(key: str, claim: str, isolators: pd.DataFrame | None, suite: pd.DataFrame | None):
    """(the judged summaries, None), or ({}, the ``not computed`` finding) without a table."""
    judged = tables_of(isolators, suite)
    return (judged, None) if judged else ({}, Finding(key, SOURCE, claim, "no isolator-comparison table", MISSING))


def _pairs(judged: Mapping[str, Mapping[str, dict]]):
    """``(table name, configuration, {type: summary})`` of every judged pair."""
    for name, conf_map in judged.items():
        for conf, by_type in conf_map.items():
            yield name, conf, by_type


def rfbi_best(isolators: pd.DataFrame | None, suite: pd.DataFrame | None = None) -> Finding:
    key = "I-rfbi-best"
    claim = ("The RFBI, the paper's isolator, protects this machine best: at equal isolation period (4 s) and "
             "comparable damping and friction, no other type gives a lower peak disk acceleration.")
    judged, missing = _judged(key, claim, isolators, suite)
    if missing:
        return missing
    flags, parts = [], []
    for name, conf, by_type in _pairs(judged):
        if "rfbi" not in by_type:
            continue
        best = best_types(by_type)
        low = by_type[best[0]]["median_ratio"]
        r = by_type["rfbi"]["median_ratio"]
        flags.append(r <= (1 + MATERIAL) * low)
        parts.append(f"{name} `{conf}`: lowest {_names(best)} {low:.2f}, `rfbi` {r:.2f}")
    verdict = all_some_none(flags)
    return Finding(key, SOURCE, claim,
                   "median over T_s of the peak disk acceleration over fixed's: " + "; ".join(parts) + ".",
                   verdict, numbers={"tables": judged},
                   effect=f"the RFBI best (within {100 * MATERIAL:.0f}%) in {sum(flags)} of {len(flags)} "
                          "(table, configuration) pairs")


def slip_cost(isolators: pd.DataFrame | None, suite: pd.DataFrame | None = None) -> Finding:
    key = "I-slip-cost"
    claim = ("The friction types (RFBI, pure friction, friction pendulum) cost less isolator displacement than the "
             "rubber types (laminated rubber, lead-rubber, EDF): a slider caps the force and moves less.")
    judged, missing = _judged(key, claim, isolators, suite)
    if missing:
        return missing
    flags, fails = [], []
    for name, conf, by_type in _pairs(judged):
        for f, r in itertools.product(FRICTION_TYPES, RUBBER_TYPES):
            if f in by_type and r in by_type:
                df, dr = by_type[f]["max_displacement"], by_type[r]["max_displacement"]
                flags.append(df <= (1 - MATERIAL) * dr)
                if not flags[-1]:
                    fails.append(f"{name} `{conf}` `{f}` {df:.3f} m vs `{r}` {dr:.3f} m")
    if not flags:
        return Finding(key, SOURCE, claim, "no friction and rubber types side by side", MISSING)
    share = float(np.mean(flags))
    verdict = AGREES if share == 1.0 else PARTLY if share >= HALF_RECORDS else DISAGREES
    maxima = "; ".join(f"{name} `{conf}`: " + ", ".join(f"`{t}` {v['max_displacement']:.3f}" for t, v in by_type.items())
                       for name, conf, by_type in _pairs(judged))
    return Finding(key, SOURCE, claim, f"largest peak isolator displacement over T_s [m]: {maxima}.", verdict,
                   note=("Pairs where it fails: " + "; ".join(fails) + ".") if fails else "",
                   numbers={"share": share},
                   effect=f"{100 * share:.0f}% of {len(flags)} (table, configuration, friction type, rubber type) "
                          f"pairs with the friction type at least {100 * MATERIAL:.0f}% lower")


def residual_largest(isolators: pd.DataFrame | None, suite: pd.DataFrame | None = None) -> Finding:
    key = "I-residual"
    claim = "A pure-friction slider leaves the largest residual offset of the six types: nothing re-centres it."
    judged, missing = _judged(key, claim, isolators, suite)
    if missing:
        return missing
    flags, parts = [], []
    for name, conf, by_type in _pairs(judged):
        if "pure_friction" not in by_type or len(by_type) < 2:
            continue
        pf = by_type["pure_friction"]["median_residual"]
        others = {t: v["median_residual"] for t, v in by_type.items() if t != "pure_friction"}
        nxt = extreme(others, largest=True)
        flags.append(pf >= (1 + MATERIAL) * others[nxt[0]])
        parts.append(f"{name} `{conf}`: `pure_friction` {pf:.3f} m, next {_names(nxt)} {others[nxt[0]]:.3f} m")
    verdict = all_some_none(flags)
    return Finding(key, SOURCE, claim, "median over T_s of the residual offset: " + "; ".join(parts) + ".", verdict,
                   effect=f"pure friction the largest (by {100 * MATERIAL:.0f}%) in {sum(flags)} of {len(flags)} pairs")


def record_independent(isolators: pd.DataFrame | None, suite: pd.DataFrame | None) -> Finding:
    key = "I-records"
    claim = ("The best isolator for this machine does not depend on the record: the type with the lowest peak disk "
             "acceleration on El Centro is the lowest over the suite too.")
    if suite is None or "record" not in suite.columns or TYPE not in suite.columns or isolators is None:
        return Finding(key, SOURCE, claim, "no isolator-comparison table over a suite", MISSING)
    ec = summary(measures(isolators))
    mean = summary(suite_mean(suite))
    per = {str(r): summary(measures(g)) for r, g in suite.groupby("record", sort=False)}
    def near(by_type: Mapping[str, Mapping[str, float]], types: Sequence[str]) -> bool:  # one within MATERIAL of the lowest
        low = by_type[best_types(by_type)[0]]["median_ratio"]
        return any(t in by_type and by_type[t]["median_ratio"] <= (1 + MATERIAL) * low for t in types)

    flags, tied, parts, ties = [], [], [], []
    n_record_ties = 0
    for conf in ISOLATED:
        if conf not in ec or conf not in mean:
            continue
        best_ec, best_mean = best_types(ec[conf]), best_types(mean[conf])
        recs = [p[conf] for p in per.values() if conf in p]
        for label, by_type, best in ((ELCENTRO, ec[conf], best_ec), (SUITE_MEAN, mean[conf], best_mean)):
            if len(best) > 1:
                v = [by_type[x]["median_ratio"] for x in best]
                ties.append(f"{label} `{conf}`: {_names(best)}, {(max(v) - min(v)) / min(v):.0e} apart")
        rec_bests = [best_types(r) for r in recs]
        n_record_ties += sum(len(b) > 1 for b in rec_bests)
        hits = [bool(set(b) & set(best_mean)) for b in rec_bests]  # the mean's best among the record's
        share = float(np.mean(hits)) if hits else 0.0
        flags.append(bool(set(best_ec) & set(best_mean)) and share >= MOST_RECORDS)
        share_tied = float(np.mean([near(r, best_mean) for r in recs])) if recs else 0.0
        tied.append(near(mean[conf], best_ec) and share_tied >= MOST_RECORDS)
        parts.append(f"`{conf}`: El Centro {_names(best_ec)}, suite mean {_names(best_mean)}, best on "
                     f"{sum(hits)} of {len(hits)} records (within {100 * MATERIAL:.0f}% of "
                     f"the best on {sum(near(r, best_mean) for r in recs)})")
    verdict = all_some_none(flags)
    secondary = (f"counting a type within {100 * MATERIAL:.0f}% of the lowest median ratio as tied with it (an EDF "
                 "whose plate barely slides is the LRB of its elastomer), it holds in "
                 f"{sum(tied)} of {len(tied)} configurations") if flags else ""
    note = ""
    if ties or n_record_ties:
        note = ("Tied to round-off, one result with every tied type counted as best (the criterion's rule for "
                f"medians within {ROUND_OFF:g}; the tie used to be decided by round-off, and the verdict with it, "
                "differently on two machines from tables equal to 1e-11): " + "; ".join(ties)
                + ("; " if ties else "") + f"and on {n_record_ties} (record, configuration) pairs of the suite.")
    return Finding(key, SOURCE, claim, "the type with the lowest median ratio to fixed over T_s: " + "; ".join(parts) + ".",
                   verdict, note=note, numbers={"records": {r: {c: list(best_types(p[c])) for c in p} for r, p in per.items()},
                                     "tied": tied},
                   effect=f"holds in {sum(flags)} of {len(flags)} configurations", secondary=secondary)


#: The comparison's findings, in the report's order: (function, the tables it takes).
COMPARISONS = [
    (rfbi_best, ("isolators", "isolators-suite")),
    (slip_cost, ("isolators", "isolators-suite")),
    (residual_largest, ("isolators", "isolators-suite")),
    (record_independent, ("isolators", "isolators-suite")),
]


def compute_comparisons(tables: Mapping[str, pd.DataFrame | None]) -> list[Finding]:
    """Every comparison finding from the study tables (``not computed`` without them)."""
    return [fn(*(tables.get(name) for name in needs)) for fn, needs in COMPARISONS]


def comparison_rows(isolators: pd.DataFrame | None, suite: pd.DataFrame | None) -> list[list[str]]:
    """The report's table: per judged table, configuration and type, the median (max) ratio
    to fixed, the T_s where the type is lowest, the largest displacement and residual offset."""
    rows = []
    for name, conf_map in tables_of(isolators, suite).items():
        for conf, by_type in conf_map.items():
            for t in ranked({k: v["median_ratio"] for k, v in by_type.items()}):
                v = by_type[t]
                where = _ranges(v["best_periods"], v["grid"])
                rows.append([name, f"`{conf}`", f"`{t}`", f"{v['median_ratio']:.2f} ({v['max_ratio']:.2f})",
                             where or "-", f"{v['max_displacement']:.3f}", f"{v['max_residual']:.3f}"])
    return rows


COLUMNS = ["records", "configuration", "type", "peak disk acc. / fixed: median (max) over T_s",
           "T_s [s] where lowest (within 1%)", "largest peak displacement [m]", "largest residual offset [m]"]


def _ranges(values: Sequence[float], grid: Sequence[float]) -> str:
    """``0.2-0.8, 1.7``: the periods ``values`` (sorted) with neighbours on the ``grid`` joined.

    Examples
    --------
    >>> _ranges([0.2, 0.5, 0.8, 1.7], [0.2, 0.5, 0.8, 1.1, 1.4, 1.7])
    '0.2-0.8, 1.7'
    """
    if not values:
        return ""
    pos = {round(g, 9): i for i, g in enumerate(grid)}
    groups: list[list[float]] = []
    for v in values:
        if groups and pos[round(v, 9)] == pos[round(groups[-1][-1], 9)] + 1:
            groups[-1].append(v)
        else:
            groups.append([v])
    return ", ".join(f"{g[0]:g}" if len(g) == 1 else f"{g[0]:g}-{g[-1]:g}" for g in groups)
