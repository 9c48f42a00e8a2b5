"""A check of the agreement by construction: the friction study's findings with a second shaft of
the same threshold speed (``studies/other_shaft.yaml``)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import pandas as pd

from .base import AGREES, DISAGREES, MISSING, PARTLY, SPEED_TOL, Finding, _missing
from .criteria import CRITERIA

#: The paper's threshold speed of rotor-structure-RFBI (Figures 10-11) [rpm].
PAPER_THRESHOLD = 2150.0

FindingFn = Callable[..., Finding]


def friction_verdicts(findings: Sequence[tuple[FindingFn, tuple[str, ...]]], friction: pd.DataFrame,
                      rotor: Mapping[str, Any] | None) -> dict[str, Finding]:
    """Every finding whose first table is the friction study's, from ``friction`` and the rotor's
    frequencies (``rotor_modes``) alone: the other tables it reads are left out, the same way for
    either shaft."""
    return verdicts_with(findings, {"friction": friction, "rotor_modes": rotor})


def peak_change(friction: pd.DataFrame, other: pd.DataFrame) -> dict[str, tuple[float, float]]:
    """|other / default - 1| of the peak disk acceleration at each (T_s, mu): median and largest, per configuration."""
    from .base import MU, PEAK, TS, _ok

    out = {}
    for c in friction["configuration"].unique():
        a = _ok(friction[friction["configuration"] == c], PEAK).groupby([TS, MU])[PEAK].max()
        b = _ok(other[other["configuration"] == c], PEAK).groupby([TS, MU])[PEAK].max()
        r = (pd.concat([a.rename("a"), b.rename("b")], axis=1, join="inner").eval("b / a") - 1).abs()
        if len(r):
            out[str(c)] = (float(r.median()), float(r.max()))
    return out


#: Tables no finding of the check may read: those of the eigen and speed analyses, which are not
#: rerun with the second shaft.
NOT_RERUN = ("eigen", "eigen_symmetric", "stability", "speed")


def verdicts_with(findings: Sequence[tuple[FindingFn, tuple[str, ...]]], given: Mapping[str, Any],
                  skip: Sequence[str] = ()) -> dict[str, Finding]:
    """Every finding (but this check and the keys in ``skip``) whose first table is in ``given``
    and which reads no table of :data:`NOT_RERUN`, computed from ``given`` (others left out)."""
    out = {}
    for fn, needs in findings:
        if fn is other_shaft_check or not needs or needs[0] not in given or set(needs) & set(NOT_RERUN):
            continue
        f = fn(*(given.get(n) for n in needs))
        if f.key not in skip:
            out[f.key] = f
    return out


def other_shaft_check(friction: pd.DataFrame | None, other: pd.DataFrame | None,
                      rotor: Mapping[str, Any] | None = None, other_checks: Mapping[str, Any] | None = None,
                      pairs: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]] | None = None,
                      findings: Sequence[tuple[FindingFn, tuple[str, ...]]] | None = None) -> Finding:
    """The default shaft was chosen to give the paper's threshold; a second shaft chosen the same
    way gives the friction study's findings the same verdicts (or not).

    Parameters
    ----------
    friction, other : DataFrame
        The friction study with the default shaft and the same grid with the second shaft.
    rotor, other_checks : mapping
        :func:`~rfbi_cli.report.collect.shaft_checks` of the default and of the second shaft
        (``threshold_rpm``, ``frequencies_hz``).
    pairs : mapping, optional
        Study name -> (its table, the table of its rerun with the second shaft): the other
        findings, compared the same way, are the secondary reading.
    findings : sequence, optional
        The findings registry (default :data:`rfbi_cli.report.findings.FINDINGS`).
    """
    claim = ("(A check, not a claim of the paper.) The threshold speed of about 2150 rpm agrees by construction: "
             "the default shaft was chosen to give it. A different shaft chosen the same way should leave the "
             "other verdicts where they are, if they do not rest on that choice.")
    key, src = "F10-other-shaft", "Figures 10-11; the friction study (Figures 4-5) rerun"
    if friction is None or other is None:
        return _missing(key, src, claim, "friction and other_shaft")
    if findings is None:
        from . import FINDINGS as findings  # the registry (imported here: it imports this module)
    thr = (other_checks or {}).get("threshold_rpm")
    base = friction_verdicts(findings, friction, rotor)
    alt = friction_verdicts(findings, other, other_checks)
    keys = [k for k in base if base[k].verdict != MISSING or alt[k].verdict != MISSING]
    same = [k for k in keys if base[k].verdict == alt[k].verdict]
    share = len(same) / len(keys) if keys else 0.0
    c = CRITERIA[key]
    thr_ok = thr is not None and abs(thr / PAPER_THRESHOLD - 1) <= c.tolerance
    if not keys:
        return _missing(key, src, claim, "friction findings")
    verdict = (AGREES if share >= c.min_effect else PARTLY if share >= 0.5 else DISAGREES) if thr_ok else DISAGREES
    changed = [k for k in keys if k not in same]
    unjudged = [k for k in base if k not in keys]
    change = peak_change(friction, other)
    first = [list((rotor or {}).get("frequencies_hz", []))[:4], list((other_checks or {}).get("frequencies_hz", []))[:4]]
    thr_text = f"{thr:.0f} rpm" if thr is not None else "none in the range"
    computed = (f"the second shaft's threshold (`rotor-structure-rfbi`, T_s = 0.2 s, mu = 0.1): {thr_text} "
                f"({'within' if thr_ok else 'not within'} {100 * SPEED_TOL:.0f}% of {PAPER_THRESHOLD:.0f}); "
                f"{len(same)} of {len(keys)} friction findings keep their verdict"
                + ("; changed: " + "; ".join(f"`{k}` {base[k].verdict} -> {alt[k].verdict}" for k in changed)
                   if changed else "")
                + (" (not judged from the friction table alone with either shaft: "
                   + ", ".join(f"`{k}`" for k in unjudged) + ")" if unjudged else "")
                + ". Peak disk acceleration, second shaft over default, |ratio - 1| median (largest) per "
                "configuration: " + "; ".join(f"`{c}` {100 * m:.1f}% ({100 * x:.1f}%)" for c, (m, x) in change.items())
                + (". The rotor's lowest whirl frequencies at the operating speed: "
                   + ", ".join(f"{v:.2f}" for v in first[0]) + " Hz (default), "
                   + ", ".join(f"{v:.2f}" for v in first[1]) + " Hz (second shaft)" if all(first) else "") + ".")
    secondary, more = "", {}
    if pairs:
        given_a = {"friction": friction, "rotor_modes": rotor, **{n: a for n, (a, _) in pairs.items()}}
        given_b = {"friction": other, "rotor_modes": other_checks, **{n: b for n, (_, b) in pairs.items()}}
        sa = verdicts_with(findings, given_a, skip=keys)
        sb = verdicts_with(findings, given_b, skip=keys)
        more = {k: (sa[k].verdict, sb[k].verdict) for k in sa
                if k in sb and (sa[k].verdict != MISSING or sb[k].verdict != MISSING)}
        kept = [k for k, (a, b) in more.items() if a == b]
        if more:
            secondary = (f"with the {', '.join(sorted(pairs))} studies rerun with the second shaft, {len(kept)} of "
                         f"{len(more)} more findings keep their verdict"
                         + ("; changed: " + "; ".join(f"`{k}` {a} -> {b}" for k, (a, b) in more.items() if a != b)
                            if len(kept) < len(more) else ""))
    note = ("A threshold speed pins more than one number: a uniform shaft with the disk at mid-span chosen for "
            "the same threshold keeps the rotor's low whirl frequencies within a few percent (above), so the "
            "spectra barely move. The check shows that the verdicts do not rest on the shaft's diameter or mass; "
            "it cannot show that they survive a machine with other low frequencies (another disk position, a "
            "stepped shaft, other bearings), which this constraint does not explore.")
    if verdict != AGREES:
        note = ("The verdicts that changed rest on the shaft, whose dimensions the paper's lost Figure 3 held; "
                "for those the reproduction cannot say whether the paper's claim holds for the paper's machine. "
                + note)
    return Finding(key, src, claim, computed, verdict, note,
                   numbers={"threshold_rpm": thr, "same": same, "changed": changed, "peak_change": change,
                            "verdicts": {k: (base[k].verdict, alt[k].verdict) for k in keys},
                            "secondary_verdicts": more},
                   secondary=secondary,
                   effect=f"{len(same)} of {len(keys)} verdicts unchanged ({100 * share:.0f}%; needs "
                          f"{100 * c.min_effect:.0f}%), threshold {thr_text}")
