"""The finding record and the helpers every study module of the findings uses."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

AGREES, PARTLY, DISAGREES, MISSING = "agrees", "partly", "disagrees", "not computed"
VERDICTS = (AGREES, PARTLY, DISAGREES, MISSING)

FIXED = "fixed"
ISOLATED = ("rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi")
MACHINE_ISOLATED = ("rotor-rfbi-structure", "rotor-rfbi-structure-rfbi")
ALL = (FIXED,) + ISOLATED

TS = "building.period"
MU = "isolators.machine.mu"
PEAK = "peak_disk_acc_g"
SLIP = "peak_slip_machine_m"
MASS_RATIO = "building.total_mass_ratio"  # (m_bs + sum m_i) / m_R, the paper's Figure 6 abscissa

from .criteria import (BY_CONSTRUCTION, COMPARISON_CRITERIA, CONSIDERABLE, CRITERIA, FLAT_SPREAD, IN_GENERAL, INSIGNIFICANT,  # noqa: F401
                       MATERIAL, NO_TREND, NUMBER_TOL, PROMINENCE, SAME_SPEED, SPEED_TOL, TREND)


@dataclass
class Finding:
    """One claim of the paper beside what this tool computes.

    Attributes
    ----------
    key : str
        Short id (``C1a``, ``F4-exceptions``, ...).
    source : str
        Where the paper says it (``Conclusion 1``, ``Figure 7 text``).
    claim : str
        The paper's claim.
    computed : str
        What this tool computes, with the numbers.
    verdict : str
        One of ``agrees``, ``partly``, ``disagrees``, ``not computed``.
    note : str
        Why the tool and the paper differ, where the model or the lost figures explain it.
    numbers : dict
        The numbers behind the verdict.
    effect : str
        The effect size the verdict rests on, beside the criterion's minimum.
    secondary : str
        A reading added after the results were seen (never part of the verdict).
    """

    key: str
    source: str
    claim: str
    computed: str
    verdict: str
    note: str = ""
    numbers: dict[str, Any] = field(default_factory=dict)
    effect: str = ""
    secondary: str = ""

    @property
    def criterion(self) -> str:
        """The rule of the verdict, fixed before the results (:mod:`.criteria`)."""
        c = CRITERIA.get(self.key) or COMPARISON_CRITERIA.get(self.key)
        return c.rule if c else ""

    @property
    def by_construction(self) -> str:
        """Why the finding agrees by construction ("" when it does not)."""
        return BY_CONSTRUCTION.get(self.key, "")

    @property
    def physics(self) -> str:
        """Where the tool and the paper differ: which is more plausible, and the experiment that settles it."""
        return PHYSICS.get(self.key, "") if self.verdict in (PARTLY, DISAGREES) else ""

    @property
    def title(self) -> str:
        """A one-line statement of the claim (for the summary table)."""
        return TITLES.get(self.key, self.claim)


#: One-line statements of the claims, by key.
TITLES = {
    "C1a": "a higher friction coefficient raises the peak disk acceleration",
    "C1b": "a higher friction coefficient lowers the machine slip of rotor-RFBI-structure",
    "C1c": "no systematic trend of the machine slip with friction in rotor-RFBI-structure-RFBI",
    "C1d": "the influence of the friction coefficient is rather gradual",
    "C1e": "at small friction the isolated spectra are almost flat over T_s",
    "F4-reduction": "the isolated systems' peaks are considerably lower than fixed",
    "F4-long-periods": "at T_s > 1 s isolation changes the response relatively little",
    "F4-double-isolation": "rotor-RFBI-structure-RFBI reduces best at T_s < 0.5 s",
    "F4-exceptions": "isolated above fixed at mu = 0.15-0.20 (machine-isolated configurations)",
    "F4-tuning": "in the tuning region isolation is extremely effective, especially rotor-RFBI-structure",
    "F4-mechanism": "the exceedances come from stick-slip and machine-isolator interaction",
    "F4-fixed-peaks": "the fixed-base spectra have several dominant peaks (rotor-building resonance)",
    "F5-slip-small": "the sliding displacements are insignificant; no excessive slip at either base",
    "F6a-constant": "Figure 6(a): rotor-structure-RFBI roughly constant over the whole mass-ratio range",
    "F6b-resonance": "Figure 6(b): rotor-RFBI-structure (mu 0.01, T_s 1.0 s) peaks at 50, jumps at 110",
    "F6-compare": "Figure 6(b)-(c): T_s = 1.0 s above T_s = 0.2 s (mass ratio > 50; 45-55)",
    "F7-single-peak": "EI/100, mu = 0.20: the spectra below 0.4 s collapse to a single dominant peak",
    "F7-exceed": "EI/100: isolated exceeds fixed at some periods",
    "F9-large-peaks": "C/3: slight reductions in the large peaks, none at long periods",
    "cost": "if cost matters, rotor-RFBI-structure-RFBI may be unnecessary",
    "C2": "the mass ratio has no significant effect",
    "C3a": "a more flexible shaft (EI/100) raises the peak",
    "F7-factors": "EI/100, T_s = 0.15 s: fixed/isolated = 1.33, 1.60, 2.12",
    "C3b": "less bearing damping (C/3) raises the peak",
    "C3c": "the bearing rigidity (K/100) has no significant influence, except rotor-RFBI-structure at mu_R = 0.01",
    "C4": "instability comes from the bearings' asymmetric stiffness; unbounded beyond Re = 0",
    "F10-threshold": "threshold speed about 2150 rpm (rotor-structure-RFBI)",
    "F10-same": "isolated thresholds almost those of fixed, except rotor-RFBI-structure-RFBI",
    "F11": "stable at 1200 rpm, unbounded at 2300 rpm",
    "F10-other-shaft": "check: a second shaft with the same threshold gives the friction findings the same verdicts",
}

#: Known reasons the model or the lost figures give for a difference, by key.
MODEL_NOTES = {
    "lost-geometry": "The paper's Figure 3 with the shaft's dimensions is lost; the shaft here is chosen so that "
                     "the threshold speed is the paper's 2150 rpm (docs/model.md section 2), not to match its spectra.",
}

#: Where the tool and the paper differ: which is more plausible from the physics, and the
#: experiment (numerical or physical) that would settle it. Shown only when a finding does
#: not agree.
PHYSICS = {
    "C3b": "More plausible: this tool. With these bearing coefficients C*omega at the shaft's bending frequency is "
           "about 5 times the shaft's mid-span stiffness, so the journals barely move relative to the housing and "
           "the bearing damping does little work; dividing it by 3 cannot change the disk's peak much. Settle it: "
           "the paper's shaft (its lost Figure 3) rerun with C and C/3, or a shaft with a bearing-to-shaft stiffness "
           "ratio near 1 (`rfbi sweep` over machine.shaft.length at fixed threshold speed).",
    "C3c": "More plausible: this tool for the stiff-bearing cases (K/100 still leaves the bearings stiffer, in "
           "effect, than the shaft through their damping, see C3b); the paper's exception at mu_R = 0.01 needs the "
           "machine's sliding mode to couple with the bearing modes, which depends on the lost shaft geometry. "
           "Settle it: the eigen analysis of `rotor-rfbi-structure` (linearised `stick` and `slide+`) with K and "
           "K/100, comparing the modes near the floor's dominant frequency.",
    "C2": "Undecided: the paper's own Figure 6 text lists resonances and jumps, so its 'no significant effect' is "
          "a general statement; here the variation sits at low mass ratios where the machine is a large share of "
          "the floor mass. Settle it: Figure 6 with `building.period_basis: loaded` (T_s of the building with the "
          "machine on board), which removes the detuning a heavy machine causes.",
    "F4-exceptions": "Undecided: exceedances come from stick-slip transitions and are sensitive to the shaft "
                     "geometry (lost), the integrator (the paper's Newmark with a 0.01 mm/s sticking threshold, "
                     "here exact transitions) and the record. Settle it: rerun the paper's points with the Newmark "
                     "integrator and its velocity threshold (`solver.integrator`) and compare.",
    "F7-factors": "Undecided: the factors depend on where the tuning peak of the EI/100 shaft falls, i.e. on the "
                  "lost shaft geometry. Settle it: a shaft whose EI/100 fixed-base spectrum peaks at 0.15 s "
                  "(tune machine.shaft.length), then the factors at mu 0.01 and 0.20.",
    "F5-slip-small": "More plausible: this tool's numbers, for a 4 s isolator with El Centro: a 4 s oscillator's "
                     "spectral displacement for El Centro (5-10% damping) is of order 20-30 cm, so slips of 6-26 cm "
                     "are what the physics gives; 'insignificant' is the paper's judgement, not a number. Settle "
                     "it: the paper's slip spectra (Figure 5, lost) or a shake-table test of an RFBI at T_b = 4 s.",
    "F6b-resonance": "Undecided: a resonance at one mass ratio needs the machine's dominant frequency to meet the "
                     "rotor-RFBI-structure frequency at that ratio, which depends on the lost shaft geometry and on "
                     "what T_s means (`building.period_basis`). Settle it: the eigen frequencies of the coupled "
                     "system against the mass ratio, compared with the floor's dominant frequency.",
    "C1a": "More plausible: the paper's trend, which is the physics of a friction fuse: the force an RFBI passes "
           "grows with mu N, so the floor and the machine feel more. Settle it: the friction study itself.",
    "C1b": "More plausible: the paper's trend (less friction, more slip, as for a harmonically driven slider). "
           "Settle it: the friction study's slip spectra against Mostaghel's harmonic solution for a filtered input.",
    "C1c": "Undecided: with two sliding interfaces the machine's slip depends on the building's stick-slip timing. "
           "Settle it: the same study with several records; a systematic trend would survive a change of record.",
    "C1d": "Both readings fit the physics: at mu = 0.01 the isolators barely transmit, so most of the change comes "
           "in the first step of mu; whether that is 'gradual' depends on the grid. Settle it: a finer mu grid "
           "near 0 (0.005-0.05) shows whether the change is smooth.",
    "C1e": "More plausible: the paper: a sliding isolator at small mu caps the force it passes whatever the period. "
           "Settle it: the friction study at mu = 0.01 with other records.",
    "F4-reduction": "More plausible: the paper; isolation cuts the floor's and the machine's input at the tuning "
                    "periods. Settle it: the friction study.",
    "F4-tuning": "Undecided between the isolated systems: the double isolation adds a second fuse, so it is "
                 "lowest here; the paper's 'especially rotor-RFBI-structure' may refer to its lost Figure 4(b). "
                 "Settle it: the paper's Figure 4 or the same study with the paper's shaft geometry.",
    "F4-long-periods": "More plausible: this tool for a machine on its own isolator: a slow floor still makes the "
                       "machine's mat slide at mu <= 0.1, cutting its peak; the building's isolator alone does "
                       "little at T_s > 1 s, as the paper says. Settle it: the ratio by configuration and mu at "
                       "T_s > 1 s from this study (shown), against the paper's lost Figure 4.",
    "F4-double-isolation": "More plausible: the paper; two fuses in series pass the least. Settle it: the friction study.",
    "F4-mechanism": "Undecided on the energy, against the paper on the counts. The exceedances here (the EI/100 "
                    "shaft at mu = 0.2) come where the machine's isolator sticks most of the time and slips in a "
                    "few bursts without reversals, with fewer transitions than the points that do not exceed: if "
                    "the transitions impart the energy, it is the size of each jump, not their number. And a "
                    "heavier machine (a smaller mass ratio) lowers the isolated/fixed ratio here rather than "
                    "raising it (with T_s of the bare building a heavy machine also detunes the building; see the "
                    "secondary reading for the loaded basis). Settle it: the work of the machine isolator's friction "
                    "force on the machine over each slip burst (`rfbi run --history` at the exceedance points), and "
                    "the same runs with a regularised friction law that removes the jumps, compared point by point.",
    "F4-fixed-peaks": "More plausible: this tool, for this machine. The rotor's whirl modes that fall on the T_s grid "
                      "(7.15 and 7.46 Hz at 880 rpm: T_s of about 0.14 s) are about 70% critically damped by the "
                      "bearings (see C3b), so tuning the building to them amplifies little: the `fixed` spectrum "
                      "dips at 0.15 s, and its shape follows the floor motion the record gives; the lightly damped "
                      "modes (22-25 Hz, 1-5% damping) would need T_s of about 0.04 s, below any building here. The "
                      "paper's machine (its lost Figure 3) may have had lightly damped modes in the buildings' range. "
                      "Settle it: the paper's shaft and bearings, or the fixed-base study on a grid down to T_s = "
                      "0.03 s, where the 22-25 Hz modes are tuned.",
    "cost": "More plausible: this tool's number, with the paper's reasoning: the second isolator still lowers the "
            "median peak by about 0.2 of the fixed-base value here; whether that is worth its cost is not a "
            "physics question. Settle it: the friction study's ratios (shown) against a cost model.",
    "F6a-constant": "More plausible: this tool for light buildings: at a mass ratio of 5 the machine and its mat "
                    "are 40% of the building's mass and detune it (T_s of the bare building). Settle it: Figure 6 "
                    "with `building.period_basis: loaded` (the table below).",
    "F6-compare": "Undecided: the comparisons depend on where resonances fall over the mass ratio, set by the lost "
                  "shaft geometry and the period basis. Settle it: the loaded-basis table (below) and the coupled "
                  "system's eigen frequencies against the mass ratio.",
    "C3a": "More plausible: the paper; a softer shaft brings its bending mode down to the floor's frequencies. "
           "Settle it: the shaft study (both mu).",
    "F7-single-peak": "Undecided: a single dominant peak needs the EI/100 rotor's bending mode to sit in the "
                      "short-period range, which depends on the lost shaft geometry. Settle it: the EI/100 rotor's "
                      "first frequency against 1/T_s over T_s < 0.4 s.",
    "F7-exceed": "Plausible either way: exceedances come from stick-slip transitions. Settle it: as F4-mechanism.",
    "F9-large-peaks": "More plausible: this tool, for the reason of C3b: the journals barely move, so the bearing "
                      "damping cannot reduce even the large peaks. Settle it: as C3b (a shaft with a bearing-to-"
                      "shaft stiffness ratio near 1).",
    "C4": "More plausible: the paper; the symmetrised stiffness removes the instability here too. Settle it: the "
          "eigen analysis with the stiffness symmetrised (shown).",
    "F10-threshold": "By construction (see above): no evidence either way. Settle it: the paper's shaft geometry.",
    "F11": "More plausible: the paper: beyond the threshold the linear bearing model grows without bound (here it "
           "reaches contact, `journal_contact`). Settle it: the speed study.",
    "F10-other-shaft": "The verdicts that change with the shaft are not evidence for or against the paper: they "
                       "depend on a dimension the paper's lost Figure 3 held, and a threshold speed does not fix it "
                       "(it pins the first bending frequency, not the shaft's mass or its higher modes). Settle it: "
                       "the paper's shaft (its Figure 3, or the thesis it comes from) in `machine.shaft`.",
    "F10-same": "More plausible: the paper, for the machine as it runs. A permanent slide (sgn = +1) is a "
                "linearisation the machine never keeps: after the record its isolator sticks, and held isolators "
                "give the fixed-base threshold. Settle it: the time-domain check (record + free decay, bisected in "
                "rpm; the table of thresholds by linearisation); its result is the secondary reading here. The verdict stays that of the criterion fixed beforehand (the paper's linearisation).",
}


def all_some_none(flags: Sequence[bool]) -> str:
    """``agrees`` when every flag holds, ``partly`` when some do, ``disagrees`` when none.

    Examples
    --------
    >>> all_some_none([True, True]), all_some_none([True, False]), all_some_none([False])
    ('agrees', 'partly', 'disagrees')
    """
    if not flags:
        return MISSING
    if all(flags):
        return AGREES
    return PARTLY if any(flags) else DISAGREES


def _ok(frame: pd.DataFrame, column: str) -> pd.DataFrame:
    vals = frame[column].to_numpy(dtype=float)
    return frame[np.isfinite(vals)]


def _confs(frame: pd.DataFrame, wanted: Sequence[str]) -> list[str]:
    have = set(frame["configuration"])
    return [c for c in wanted if c in have]


def _spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's rank correlation; 0 when either side is constant (no trend)."""
    if len(x) < 3 or np.ptp(y) == 0 or np.ptp(x) == 0:
        return 0.0
    return float(pd.Series(x).corr(pd.Series(y), method="spearman"))


