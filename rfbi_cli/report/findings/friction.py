"""The friction study's findings (the paper's Figures 4-5 and Conclusion 1)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from .base import (AGREES, ALL, CONSIDERABLE, DISAGREES, FIXED, FLAT_SPREAD, ISOLATED, MACHINE_ISOLATED, MASS_RATIO,
                   MATERIAL, MISSING, MU, NO_TREND, PARTLY, PEAK, PROMINENCE, SLIP, TREND, TS, Finding, _confs, _fmt_list,
                   _missing, _mus, _ok, _spearman, all_some_none, ratio_to, trend_over_mu)
from .criteria import CRITERIA, IN_GENERAL, INSIGNIFICANT, LONG_PERIOD, RESIDUAL_SMALL_M, SLIP_SMALL_M


def isolation_reduces(friction: pd.DataFrame | None) -> Finding:
    """Figure 4: the isolated systems' peaks are, in general, considerably lower than fixed."""
    claim = ("The peak disk accelerations of the three isolated systems are, in general, considerably lower "
             "than those of the fixed-base system; in the tuning region (here T_s <= 1.0 s) the isolators "
             "are extremely effective.")
    key, src = "F4-reduction", "Figure 4 text"
    if friction is None:
        return _missing(key, src, claim, "friction")
    short = friction[friction[TS] <= 1.0 + 1e-9]
    med = {c: float(ratio_to(short, c, FIXED).median()) for c in _confs(friction, ISOLATED)}
    flags = [v <= CONSIDERABLE for v in med.values()]
    return Finding(key, src, claim,
                   "median isolated/fixed ratio of the peak disk acceleration over T_s <= 1.0 s and every mu: "
                   + _fmt_list(med) + f" (considerably lower: <= {CONSIDERABLE:g}).",
                   all_some_none(flags), numbers={"median_ratio": med},
                   effect="median ratio " + _fmt_list(med) + f" (limit {CONSIDERABLE:g})")


def long_periods_little_change(friction: pd.DataFrame | None) -> Finding:
    """Figure 4: for T_s > 1.0 s the isolated systems change the response relatively little."""
    claim = ("In the higher structural period region (T_s > 1.0 s) there is relatively little change in the "
             "response of the machine in the isolated systems as compared to the fixed-base case.")
    key, src = "F4-long-periods", "Figure 4 text"
    if friction is None:
        return _missing(key, src, claim, "friction")
    out, flags = {}, []
    for c in _confs(friction, ISOLATED):
        r_short = float(ratio_to(friction[friction[TS] <= 1.0 + 1e-9], c, FIXED).median())
        r_long = float(ratio_to(friction[friction[TS] > 1.0 + 1e-9], c, FIXED).median())
        out[c] = (r_short, r_long)
        flags.append((1 - r_long) <= 0.5 * (1 - r_short))
    text = "; ".join(f"`{c}` {s:.2f} (T_s <= 1 s) vs {l:.2f} (T_s > 1 s)" for c, (s, l) in out.items())
    verdict = all_some_none(flags)
    note = ""
    if verdict != AGREES:
        held = [c for c, f in zip(out, flags) if f]
        note = "It holds for " + (", ".join(f"`{c}`" for c in held) or "none") + "."
        if "rotor-structure-rfbi" in out:
            r = ratio_to(friction[(friction[TS] > 1.0 + 1e-9) & (friction[MU] >= 0.15 - 1e-9)],
                         "rotor-structure-rfbi", FIXED)
            same = float((np.abs(r - 1) <= 1e-3).mean()) if len(r) else 0.0
            note += (f" With the machine rigidly attached, a long-period building's isolator slides little: at "
                     f"T_s > 1 s and mu >= 0.15 the `rotor-structure-rfbi` peak equals `fixed`'s at "
                     f"{100 * same:.0f}% of the points.")
        note += (" A machine on its own isolator keeps sliding on the slow floor and keeps cutting its peak. "
                 "The paper's Figure 4 is lost; 'relatively little' is qualitative.")
    return Finding(key, src, claim,
                   "median isolated/fixed ratio: " + text + ". Relatively little change: the reduction at "
                   "T_s > 1 s is at most half of that at T_s <= 1 s.",
                   verdict, note, numbers={"median_ratio_short_long": out},
                   effect=text)


