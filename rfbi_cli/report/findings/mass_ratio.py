"""The mass-ratio study's findings (the paper's Figure 6 and Conclusion 2)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .base import (AGREES, DISAGREES, FIXED, FLAT_SPREAD, INSIGNIFICANT, ISOLATED, MASS_RATIO, MATERIAL, MU, PARTLY, PEAK,
                   PROMINENCE, TS, Finding, _missing, _ok, all_some_none)
from .friction import _prominent_peaks

X = MASS_RATIO


#: The mass ratio above which the building is "heavy" (the machine a light component).
HEAVY = 20.0


def mass_ratio_insignificant(mass: pd.DataFrame | None) -> Finding:
    """Conclusion 2: the mass ratio has, in general, no significant effect on the peak."""
    claim = ("Variations in the mass ratio (m_bs + sum m_i)/m_R (5-200), in general, have no significant effect "
             "on the peak disk response (exceptions: rotor-RFBI-structure at mu_R = 0.01, T_s = 1.0 s with a "
             "resonance peak near 50; rotor-RFBI-structure-RFBI at mu = 0.20 fluctuating at low ratios).")
    key, src = "C2", "Conclusion 2; Figure 6"
    x = X
    if mass is None:
        return _missing(key, src, claim, "mass_ratio")

    spread = _spread
    curves = []
    for (c, t, m), g in _ok(mass[mass["configuration"].isin(ISOLATED)], PEAK).groupby(["configuration", TS, MU]):
        v = g.groupby(x)[PEAK].max()
        curves.append((c, float(t), float(m), spread(v.to_numpy(float)),
                       spread(v[v.index >= HEAVY - 1e-9].to_numpy(float))))
    if not curves:
        return _missing(key, src, claim, "mass_ratio (isolated)")
    share = float(np.mean([r[3] <= FLAT_SPREAD for r in curves]))
    heavy = float(np.mean([r[4] <= FLAT_SPREAD for r in curves]))
    verdict = AGREES if share >= 0.75 else PARTLY if share >= 0.4 else DISAGREES
    sens = sorted((r for r in curves if r[3] > FLAT_SPREAD), key=lambda r: -r[3])
    listed = "; ".join(f"`{c}` T_s = {t:g} s, mu = {m:g}: {100 * s:.0f}% ({100 * h:.0f}% from {HEAVY:g})"
                       for c, t, m, s, h in sens[:6]) or "none"
    lo, hi = float(mass[x].min()), float(mass[x].max())
    fixed_spread = []
    for _, g in _ok(mass[mass["configuration"] == FIXED], PEAK).groupby(TS):
        v = g.groupby(x)[PEAK].max()
        fixed_spread.append((spread(v.to_numpy(float)), spread(v[v.index >= HEAVY - 1e-9].to_numpy(float))))
    note = ""
    if verdict != AGREES:
        note = (f"Most of the variation here lies below a mass ratio of {HEAVY:g}, where the machine and its mat "
                "(2 m_R on the top floor) are a large share of the building: with `building.period_basis: bare` "
                "the storey stiffness is set from T_s of the bare building (floor masses only), so a heavy machine "
                "lengthens the coupled building's periods (1.38x at a mass ratio of 5) and changes the floor "
                "motion; the report's `mass_ratio_loaded` table removes that.")
        if fixed_spread:
            note += (" `fixed` varies the same way: spread " + ", ".join(f"{100 * a:.0f}%" for a, _ in fixed_spread)
                     + f" over {lo:g}-{hi:g}, " + ", ".join(f"{100 * b:.0f}%" for _, b in fixed_spread)
                     + f" over {HEAVY:g}-{hi:g} (one per T_s).")
        note += " The paper's Figure 6 is lost: how flat its curves were at the low ratios is unknown."
    return Finding(key, src, claim,
                   f"{sum(r[3] <= FLAT_SPREAD for r in curves)} of {len(curves)} isolated curves (configuration x "
                   f"T_s x mu) vary by at most {100 * FLAT_SPREAD:.0f}% ((max - min)/median) over the mass ratio "
                   f"{lo:g}-{hi:g} ({100 * share:.0f}%). The most sensitive curves: {listed}.",
                   verdict, note, effect=f"{100 * share:.0f}% of the curves flat (needs 75%; 40% for partly)",
                   secondary=f"{100 * heavy:.0f}% of the curves are flat over the heavier buildings ({HEAVY:g}-{hi:g}) "
                             "only (a reading added after the results were seen; it does not change the verdict)",
                   numbers={"share_flat": share, "share_flat_heavy": heavy, "curves": len(curves),
                                     "sensitive": [(c, t, m, round(s, 3)) for c, t, m, s, _ in sens]})



def _spread(v: np.ndarray) -> float:
    return float((v.max() - v.min()) / np.median(v)) if len(v) else float("nan")


def _curve(mass: pd.DataFrame, conf: str, period: float, mu: float) -> pd.Series:
    rows = _ok(mass[(mass["configuration"] == conf) & np.isclose(mass[TS].to_numpy(float), period)
                    & np.isclose(mass[MU].to_numpy(float), mu)], PEAK)
    return rows.groupby(X)[PEAK].max().sort_index()


def rotor_structure_rfbi_constant(mass: pd.DataFrame | None) -> Finding:
    """Figure 6(a): rotor-structure-RFBI roughly constant over the whole mass-ratio range."""
    claim = "Figure 6(a): the disk acceleration of rotor-structure-RFBI remains roughly constant over the whole mass-ratio range."
    key, src = "F6a-constant", "Figure 6 text"
    if mass is None or "rotor-structure-rfbi" not in set(mass["configuration"]):
        return _missing(key, src, claim, "mass_ratio (rotor-structure-rfbi)")
    rows = _ok(mass[mass["configuration"] == "rotor-structure-rfbi"], PEAK)
    spreads = {f"T_s {t:g}, mu {m:g}": _spread(g.groupby(X)[PEAK].max().to_numpy(float))
               for (t, m), g in rows.groupby([TS, MU])}
    flat = [v <= FLAT_SPREAD for v in spreads.values()]
    share = float(np.mean(flat))
    verdict = AGREES if all(flat) else PARTLY if share >= 0.5 else DISAGREES
    return Finding(key, src, claim, "spread (max - min)/median over the mass ratio: "
                   + "; ".join(f"{k}: {100 * v:.0f}%" for k, v in spreads.items()) + ".", verdict,
                   numbers={"spread": spreads}, effect=f"largest spread {100 * max(spreads.values()):.0f}% "
                   f"(limit {100 * FLAT_SPREAD:.0f}%)")


def resonance_and_jump(mass: pd.DataFrame | None) -> Finding:
    """Figure 6(b): rotor-RFBI-structure (mu 0.01, T_s 1.0 s) peaks at a mass ratio of 50, jumps at 110."""
    claim = ("Figure 6(b): the peak disk response of rotor-RFBI-structure (mu_R = 0.01, T_s = 1.0 s) has a "
             "dominant peak at a mass ratio of 50 and a discrete upward jump at 110, almost constant beyond.")
    key, src = "F6b-resonance", "Figure 6 text"
    if mass is None:
        return _missing(key, src, claim, "mass_ratio")
    v = _curve(mass, "rotor-rfbi-structure", 1.0, 0.01)
    if len(v) < 3:
        return _missing(key, src, claim, "mass_ratio (rotor-rfbi-structure, mu 0.01, T_s 1.0 s)")
    step = float(np.min(np.diff(v.index.to_numpy(float))))
    if step > 10 + 1e-9:
        return Finding(key, src, claim, f"the mass-ratio grid is too coarse (step {step:g}; needs <= 10)", "not computed")
    x, y = v.index.to_numpy(float), v.to_numpy(float)
    peaks = [x[i] for i in _prominent_peaks(y)]
    resonance = any(40 - 1e-9 <= p <= 60 + 1e-9 for p in peaks)
    rises = [(x[i + 1], y[i + 1] / y[i] - 1) for i in range(len(x) - 1) if 100 - 1e-9 <= x[i + 1] <= 120 + 1e-9]
    jump = any(r >= 0.10 for _, r in rises)
    beyond = y[x >= 110 - 1e-9]
    flat = len(beyond) >= 2 and _spread(beyond) <= INSIGNIFICANT
    flags = [resonance, jump, flat]
    verdict = all_some_none(flags)
    top = max((r for _, r in rises), default=float("nan"))
    return Finding(key, src, claim,
                   "dominant peaks at mass ratios " + (", ".join(f"{p:g}" for p in peaks) or "none")
                   + f"; the largest rise in 100-120: {100 * top:+.0f}% per step; spread beyond 110: "
                   f"{100 * _spread(beyond):.0f}%.", verdict,
                   numbers={"peaks": peaks, "largest_rise": top, "spread_beyond": _spread(beyond)},
                   effect=f"resonance {resonance}, jump {jump}, flat beyond {flat}")


def _higher(a: pd.Series, b: pd.Series, lo: float, hi: float) -> tuple[bool, float]:
    j = pd.concat([a.rename("a"), b.rename("b")], axis=1, join="inner")
    j = j[(j.index >= lo - 1e-9) & (j.index <= hi + 1e-9)]
    if j.empty:
        return False, float("nan")
    r = j["a"] / j["b"]
    return bool((r >= 1 + MATERIAL).mean() >= 0.8), float(r.median())


def period_comparisons(mass: pd.DataFrame | None) -> Finding:
    """Figure 6(b)-(c): T_s = 1.0 s above T_s = 0.2 s in the stated mass-ratio ranges."""
    claim = ("Figure 6(c): rotor-RFBI-structure-RFBI (mu = 0.2) responds more at T_s = 1.0 s than at 0.2 s for "
             "mass ratios > 50; Figure 6(b): rotor-RFBI-structure (mu_R = 0.01) at T_s = 1.0 s more than at 0.2 s "
             "for mass ratios 45-55.")
    key, src = "F6-compare", "Figure 6 text"
    if mass is None:
        return _missing(key, src, claim, "mass_ratio")
    cases = {"rotor-rfbi-structure-rfbi, mu 0.2, > 50": ("rotor-rfbi-structure-rfbi", 0.2, 50 + 1e-6, 1e9),
             "rotor-rfbi-structure, mu 0.01, 45-55": ("rotor-rfbi-structure", 0.01, 45, 55)}
    flags, parts, med = [], [], {}
    for name, (c, m, lo, hi) in cases.items():
        a, b = _curve(mass, c, 1.0, m), _curve(mass, c, 0.2, m)
        if a.empty or b.empty:
            continue
        ok, r = _higher(a, b, lo, hi)
        flags.append(ok)
        med[name] = r
        parts.append(f"{name}: median ratio T_s 1.0 / 0.2 = {r:.2f}")
    if not flags:
        return _missing(key, src, claim, "mass_ratio (T_s 0.2 and 1.0 at the panels' mu)")
    return Finding(key, src, claim, "; ".join(parts) + ".", all_some_none(flags), numbers={"median_ratio": med},
                   effect="; ".join(f"{k}: {v:.2f}" for k, v in med.items()) + f" (needs >= {1 + MATERIAL:g})")
