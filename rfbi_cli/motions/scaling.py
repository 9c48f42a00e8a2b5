"""Scale factors of the records of a suite, from their spectra and a target.

Rules (:data:`RULES`), each giving one factor per record:

``none``
    1.
``pga``
    ``target PGA / record PGA`` (the target PGA is ``pga`` in g, or the target's Sa at T = 0).
``sa``
    ``target Sa(T1) / record Sa(T1)`` at one period ``period``.
``lsq``
    Least squares in log space over ``[t_lo, t_hi]``, one factor per record, as the PEER
    NGA-West2 database scales: ``ln f = mean over T of (ln Sa_target - ln Sa_record)``
    (uniform weights on the spectrum's periods inside the range).
``suite``
    The code rule of amplitude scaling: each record's ``lsq`` factor (its shape matched),
    then one common factor for the whole suite, the smallest such that the suite's mean
    spectrum is nowhere below ``fraction`` of the target over ``[t_lo, t_hi]``.
    ``fraction`` = 0.9 is ASCE 7-22 section 16.2.3 (the average spectrum not below 90 % of the
    target over the period range); 1.0 is the stricter rule for isolated structures
    (Chapter 17: not below the target). ASCE 7 averages the maximum-direction spectra of the
    horizontal pairs; rfbi runs one horizontal direction, so the mean is over the spectra of
    the components the suite runs (see docs/ground-motions.md).

Bounds: every factor must lie in ``[lo, hi]`` (default 0.25 to 4). A factor outside is an
error naming the record (a record that needs more than that is a poor match to the target,
and clipping it would silently break the rule being applied); ``clip=True`` clips instead
and returns a warning per clipped record.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .spectra import DEFAULT_DAMPING, Spectrum
from .targets import Target

#: The scaling rules, in the order the documentation gives them.
RULES: tuple[str, ...] = ("none", "pga", "sa", "lsq", "suite")

#: Default bounds of a scale factor.
DEFAULT_BOUNDS: tuple[float, float] = (0.25, 4.0)

#: The ASCE 7-22 Chapter 16 fraction of the target the suite's mean must reach.
ASCE7_FRACTION = 0.9


@dataclass(frozen=True)
class ScalingRule:
    """How to scale: a rule of :data:`RULES` and its parameters.

    Attributes
    ----------
    rule
        ``none``, ``pga``, ``sa``, ``lsq`` or ``suite``.
    pga
        Target PGA in g for ``pga`` (``None``: the target's Sa at T = 0).
    period
        The period of ``sa`` in s.
    t_lo, t_hi
        The period range of ``lsq`` and ``suite`` in s.
    fraction
        ``suite``: the fraction of the target the mean spectrum must not fall below.
    damping
        Damping ratio of the spectra compared (0.05).
    bounds
        Allowed factors ``(lo, hi)``.
    clip
        Clip a factor outside the bounds (with a warning) instead of an error.
    """

    rule: str = "none"
    pga: float | None = None
    period: float | None = None
    t_lo: float | None = None
    t_hi: float | None = None
    fraction: float = ASCE7_FRACTION
    damping: float = DEFAULT_DAMPING
    bounds: tuple[float, float] = DEFAULT_BOUNDS
    clip: bool = False

    def __post_init__(self) -> None:
        if self.rule not in RULES:
            raise InputError(f"expected a scaling rule {', '.join(RULES)}, found {self.rule!r}", key="rule")
        lo, hi = self.bounds
        if not (0.0 < lo <= 1.0 <= hi and math.isfinite(hi)):
            raise InputError(f"expected bounds 0 < lo <= 1 <= hi, found {lo:g}, {hi:g}", key="bounds")
        if self.rule == "sa" and (self.period is None or not self.period > 0.0):
            raise InputError("expected period > 0 s for the 'sa' rule", key="period")
        if self.rule in ("lsq", "suite"):
            if self.t_lo is None or self.t_hi is None or not 0.0 < self.t_lo < self.t_hi:
                found = "none" if self.t_lo is None or self.t_hi is None else f"{self.t_lo:g}, {self.t_hi:g}"
                raise InputError(f"the {self.rule!r} rule needs its period range: expected T_lo, T_hi [s] with "
                                 f"0 < t_lo < t_hi, found {found}", key="period_range")
        if not 0.0 < self.fraction <= 2.0:
            raise InputError(f"expected 0 < fraction <= 2, found {self.fraction:g}", key="fraction")

    def periods_needed(self) -> list[float]:
        """Periods the record spectra must include for this rule (besides a range grid)."""
        if self.rule == "sa":
            return [float(self.period)]
        if self.rule == "pga":
            return [0.0]
        return []


@dataclass(frozen=True)
class Scaled:
    """The outcome: one factor per record (same order), and the warnings of clipping."""

    names: tuple[str, ...]
    factors: tuple[float, ...]
    warnings: tuple[str, ...] = field(default=())

    def factor_of(self, name: str) -> float:
        """The factor of the record ``name``."""
        return self.factors[self.names.index(name)]


def _in_range(spectrum: Spectrum, rule: ScalingRule) -> np.ndarray:
    mask = (spectrum.periods >= rule.t_lo * (1 - 1e-12)) & (spectrum.periods <= rule.t_hi * (1 + 1e-12))
    if mask.sum() < 2:
        raise InputError(f"expected at least two spectrum periods in [{rule.t_lo:g}, {rule.t_hi:g}] s, "
                         f"found {int(mask.sum())}", key="period_range")
    return mask


def _row(spectrum: Spectrum, damping: float) -> np.ndarray:
    i = int(np.argmin(np.abs(spectrum.damping - damping)))
    if abs(spectrum.damping[i] - damping) > 1e-12:
        raise InputError(f"spectrum {spectrum.name!r} has no damping ratio {damping:g}", key="damping")
    return spectrum.sa[i]


def lsq_factor(spectrum: Spectrum, target: Target, rule: ScalingRule) -> float:
    """``exp(mean(ln Sa_target - ln Sa))`` over the spectrum's periods in the range."""
    mask = _in_range(spectrum, rule)
    sa = _row(spectrum, rule.damping)[mask]
    if np.any(sa <= 0.0):
        raise InputError(f"record {spectrum.name!r} has Sa = 0 in the period range", key="record")
    return float(np.exp(np.mean(np.log(target.sa(spectrum.periods[mask])) - np.log(sa))))


def _raw_factors(spectra: Sequence[Spectrum], target: Target | None, rule: ScalingRule) -> list[float]:
    if rule.rule == "none":
        return [1.0] * len(spectra)
    if rule.rule == "pga" and rule.pga is not None:
        goal = float(rule.pga)
        return [goal / s.at(0.0, rule.damping) for s in spectra]
    if target is None:
        raise InputError(f"the {rule.rule!r} rule needs a target spectrum", key="target")
    if rule.rule == "pga":
        goal = float(target.sa([0.0])[0])
        return [goal / s.at(0.0, rule.damping) for s in spectra]
    if rule.rule == "sa":
        goal = float(target.sa([rule.period])[0])
        return [goal / s.at(float(rule.period), rule.damping) for s in spectra]
    factors = [lsq_factor(s, target, rule) for s in spectra]
    if rule.rule == "lsq":
        return factors
    # suite: one common factor on top of the shape fits
    return [f * rule.fraction / suite_mean_ratio(spectra, factors, target, rule) for f in factors]


def scale_factors(spectra: Sequence[Spectrum], target: Target | None, rule: ScalingRule) -> Scaled:
    """One scale factor per record spectrum by ``rule``, checked against its bounds.

    Raises
    ------
    InputError
        A factor outside ``rule.bounds`` (without ``clip``), naming the record; a rule
        without what it needs (target, period, range); spectra lacking the damping ratio.
    """
    if not spectra:
        raise InputError("expected at least one record to scale", key="records")
    factors = _raw_factors(spectra, target, rule)
    lo, hi = rule.bounds
    out, warnings = [], []
    for spectrum, f in zip(spectra, factors):
        if not (math.isfinite(f) and f > 0.0):
            raise InputError(f"record {spectrum.name!r}: scale factor {f!r} is not a positive number", key="records")
        if lo <= f <= hi:
            out.append(f)
            continue
        message = f"record {spectrum.name!r}: scale factor {f:.4g} outside the bounds [{lo:g}, {hi:g}]"
        if not rule.clip:
            raise InputError(message + " (choose another record, widen the bounds, or clip)", key="bounds")
        clipped = min(max(f, lo), hi)
        warnings.append(f"{message}; clipped to {clipped:g}")
        out.append(clipped)
    return Scaled(tuple(s.name for s in spectra), tuple(out), tuple(warnings))


def suite_mean_ratio(spectra: Sequence[Spectrum], factors: Sequence[float], target: Target,
                     rule: ScalingRule) -> float:
    """The smallest ratio ``mean scaled Sa / target Sa`` over the rule's period range.

    The ``suite`` rule multiplies the shape-fitted factors by ``fraction`` over this ratio,
    so that the ratio becomes exactly ``fraction``.
    """
    mask = _in_range(spectra[0], rule)
    mean = np.mean([_row(s, rule.damping)[mask] * f for s, f in zip(spectra, factors)], axis=0)
    return float(np.min(mean / target.sa(spectra[0].periods[mask])))