def double_isolation_best_short(friction: pd.DataFrame | None) -> Finding:
    """Figure 4: rotor-RFBI-structure-RFBI reduces the peak best for T_s < 0.5 s."""
    claim = ("The rotor-RFBI-structure-RFBI system performs better than the others in reducing the peak disk "
             "response in the high amplification period range (T_s < 0.5 s).")
    key, src = "F4-double-isolation", "Figure 4 text"
    if friction is None:
        return _missing(key, src, claim, "friction")
    rows = _ok(friction[(friction[TS] < 0.5 - 1e-9) & friction["configuration"].isin(ISOLATED)], PEAK)
    piv = rows.pivot_table(index=[TS, MU], columns="configuration", values=PEAK, aggfunc="max").dropna()
    if piv.empty or "rotor-rfbi-structure-rfbi" not in piv.columns:
        return _missing(key, src, claim, "friction (T_s < 0.5 s)")
    share = float((piv.idxmin(axis=1) == "rotor-rfbi-structure-rfbi").mean())
    verdict = AGREES if share >= 0.75 else PARTLY if share >= 0.4 else DISAGREES
    return Finding(key, src, claim,
                   f"`rotor-rfbi-structure-rfbi` has the lowest peak of the three isolated systems at "
                   f"{100 * share:.0f}% of the {len(piv)} points (T_s < 0.5 s, every mu); agrees from 75%, "
                   f"partly from 40%.", verdict, numbers={"share_lowest": share, "points": len(piv)},
                   effect=f"lowest at {100 * share:.0f}% of the points")


def friction_raises_acceleration(friction: pd.DataFrame | None) -> Finding:
    """Conclusion 1: an increase in the friction coefficient increases the peak acceleration."""
    claim = "An increase in the friction coefficient increases the peak (disk) acceleration response."
    key, src = "C1a", "Conclusion 1"
    if friction is None:
        return _missing(key, src, claim, "friction")
    rho = {c: trend_over_mu(friction, c, PEAK) for c in _confs(friction, ISOLATED)}
    gain = {c: end_ratio(friction, c, PEAK) for c in rho}
    flags = [rho[c] >= TREND and gain[c] >= 1 + MATERIAL for c in rho]
    return Finding(key, src, claim,
                   "median over T_s of the rank correlation between mu and the peak disk acceleration: "
                   + _fmt_list(rho) + f" (a systematic increase: >= {TREND:g}); peak at the largest mu over that at "
                   "the smallest (median over T_s): " + _fmt_list(gain) + f" (at least {1 + MATERIAL:g}).",
                   all_some_none(flags), numbers={"spearman": rho, "end_ratio": gain},
                   effect="end ratio " + _fmt_list(gain) + f" (minimum {1 + MATERIAL:g})")


def end_ratio(frame: pd.DataFrame, configuration: str, value: str) -> float:
    """Median over T_s of ``value`` at the largest mu over ``value`` at the smallest."""
    rows = _ok(frame[frame["configuration"] == configuration], value)
    mus = _mus(rows)
    if len(mus) < 2:
        return float("nan")
    lo = rows[np.isclose(rows[MU].to_numpy(float), mus[0])].groupby(TS)[value].max()
    hi = rows[np.isclose(rows[MU].to_numpy(float), mus[-1])].groupby(TS)[value].max()
    r = (hi / lo).replace([np.inf, -np.inf], np.nan).dropna()
    return float(r.median()) if len(r) else float("nan")


def friction_lowers_machine_slip(friction: pd.DataFrame | None) -> Finding:
    """Conclusion 1: an increase in mu lowers the peak machine slip of rotor-RFBI-structure."""
    claim = "An increase in the friction coefficient lowers the peak rotor sliding displacement for rotor-RFBI-structure."
    key, src = "C1b", "Conclusion 1; Figure 5(a)"
    if friction is None or "rotor-rfbi-structure" not in set(friction["configuration"]):
        return _missing(key, src, claim, "friction (rotor-rfbi-structure)")
    rho = trend_over_mu(friction, "rotor-rfbi-structure", SLIP)
    drop = end_ratio(friction, "rotor-rfbi-structure", SLIP)
    verdict = AGREES if rho <= -TREND and drop <= 1 - MATERIAL else DISAGREES
    return Finding(key, src, claim,
                   f"median over T_s of the rank correlation between mu and the peak machine slip of "
                   f"`rotor-rfbi-structure`: {rho:.2f} (a systematic decrease: <= -{TREND:g}); slip at the largest mu "
                   f"over that at the smallest: {drop:.2f} (at most {1 - MATERIAL:g}).",
                   verdict, numbers={"spearman": rho, "end_ratio": drop},
                   effect=f"rho {rho:.2f}, end ratio {drop:.2f}")