def trend_over_mu(frame: pd.DataFrame, configuration: str, value: str, mu: str = MU, period: str = TS) -> float:
    """Median over T_s of the rank correlation between mu and ``value`` in one configuration."""
    rows = _ok(frame[frame["configuration"] == configuration], value)
    rhos = [_spearman(g[mu].to_numpy(float), g[value].to_numpy(float)) for _, g in rows.groupby(period)]
    return float(np.median(rhos)) if rhos else float("nan")


def ratio_to(frame: pd.DataFrame, configuration: str, reference: str, value: str = PEAK,
             on: Sequence[str] = (TS, MU)) -> pd.Series:
    """``value`` of ``configuration`` over that of ``reference`` at each point ``on``."""
    def side(conf: str) -> pd.Series:
        rows = _ok(frame[frame["configuration"] == conf], value)
        return rows.groupby(list(on))[value].max()

    a, b = side(configuration), side(reference)
    joined = pd.concat([a.rename("a"), b.rename("b")], axis=1, join="inner")
    return joined["a"] / joined["b"]


def ratio_between(frame: pd.DataFrame, configuration: str, param: str, changed: float, base: float,
                  value: str = PEAK, period: str = TS) -> pd.Series:
    """``value`` with ``param = changed`` over ``value`` with ``param = base``, per T_s."""
    rows = _ok(frame[frame["configuration"] == configuration], value)

    def at(v: float) -> pd.Series:
        sel = rows[np.isclose(rows[param].to_numpy(float), v, rtol=1e-6)]
        return sel.groupby(period)[value].max()

    joined = pd.concat([at(changed).rename("a"), at(base).rename("b")], axis=1, join="inner")
    return joined["a"] / joined["b"]


def _mus(frame: pd.DataFrame, mu: str = MU) -> list[float]:
    return sorted(float(v) for v in frame[mu].dropna().unique())


def _fmt_list(items: Mapping[str, float], fmt: str = "{:.2f}") -> str:
    return "; ".join(f"`{k}` {fmt.format(v)}" for k, v in items.items())


def _missing(key: str, source: str, claim: str, what: str) -> Finding:
    return Finding(key, source, claim, f"no {what} table", MISSING)


# The suite study's finding (issue 15; rfbi_cli/report/findings/suite.py), kept apart from
# the entries above so that edits of those stay separate.
TITLES["S-ranking"] = "the paper's ranking of the configurations holds over records"
PHYSICS["S-ranking"] = (
    "More plausible: neither a priori. The ranking was found on one record; a record whose energy sits at other "
    "periods moves the building's and the isolators' share of the reduction, so the order may change with the "
    "record while the physics stays the same. Settle it: more records of the same kind (the 11 of ASCE 7-22 Chapter "
    "16, `rfbi sweep` with `suite:` over a PEER download) and the ranking per record; a record for which it fails "
    "rerun with its spectrum matched (`scale: lsq` over a narrower range) to see whether its shape is the cause.")
