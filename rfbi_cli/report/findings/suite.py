"""The suite study's finding: does the paper's ranking of configurations hold over records?

The table is ``studies/suite.yaml``'s: the friction study's points and configurations, once
per record of a suite (a ``record`` column). The ranking is checked on each record alone and
on the suite's mean at each point (the design value of a suite of 7 or more records), by
the criterion ``S-ranking`` (:mod:`.criteria`, fixed before the results were read).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .base import AGREES, DISAGREES, FIXED, ISOLATED, MU, PARTLY, PEAK, TS, Finding, _missing, _ok, ratio_to
from .criteria import HALF_RECORDS, LONG_PERIOD, MATERIAL, MOST_RECORDS, SHORT_PERIOD

DOUBLE = "rotor-rfbi-structure-rfbi"
MEAN = "mean over the records"


def ranking(frame: pd.DataFrame) -> dict[str, object]:
    """The two parts of the ranking on one record's (or the mean's) rows: the median
    isolated/fixed ratio over T_s <= 1 s per isolated configuration, and which isolated
    configuration has the lowest median peak over T_s < 0.5 s."""
    tuning = frame[frame[TS] <= LONG_PERIOD + 1e-9]
    ratios = {c: float(ratio_to(tuning, c, FIXED).median()) for c in ISOLATED if c in set(frame["configuration"])}
    short = _ok(frame[(frame[TS] < SHORT_PERIOD - 1e-9) & frame["configuration"].isin(ISOLATED)], PEAK)
    medians = short.groupby("configuration")[PEAK].median()
    lowest = str(medians.idxmin()) if len(medians) else ""
    below = bool(ratios) and all(np.isfinite(r) and r <= 1 - MATERIAL for r in ratios.values())
    return {"ratios": ratios, "lowest_short": lowest, "holds": below and lowest == DOUBLE}


def mean_table(frame: pd.DataFrame) -> pd.DataFrame:
    """The mean of the peak over the records, per point and configuration."""
    rows = _ok(frame, PEAK)
    return rows.groupby(["configuration", TS, MU], as_index=False)[PEAK].mean()


def ranking_over_records(suite: pd.DataFrame | None) -> Finding:
    """Does the paper's ranking of the configurations (Figure 4) hold over records?"""
    claim = ("The paper's ranking of the configurations, found on El Centro 1940 alone, holds over records: the "
             "isolated systems below the fixed base, and rotor-RFBI-structure-RFBI the best at short periods.")
    key, src = "S-ranking", "Figure 4 text, over records"
    if suite is None or "record" not in suite.columns:
        return _missing(key, src, claim, "suite")
    per = {str(r): ranking(g) for r, g in suite.groupby("record", sort=False)}
    mean = ranking(mean_table(suite))
    share = float(np.mean([p["holds"] for p in per.values()])) if per else 0.0
    if mean["holds"] and share >= MOST_RECORDS:
        verdict = AGREES
    elif mean["holds"] or share >= HALF_RECORDS:
        verdict = PARTLY
    else:
        verdict = DISAGREES

    def text(name: str, p: dict) -> str:
        r = ", ".join(f"{v:.2f}" for v in p["ratios"].values())
        return f"{name}: ratios {r}, lowest at T_s < {SHORT_PERIOD:g} s `{p['lowest_short']}` ({'holds' if p['holds'] else 'not'})"

    held = [n for n, p in per.items() if p["holds"]]
    computed = (f"median isolated/fixed ratio over T_s <= {LONG_PERIOD:g} s ({', '.join(f'`{c}`' for c in ISOLATED)}) "
                f"and the isolated configuration with the lowest median peak at T_s < {SHORT_PERIOD:g} s. "
                + text(MEAN, mean) + "; " + "; ".join(text(n, p) for n, p in per.items())
                + f". It holds for {len(held)} of {len(per)} records ({100 * share:.0f}%).")
    misses = {n: p["lowest_short"] for n, p in per.items() if not p["holds"]}
    note = ("Records where it does not hold: " + ", ".join(f"`{n}` (lowest: `{low}`)" for n, low in misses.items())
            + ".") if misses else ""
    return Finding(key, src, claim, computed, verdict, note,
                   numbers={"share": share, "mean": mean, "records": per},
                   effect=f"holds for {100 * share:.0f}% of {len(per)} records; for the mean: {'yes' if mean['holds'] else 'no'}")