def no_trend_double_isolation_slip(friction: pd.DataFrame | None) -> Finding:
    """Conclusion 1: no systematic trend of the machine slip with mu in rotor-RFBI-structure-RFBI."""
    claim = ("No systematic trend in the peak rotor sliding displacement with the friction coefficient is "
             "observed for rotor-RFBI-structure-RFBI (it varies randomly).")
    key, src = "C1c", "Conclusion 1; Figure 5(b)"
    if friction is None or "rotor-rfbi-structure-rfbi" not in set(friction["configuration"]):
        return _missing(key, src, claim, "friction (rotor-rfbi-structure-rfbi)")
    rho = trend_over_mu(friction, "rotor-rfbi-structure-rfbi", SLIP)
    verdict = AGREES if abs(rho) < NO_TREND else DISAGREES if abs(rho) >= TREND else PARTLY
    return Finding(key, src, claim,
                   f"median over T_s of the rank correlation between mu and the peak machine slip of "
                   f"`rotor-rfbi-structure-rfbi`: {rho:.2f} (no systematic trend: magnitude < {NO_TREND:g}; "
                   f"a systematic one: >= {TREND:g}).", verdict, numbers={"spearman": rho}, effect=f"rho {rho:.2f}")


def friction_influence_gradual(friction: pd.DataFrame | None) -> Finding:
    """Conclusion 1: the influence of mu on the peak response is rather gradual."""
    claim = "The influence of variations in the friction coefficient on the peak response is rather gradual."
    key, src = "C1d", "Conclusion 1"
    if friction is None:
        return _missing(key, src, claim, "friction")
    mus = _mus(friction)
    shares = {}
    for c in _confs(friction, ISOLATED):
        rows = _ok(friction[friction["configuration"] == c], PEAK)
        med = rows.groupby(MU)[PEAK].median().reindex(mus).to_numpy(float)
        steps = np.abs(np.diff(med))
        shares[c] = float(steps.max() / steps.sum()) if steps.sum() > 0 else 0.0
    steps_at = {}
    for c in shares:
        rows = _ok(friction[friction["configuration"] == c], PEAK)
        med = rows.groupby(MU)[PEAK].median().reindex(mus).to_numpy(float)
        j = int(np.argmax(np.abs(np.diff(med))))
        steps_at[c] = f"{mus[j]:g}-{mus[j + 1]:g}"
    verdict = all_some_none([v <= 0.5 for v in shares.values()])
    note = ""
    if verdict != AGREES:
        note = ("The change is concave in mu, not abrupt: the largest step is "
                + ", ".join(f"{v} for `{c}`" for c, v in steps_at.items())
                + " (at mu = 0.01 the isolators slide almost freely and pass little force). 'Rather gradual' is "
                "the paper's qualitative word, and the criterion here (no step over half) is one reading of it.")
    return Finding(key, src, claim,
                   f"the largest share of one step of mu ({', '.join(f'{m:g}' for m in mus)}) in the total change "
                   "of the median (over T_s) peak disk acceleration: " + _fmt_list(shares)
                   + f" (gradual: no step takes more than half, {1 / max(len(mus) - 1, 1):.2f} if even).",
                   verdict, note, numbers={"largest_step_share": shares, "largest_step": steps_at},
                   effect="largest step share " + _fmt_list(shares))


def small_friction_flat(friction: pd.DataFrame | None) -> Finding:
    """Conclusion 1: for small mu the isolated spectra hardly depend on the frequency content."""
    claim = ("For small friction coefficients the spectral responses of the three isolated systems appear "
             "almost independent of the frequency content of the excitation (flat over T_s).")
    key, src = "C1e", "Conclusion 1"
    if friction is None:
        return _missing(key, src, claim, "friction")
    mu0 = _mus(friction)[0]
    small = friction[np.isclose(friction[MU].to_numpy(float), mu0)]
    cv = {}
    for c in _confs(friction, ALL):
        v = _ok(small[small["configuration"] == c], PEAK)[PEAK].to_numpy(float)
        cv[c] = float(np.std(v) / np.mean(v)) if len(v) else float("nan")
    flags = [cv[c] <= FLAT_SPREAD for c in ISOLATED if c in cv]
    return Finding(key, src, claim,
                   f"coefficient of variation over T_s of the peak disk acceleration at mu = {mu0:g}: "
                   + _fmt_list(cv) + f" (flat: <= {FLAT_SPREAD:g}; `fixed` for comparison).",
                   all_some_none(flags), numbers={"cv": cv, "mu": mu0},
                   effect="coefficient of variation " + _fmt_list(cv))


#: The paper's Figure 4 exceptions for rotor-RFBI-structure: mu -> T_s intervals [s].
PAPER_EXCEPTIONS = {0.20: [(0.45, 0.55), (0.8, 1.2)], 0.15: [(0.6, 0.6), (1.0, 1.3)]}


def exceedances(friction: pd.DataFrame, configuration: str, tol: float = MATERIAL) -> pd.DataFrame:
    """The (T_s, mu) points where ``configuration`` exceeds ``fixed`` by at least ``tol``."""
    r = ratio_to(friction, configuration, FIXED)
    return r[r >= 1 + tol - 1e-12].rename("ratio").reset_index()


def _paper_points(friction: pd.DataFrame) -> list[tuple[float, float]]:
    periods = sorted(float(v) for v in friction[TS].unique())
    return [(m, t) for m, spans in PAPER_EXCEPTIONS.items() for t in periods
            if any(a - 1e-9 <= t <= b + 1e-9 for a, b in spans)]


def figure4_exceptions(friction: pd.DataFrame | None) -> Finding:
    """Figure 4: isolated above fixed at mu = 0.15-0.20 (rotor-RFBI-structure and -RFBI)."""
    claim = ("Exceptions where the isolated system's peak disk acceleration exceeds the fixed-base one, "
             "mostly at large friction: at mu_R = 0.20 and T_s = 0.45-0.55, 0.8-1.2 s and at mu_R = 0.15 and "
             "T_s = 0.6, 1.0-1.3 s for rotor-RFBI-structure; similar exceptions at mu = 0.20 and 0.15 for "
             "rotor-RFBI-structure-RFBI (stick-slip transitions imparting energy into the machine).")
    key, src = "F4-exceptions", "Figure 4 text"
    if friction is None or not set(MACHINE_ISOLATED) & set(friction["configuration"]):
        return _missing(key, src, claim, "friction")
    found = {c: exceedances(friction, c) for c in _confs(friction, MACHINE_ISOLATED)}
    paper_pts = _paper_points(friction)
    r1 = ratio_to(friction, "rotor-rfbi-structure", FIXED) if "rotor-rfbi-structure" in found else pd.Series(dtype=float)
    at_paper = {}
    for m, t in paper_pts:
        hit = [v for (tt, mm), v in r1.items() if np.isclose(tt, t) and np.isclose(mm, m)]
        if hit:
            at_paper[(m, t)] = float(hit[0])
    hits = [p for p, v in at_paper.items() if v >= 1 + MATERIAL - 1e-12]
    high = {c: int((f[MU] >= 0.15 - 1e-9).sum()) for c, f in found.items()}
    low = {c: int((f[MU] < 0.15 - 1e-9).sum()) for c, f in found.items()}
    share = len(hits) / len(at_paper) if at_paper else 0.0
    if share >= 0.5 and high.get("rotor-rfbi-structure-rfbi", 1) > 0:
        verdict = AGREES
    elif hits:
        verdict = PARTLY
    else:
        verdict = DISAGREES
    parts = []
    for c, f in found.items():
        if f.empty:
            parts.append(f"`{c}`: none")
            continue
        by_mu = "; ".join(f"mu = {m:g}: T_s = " + ", ".join(f"{t:g}" for t in sorted(g[TS]))
                          + f" (up to {g['ratio'].max():.2f}x)" for m, g in f.groupby(MU))
        parts.append(f"`{c}`: {by_mu}")
    vals = list(at_paper.values())
    span = f"{min(vals):.2f}-{max(vals):.2f}" if vals else "-"
    computed = (f"points where the isolated peak exceeds `fixed` by at least {100 * MATERIAL:.0f}%: " + " | ".join(parts)
                + f". At the paper's {len(at_paper)} exception points of `rotor-rfbi-structure` on this grid the "
                f"isolated/fixed ratio is {span}; {len(hits)} of them are exceedances. Elsewhere, at mu >= 0.15: "
                + _fmt_list(high, "{:d}") + "; at mu < 0.15: " + _fmt_list(low, "{:d}") + ".")
    note = ""
    if verdict != AGREES:
        note = ("The paper's Figure 4 is lost, so how large its exceedances were is unknown. Exceedances away from "
                "the paper's points do not count for the verdict.")
    return Finding(key, src, claim, computed, verdict, note,
                   numbers={"paper_points": len(at_paper), "hits": len(hits), "high_mu": high, "low_mu": low,
                            "ratios_at_paper_points": {f"{m:g}@{t:g}": v for (m, t), v in at_paper.items()}},
                   effect=f"{len(hits)} of {len(at_paper)} paper points >= {1 + MATERIAL:g}x fixed (ratios {span})",
                   secondary=("exceedances off the paper's points: " + " | ".join(parts)) if any(
                       not f.empty for f in found.values()) else "")


#: The scale columns that split a study's table into groups along T_s (one per study that has them).
SCALES = ("machine.shaft.ei_scale", "machine.bearing_damping_scale", "machine.bearing_stiffness_scale")
#: The machine isolator's transition counts: stick to slip, slip to stick, slip reversals.
TRANSITIONS = ("stick_to_slip_machine", "slip_to_stick_machine", "reversals_machine")


def mechanism_groups(name: str, frame: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """One table per (configuration, mu, scale) of a machine-isolated configuration along T_s, with
    the isolated/fixed ratio (``ratio``) and the transition count (``transitions``) at each T_s."""
    scale = next((c for c in SCALES if c in frame.columns and frame[c].nunique() > 1), None)
    on = (TS, MU) + ((scale,) if scale else ())
    count = [c for c in TRANSITIONS if c in frame.columns]
    out = []
    for c in _confs(frame, MACHINE_ISOLATED):
        ratio = ratio_to(frame, c, FIXED, on=on).rename("ratio")
        rows = frame[frame["configuration"] == c]
        n = rows.groupby(list(on))[count].max().sum(axis=1).rename("transitions")
        s2s = rows.groupby(list(on))[list(TRANSITIONS[:2])].min().min(axis=1).rename("both")
        joined = pd.concat([ratio, n, s2s], axis=1, join="inner").reset_index()
        for keys, g in joined.groupby([k for k in on if k != TS]):
            keys = keys if isinstance(keys, tuple) else (keys,)
            label = f"{name} `{c}` " + ", ".join(
                f"{'mu' if k == MU else k.rsplit('.', 1)[-1]} {float(v):g}" for k, v in zip(on[1:], keys))
            out.append((label, g.sort_values(TS)))
    return out


def exceedance_mechanism(friction: pd.DataFrame | None, shaft: pd.DataFrame | None = None,
                         damping: pd.DataFrame | None = None, rigidity: pd.DataFrame | None = None,
                         mass: pd.DataFrame | None = None, loaded: pd.DataFrame | None = None) -> Finding:
    """Figure 4 text: the exceedances come from the RFBI's stick-slip transitions imparting energy,
    and from the machine-isolator interaction when the machine's masses are large.

    Judged in three parts (:data:`~.criteria.CRITERIA` ``F4-mechanism``) over every study with
    ``fixed`` beside the machine-isolated configurations along T_s, and the mass-ratio study;
    part (c) on the loaded-basis mass-ratio table (``loaded``) is a secondary reading.
    """
    claim = ("The exceedances are due to the non-linear stick-slip and slip-reversal transitions of the RFBI "
             "imparting significant energy into the machine; in addition, the interaction between the machine "
             "and its isolator contributes significantly to the amplifications if the masses of the machine and "
             "its base are relatively large.")
    key, src = "F4-mechanism", "Figure 4 text (also Figures 7 and 9)"
    studies = {"friction": friction, "shaft_flexibility": shaft, "bearing_damping": damping,
               "bearing_rigidity": rigidity}
    groups = [gr for name, f in studies.items()
              if f is not None and all(c in f.columns for c in TRANSITIONS[:2]) and FIXED in set(f["configuration"])
              for gr in mechanism_groups(name, f)]
    thr = 1 + MATERIAL - 1e-12
    ex = [(label, g[g["ratio"] >= thr]) for label, g in groups]
    n_ex = sum(len(e) for _, e in ex)
    parts: dict[str, bool | None] = {"a": None, "b": None, "c": None}
    text = []
    if n_ex:
        with_ss = sum(int((e["both"] >= 1).sum()) for _, e in ex)
        parts["a"] = with_ss == n_ex
        text.append(f"(a) {n_ex} exceedances in {sum(1 for _, e in ex if len(e))} groups; the machine isolator "
                    f"stuck and slipped at {with_ss} of them")
        judged, more, lines = 0, 0, []
        for label, g in groups:
            hit = g["ratio"] >= thr
            if hit.all() or not hit.any():
                continue
            a_, b_ = float(g.loc[hit, "transitions"].median()), float(g.loc[~hit, "transitions"].median())
            ok = a_ >= (1 + MATERIAL) * b_ and a_ > 0
            judged += 1
            more += ok
            lines.append(f"{label}: {a_:g} vs {b_:g}")
        if judged:
            parts["b"] = more >= IN_GENERAL * judged
            text.append(f"(b) median transitions at the exceedances vs the group's other points: " + "; ".join(lines)
                        + f" (more by >= {100 * MATERIAL:.0f}% in {more} of {judged} groups; needs "
                        f"{100 * IN_GENERAL:.0f}%)")
    else:
        text.append(f"(a), (b): no exceedance (>= {100 * MATERIAL:.0f}% above `fixed`) in "
                    + (", ".join(n for n, f in studies.items() if f is not None) or "no table") + ": not judged")
    rho = _mass_trend(mass)
    rho_loaded = _mass_trend(loaded)
    secondary = (f"(c) with T_s of the loaded building (`mass_ratio_loaded`, a reading added after the results "
                 f"were seen): median rank correlation {float(np.median(rho_loaded)):.2f}") if rho_loaded else ""
    if rho:
        med = float(np.median(rho))
        parts["c"] = med <= -NO_TREND
        text.append(f"(c) median rank correlation between the mass ratio and the isolated/fixed ratio over "
                    f"{len(rho)} machine-isolated curves: {med:.2f} (needs <= -{NO_TREND:g})")
    else:
        text.append("(c) no mass-ratio table with `fixed`: not judged")
    judged_parts = {k: v for k, v in parts.items() if v is not None}
    if not judged_parts:
        return Finding(key, src, claim, "; ".join(text) + ".", MISSING)
    if all(judged_parts.values()):
        verdict = AGREES if len(judged_parts) == 3 else PARTLY
    else:
        verdict = PARTLY if any(judged_parts.values()) else DISAGREES
    effect = "; ".join(f"({k}) {'holds' if v else 'fails'}" if v is not None else f"({k}) not judged"
                       for k, v in parts.items())
    note = ""
    if verdict != AGREES:
        note = ("Counting transitions shows where they happen, not that their energy causes the exceedance; that "
                "needs the same runs without the transitions (a smoothed friction law), which this tool does not "
                "have.")
    return Finding(key, src, claim, "; ".join(text) + ".", verdict, note,
                   numbers={"exceedances": n_ex, "parts": parts, "mass_ratio_rho": rho}, effect=effect,
                   secondary=secondary)


def _mass_trend(mass: pd.DataFrame | None) -> list[float]:
    """Spearman's rank correlation between the mass ratio and the isolated/fixed ratio, one per
    machine-isolated curve (configuration x T_s x mu) of a mass-ratio table."""
    if mass is None or FIXED not in set(mass["configuration"]):
        return []
    X = MASS_RATIO
    rho = []
    for c in _confs(mass, MACHINE_ISOLATED):
        r = ratio_to(mass, c, FIXED, on=(TS, MU, X)).rename("ratio").reset_index()
        for _, g in r.groupby([TS, MU]):
            rho.append(_spearman(g[X].to_numpy(float), g["ratio"].to_numpy(float)))
    return rho


def tuning_region_best(friction: pd.DataFrame | None) -> Finding:
    """Figure 4 text: in the tuning region the isolated systems, especially rotor-RFBI-structure, are effective."""
    claim = ("In the large-amplitude (tuning) region the isolated systems, especially rotor-RFBI-structure, are "
             "extremely effective in reducing the response of the machine.")
    key, src = "F4-tuning", "Figure 4 text"
    if friction is None:
        return _missing(key, src, claim, "friction")
    fixed = _ok(friction[friction["configuration"] == FIXED], PEAK).groupby(TS)[PEAK].max()
    if fixed.empty:
        return _missing(key, src, claim, "friction (fixed)")
    tuning = [float(t) for t, v in fixed.items() if v >= 0.7 * fixed.max()]
    sel = friction[friction[TS].apply(lambda t: any(np.isclose(t, x) for x in tuning))]
    med = {c: float(ratio_to(sel, c, FIXED).median()) for c in _confs(friction, ISOLATED)}
    if not med:
        return _missing(key, src, claim, "friction (isolated)")
    all_low = all(v <= CONSIDERABLE for v in med.values())
    best = min(med, key=med.get)
    verdict = AGREES if all_low and best == "rotor-rfbi-structure" else PARTLY if all_low else DISAGREES
    return Finding(key, src, claim,
                   "tuning region T_s = " + ", ".join(f"{t:g}" for t in tuning) + " s; median isolated/fixed ratio "
                   "there (every mu): " + _fmt_list(med) + f"; lowest: `{best}`.", verdict,
                   numbers={"tuning": tuning, "median_ratio": med}, effect="median ratio " + _fmt_list(med))


def _prominent_peaks(values: np.ndarray, prominence: float = PROMINENCE) -> list[int]:
    """Indices of the local maxima standing at least ``prominence`` x max above the minima on either side."""
    v = np.asarray(values, float)
    if len(v) < 3 or not np.isfinite(v).all() or v.max() <= 0:
        return []
    out = []
    for i in range(len(v)):
        left = v[:i + 1]
        right = v[i:]
        if (i > 0 and v[i - 1] > v[i]) or (i < len(v) - 1 and v[i + 1] > v[i]):
            continue
        # the lowest point between this one and the nearest higher point on each side
        lh = np.nonzero(left[:-1] > v[i])[0]
        rh = np.nonzero(right[1:] > v[i])[0]
        lmin = left[lh[-1]:].min() if len(lh) else left.min()
        rmin = right[:rh[0] + 2].min() if len(rh) else right.min()
        if v[i] - max(lmin, rmin) >= prominence * v.max():
            out.append(i)
    return out


def _largest_interior_peak(spectrum: pd.Series) -> float | None:
    """T_s of the highest interior local maximum of a spectrum (the grid's ends do not count)."""
    v = spectrum.to_numpy(float)
    inner = [i for i in range(1, len(v) - 1) if v[i] >= v[i - 1] and v[i] >= v[i + 1]]
    return float(spectrum.index[max(inner, key=lambda i: v[i])]) if inner else None


def fixed_dominant_peaks(friction: pd.DataFrame | None, rotor: Mapping[str, Any] | None = None) -> Finding:
    """Figure 4 text: the fixed-base spectra contain several dominant peaks, from rotor-building resonance.

    ``rotor`` is :func:`~rfbi_cli.report.collect.shaft_checks`'s answer: the rotor's whirl
    frequencies on a rigid base at the operating speed (``frequencies_hz``, ``rpm``).
    """
    claim = ("The response spectra of the fixed-base cases contain several dominant peaks: significant energy "
             "is transmitted into the machine where its dominant frequencies are tuned to the structure's "
             "natural frequency (resonance).")
    key, src = "F4-fixed-peaks", "Figure 4 text"
    if friction is None:
        return _missing(key, src, claim, "friction")
    tol = CRITERIA[key].tolerance
    fixed = _ok(friction[friction["configuration"] == FIXED], PEAK).groupby(TS)[PEAK].max().sort_index()
    peaks = _prominent_peaks(fixed.to_numpy(float))
    at = [float(fixed.index[i]) for i in peaks]
    several = len(peaks) >= 2
    text = (f"`fixed` spectrum: {len(peaks)} dominant peak(s) at T_s = " + (", ".join(f"{t:g}" for t in at) or "-")
            + f" s (prominence >= {PROMINENCE:g} x max).")
    numbers: dict[str, Any] = {"peaks_at": at}
    resonance = None
    freqs = [float(f) for f in (rotor or {}).get("frequencies_hz", []) if f > 0]
    if freqs:
        largest = _largest_interior_peak(fixed)
        tuned = {f: 1.0 / f for f in freqs}
        if largest is None:
            resonance = False
            text += " The `fixed` spectrum has no interior local maximum: no peak to explain."
        else:
            near = {f: t for f, t in tuned.items() if abs(largest - t) <= tol * t}
            resonance = bool(near)
            in_grid = [f"{t:.3g} s ({f:.2f} Hz)" for f, t in tuned.items()
                       if fixed.index.min() * (1 - tol) <= t <= fixed.index.max() * (1 + tol)]
            text += (f" Its largest peak is at T_s = {largest:g} s; the rotor's whirl frequencies at "
                     f"{(rotor or {}).get('rpm', float('nan')):g} rpm put the tuning periods 1/f inside the grid at "
                     + (", ".join(in_grid) or "none") + f": the largest peak is "
                     + ("within" if resonance else "not within") + f" {100 * tol:.0f}% of one.")
        numbers.update(largest_peak=largest, tuning_periods=sorted(tuned.values()), resonance=resonance)
    else:
        text += " The rotor's frequencies are not available: only the peak count is judged."
    verdict = AGREES if several and resonance is not False else DISAGREES
    effect = f"{len(peaks)} peaks of prominence >= {PROMINENCE:g} x max (needs 2)"
    if resonance is not None:
        effect += f"; largest peak {'at' if resonance else 'not at'} a rotor-building tuning period"
    return Finding(key, src, claim, text, verdict, numbers=numbers, effect=effect,
                   secondary="peaks of prominence >= 0.05 x max (a reading added after the results were seen): T_s = "
                             + (", ".join(f"{float(fixed.index[i]):g}" for i in _prominent_peaks(fixed.to_numpy(float), 0.05))
                                or "none") + " s")


def slips_insignificant(friction: pd.DataFrame | None) -> Finding:
    """Figure 5 text and conclusions: the sliding displacements are insignificant."""
    claim = ("The sliding displacements are insignificant and may be neglected in most instances; the RFBI "
             "reduces the peak disk response without introducing excessive sliding displacements at the bases of "
             "both machine and structure.")
    key, src = "F5-slip-small", "Figure 5 text; conclusions"
    if friction is None:
        return _missing(key, src, claim, "friction")
    peak_cols = [c for c in ("peak_slip_machine_m", "peak_slip_building_m") if c in friction.columns]
    res_cols = [c for c in ("residual_slip_machine_m", "residual_slip_building_m") if c in friction.columns]
    if not peak_cols:
        return _missing(key, src, claim, "friction (slips)")
    iso = friction[friction["configuration"] != FIXED]
    peak = max(float(np.nanmax(np.abs(iso[c].to_numpy(float)))) for c in peak_cols)
    res = max((float(np.nanmax(np.abs(iso[c].to_numpy(float)))) for c in res_cols), default=0.0)
    if peak <= SLIP_SMALL_M and res <= RESIDUAL_SMALL_M:
        verdict = AGREES
    elif peak <= 2 * SLIP_SMALL_M:
        verdict = PARTLY
    else:
        verdict = DISAGREES
    by = "; ".join(f"`{c}` up to {100 * float(np.nanmax(np.abs(iso[c].to_numpy(float)))):.1f} cm"
                   for c in peak_cols + res_cols)
    return Finding(key, src, claim, f"largest slips over the friction study: {by}.", verdict,
                   numbers={"peak_m": peak, "residual_m": res},
                   effect=f"peak {100 * peak:.1f} cm (limit {100 * SLIP_SMALL_M:g}), residual {100 * res:.1f} cm "
                          f"(limit {100 * RESIDUAL_SMALL_M:g})")


def double_isolation_unnecessary(friction: pd.DataFrame | None) -> Finding:
    """Conclusions: if cost matters, rotor-RFBI-structure-RFBI may be unnecessary."""
    claim = ("If building cost is a major constraint, additional protection at the machine's base within an "
             "isolated structure (rotor-RFBI-structure-RFBI) may be unnecessary: rotor-structure-RFBI already "
             "reduces the floor and so the machine's response significantly.")
    key, src = "cost", "Conclusions"
    need = {"rotor-structure-rfbi", "rotor-rfbi-structure-rfbi"}
    if friction is None or not need <= set(friction["configuration"]):
        return _missing(key, src, claim, "friction (rotor-structure-rfbi, rotor-rfbi-structure-rfbi)")
    single = float(ratio_to(friction, "rotor-structure-rfbi", FIXED).median())
    double = float(ratio_to(friction, "rotor-rfbi-structure-rfbi", FIXED).median())
    good = single <= CONSIDERABLE
    gain = single - double
    verdict = AGREES if good and gain < INSIGNIFICANT else PARTLY if good else DISAGREES
    return Finding(key, src, claim,
                   f"median isolated/fixed ratio over the friction study: `rotor-structure-rfbi` {single:.2f}, "
                   f"`rotor-rfbi-structure-rfbi` {double:.2f} (the second isolator gains {gain:.2f}).", verdict,
                   numbers={"single": single, "double": double}, effect=f"gain of the second isolator {gain:.2f}")
