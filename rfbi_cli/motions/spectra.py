"""Pseudo-acceleration response spectra, exact for piecewise-linear input (Nigam-Jennings).

A linear oscillator of period ``T`` and damping ratio ``zeta`` under a base acceleration
``a(t)``, relative displacement ``u``:

    u'' + 2 zeta omega u' + omega^2 u = -a(t),      omega = 2 pi / T,  u(0) = u'(0) = 0.

On an interval where ``a`` is linear (``a0 + k s``, ``0 <= s <= h``) the solution is known in
closed form (:func:`_closed`): a particular part ``-a0/omega^2 + 2 zeta k/omega^3 - k s/omega^2``
plus a damped free vibration fitted to the state at ``s = 0``. Evaluated at ``s = h`` it is
linear in ``(u0, v0, a0, a1)``: the coefficients of that map (Nigam and Jennings, 1969) are
computed from the closed form once per distinct step and oscillator, and the recurrence runs
over the samples in a loop compiled with numba, one oscillator (period, damping) at a time
(docs/dependencies.md says why this is not a library call).

The peak ``max |u|`` is exact too, not only at the samples: each interval is cut into
sub-steps no longer than ``T / 8`` (at most :data:`MAX_SUBSTEPS`; the input is linear there
so the sub-steps are exact), and inside a sub-step where the velocity changes sign the zero
of the velocity is found by bisection on the closed form. After the record the input ramps to
zero over one last sample interval (as :func:`~rfbi_cli.motions.record.combine` does), and
the oscillator's free vibration is followed to its first extremum, which is the largest of
the decaying tail. ``Sa = omega^2 max |u|`` (in g); ``T = 0`` gives the PGA.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import InputError
from ..units import G
from .record import FloatArray, GroundMotion

#: The damping ratio spectra are computed at when none is given.
DEFAULT_DAMPING = 0.05

#: Largest number of sub-steps an input interval is cut into for a short period.
MAX_SUBSTEPS = 16

#: Sub-steps per oscillator period (a sub-step is at most ``T / SUBSTEPS_PER_PERIOD``).
SUBSTEPS_PER_PERIOD = 8


def default_periods(n: int = 100, lo: float = 0.01, hi: float = 10.0) -> FloatArray:
    """``n`` periods log-spaced from ``lo`` to ``hi`` s (the PEER database's range).

    Examples
    --------
    >>> p = default_periods(4, 0.1, 10.0)
    >>> [round(x, 6) for x in p.tolist()]
    [0.1, 0.464159, 2.154435, 10.0]
    """
    return np.geomspace(lo, hi, n)


def period_grid(spec: str | Sequence[float]) -> FloatArray:
    """Periods from a list, or from ``'LO:HI:N'`` (N log-spaced from LO to HI s).

    :class:`ValueError` names what is wrong (a config validator passes it on).

    Examples
    --------
    >>> period_grid("0.1:10:3").round(6).tolist(), period_grid([0.0, 0.5]).tolist()
    ([0.1, 1.0, 10.0], [0.0, 0.5])
    """
    if isinstance(spec, str):
        parts = spec.split(":")
        try:
            lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
            if len(parts) != 3:
                raise ValueError
        except (ValueError, IndexError):
            raise ValueError("LO:HI:N (N log-spaced periods from LO to HI s)") from None
        if not (0.0 < lo < hi <= 100.0 and 2 <= n <= 10000):
            raise ValueError("LO:HI:N with 0 < LO < HI <= 100 s and 2 <= N <= 10000")
        return np.geomspace(lo, hi, n)
    values = np.asarray(list(spec), dtype=np.float64)
    if values.size == 0 or not np.all(np.isfinite(values)) or np.any(values < 0.0) or np.any(values > 100.0):
        raise ValueError("a non-empty list of periods from 0 to 100 s")
    return values


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A pseudo-acceleration response spectrum of one motion.

    Attributes
    ----------
    name
        The motion's name.
    periods
        Periods in s, shape ``(n_periods,)``.
    damping
        Damping ratios, shape ``(n_damping,)``.
    sa
        Pseudo-acceleration ``omega^2 max |u|`` in g, shape ``(n_damping, n_periods)``.
    """

    name: str
    periods: FloatArray
    damping: FloatArray
    sa: FloatArray

    def at(self, period: float, damping: float = DEFAULT_DAMPING) -> float:
        """Sa in g at one of the spectrum's periods and damping ratios (nearest, within 1e-9)."""
        i = _index_of(self.damping, damping, "damping")
        j = _index_of(self.periods, period, "period")
        return float(self.sa[i, j])

    def scaled(self, factor: float) -> Spectrum:
        """The spectrum of the motion scaled by ``factor`` (the spectrum is linear in the input)."""
        return Spectrum(self.name, self.periods, self.damping, self.sa * abs(factor))


def _index_of(values: FloatArray, value: float, what: str) -> int:
    i = int(np.argmin(np.abs(values - value)))
    if abs(values[i] - value) > 1e-9 * max(1.0, abs(value)):
        raise InputError(f"expected a {what} of the spectrum ({', '.join(f'{v:g}' for v in values)}), found {value:g}")
    return i


@njit(cache=True, nogil=True)
def _closed(u0, v0, a0, k, s, w, z, wd):  # pragma: no cover - compiled
    """Displacement and velocity at ``s`` of the oscillator ``(w, z)`` from ``(u0, v0)`` under
    the base acceleration ``a0 + k s`` (``wd = w sqrt(1 - z^2)``)."""
    w2 = w * w
    up0 = -a0 / w2 + 2.0 * z * k / (w2 * w)
    c1 = u0 - up0
    c2 = (v0 + k / w2 + z * w * c1) / wd
    e = math.exp(-z * w * s)
    c = math.cos(wd * s)
    sn = math.sin(wd * s)
    u = e * (c1 * c + c2 * sn) + up0 - k * s / w2
    v = e * ((wd * c2 - z * w * c1) * c - (wd * c1 + z * w * c2) * sn) - k / w2
    return u, v


@njit(cache=True, nogil=True)
def _peaks_kernel(time, acc, omega, zeta, nsub, out):  # pragma: no cover - compiled
    """``max |u|`` per oscillator: the recurrence over (sub-)steps, the peaks inside a
    sub-step where the velocity changes sign, and the first extremum of the free tail."""
    coef = np.empty(8)
    for j in range(omega.size):
        w = omega[j]
        z = zeta[j]
        wd = w * math.sqrt(1.0 - z * z)
        n = nsub[j]
        u = 0.0
        v = 0.0
        peak = 0.0
        last_hs = -1.0
        for i in range(time.size - 1):
            h = time[i + 1] - time[i]
            if h <= 0.0:  # a jump of the input at one instant: the state is unchanged across it
                continue
            hs = h / n
            a_start = acc[i]
            k = (acc[i + 1] - a_start) / h
            if hs != last_hs:  # the Nigam-Jennings coefficients of this step length
                for q in range(4):
                    uu, vv = _closed(1.0 if q == 0 else 0.0, 1.0 if q == 1 else 0.0,
                                     1.0 if q == 2 else 0.0,
                                     ((1.0 if q == 3 else 0.0) - (1.0 if q == 2 else 0.0)) / hs,
                                     hs, w, z, wd)
                    coef[q] = uu
                    coef[4 + q] = vv
                last_hs = hs
            for m in range(n):
                a0 = a_start + k * hs * m
                a1 = a_start + k * hs * (m + 1) if m + 1 < n else acc[i + 1]
                un = coef[0] * u + coef[1] * v + coef[2] * a0 + coef[3] * a1
                vn = coef[4] * u + coef[5] * v + coef[6] * a0 + coef[7] * a1
                if abs(un) > peak:
                    peak = abs(un)
                if v * vn < 0.0 and max(abs(u), abs(un)) >= 0.8 * peak:
                    lo = 0.0
                    hi = hs
                    for _ in range(52):
                        mid = 0.5 * (lo + hi)
                        um, vm = _closed(u, v, a0, k, mid, w, z, wd)
                        if (vm > 0.0) == (v > 0.0):
                            lo = mid
                        else:
                            hi = mid
                    um, vm = _closed(u, v, a0, k, 0.5 * (lo + hi), w, z, wd)
                    if abs(um) > peak:
                        peak = abs(um)
                u = un
                v = vn
        # free vibration after the record, v(s) = e^(-z w s) (P cos wd s + Q sin wd s): its
        # first zero, tan(wd s) = -P / Q, is the first and largest extremum of the decaying tail
        c2 = (v + z * w * u) / wd
        p = v
        q = -(wd * u + z * w * c2)
        s = (math.atan2(-p, q) % math.pi) / wd
        ut, vt = _closed(u, v, 0.0, 0.0, s, w, z, wd)
        out[j] = max(peak, abs(ut))


def oscillator_peaks(
    time: FloatArray, acc: FloatArray, periods: FloatArray, damping: FloatArray
) -> FloatArray:
    """``max |u|`` (m) of oscillators of ``periods`` x ``damping`` under ``acc`` (m/s^2).

    ``time`` and ``acc`` are the breakpoints of a piecewise-linear input (non-decreasing
    times; two samples at one time are a jump of the input there); shape of the result
    ``(n_damping, n_periods)``. A period of 0 gives ``max |acc| / omega^2 -> 0`` (use
    :func:`response_spectrum` for Sa, which takes the limit).
    """
    periods = np.asarray(periods, dtype=np.float64)
    damping = np.asarray(damping, dtype=np.float64)
    time = np.asarray(time, dtype=np.float64)
    acc = np.asarray(acc, dtype=np.float64)
    # the input ramps to zero over one last interval after the record
    steps = np.diff(time)
    time = np.append(time, time[-1] + (steps[steps > 0][-1] if np.any(steps > 0) else 1.0))
    acc = np.append(acc, 0.0)
    zz, tt = np.meshgrid(damping, periods, indexing="ij")
    positive = tt > 0.0
    h_max = float(np.max(np.diff(time)))
    nsub = np.ones(tt.shape, dtype=np.int64)
    nsub[positive] = np.clip(np.ceil(SUBSTEPS_PER_PERIOD * h_max / tt[positive] - 1e-9), 1, MAX_SUBSTEPS)
    out = np.zeros(tt.shape)
    if positive.any():
        peaks = np.empty(int(positive.sum()))
        _peaks_kernel(time, acc, 2.0 * np.pi / tt[positive], zz[positive].astype(np.float64),
                      nsub[positive], peaks)
        out[positive] = peaks
    return out


def _check_damping(damping: Sequence[float] | float) -> FloatArray:
    values = np.atleast_1d(np.asarray(damping, dtype=np.float64))
    if values.size == 0 or not np.all(np.isfinite(values)) or np.any(values < 0.0) or np.any(values >= 1.0):
        raise InputError(f"expected damping ratios 0 <= zeta < 1, found {values.tolist()}", key="damping")
    return values


def _check_periods(periods: Sequence[float] | FloatArray) -> FloatArray:
    values = np.atleast_1d(np.asarray(periods, dtype=np.float64))
    if values.size == 0 or not np.all(np.isfinite(values)) or np.any(values < 0.0):
        raise InputError(f"expected periods >= 0 s, found {values.tolist()}", key="periods")
    return values


def spectrum_of(
    time: FloatArray,
    acc: FloatArray,
    periods: Sequence[float] | FloatArray | None = None,
    damping: Sequence[float] | float = DEFAULT_DAMPING,
    name: str = "",
) -> Spectrum:
    """The Sa spectrum (g) of a piecewise-linear input given as breakpoints (acc in m/s^2)."""
    periods = default_periods() if periods is None else _check_periods(periods)
    damping = _check_damping(damping)
    peaks = oscillator_peaks(time, acc, periods, damping)
    omega2 = np.where(periods > 0.0, (2.0 * np.pi / np.where(periods > 0.0, periods, 1.0)) ** 2, 0.0)
    sa = peaks * omega2[None, :] / G
    pga = float(np.max(np.abs(acc))) / G
    sa[:, periods == 0.0] = pga
    return Spectrum(name, periods, damping, sa)


def response_spectrum(
    motion: GroundMotion,
    periods: Sequence[float] | FloatArray | None = None,
    damping: Sequence[float] | float = DEFAULT_DAMPING,
) -> Spectrum:
    """The pseudo-acceleration response spectrum of ``motion`` in g.

    Parameters
    ----------
    motion
        The record (m/s^2, piecewise linear).
    periods
        Periods in s (>= 0; 0 gives the PGA). Default :func:`default_periods`.
    damping
        One damping ratio or a list (each ``0 <= zeta < 1``); default 0.05.

    Examples
    --------
    >>> from rfbi_cli.motions import harmonic
    >>> s = response_spectrum(harmonic(0.1, 1.0, 2.0, units="g"), [0.0, 1.0])
    >>> round(s.at(0.0), 6)
    0.1
    """
    return spectrum_of(motion.time, motion.acc, periods, damping, motion.name)


@dataclass(frozen=True, eq=False)
class SuiteStatistics:
    """Mean, median and 16th/84th percentiles of several spectra on one period grid (g).

    ``mean`` is the arithmetic mean (the codes' average spectrum); ``median``, ``p16`` and
    ``p84`` assume a lognormal distribution over the records: ``exp(mean ln Sa -/+ std ln Sa)``
    for the percentiles, ``exp(mean ln Sa)`` for the median. Each array has shape
    ``(n_damping, n_periods)``.
    """

    periods: FloatArray
    damping: FloatArray
    mean: FloatArray
    median: FloatArray
    p16: FloatArray
    p84: FloatArray


def suite_statistics(spectra: Sequence[Spectrum]) -> SuiteStatistics:
    """Statistics of spectra computed on the same periods and damping ratios."""
    if not spectra:
        raise InputError("expected at least one spectrum")
    first = spectra[0]
    for s in spectra[1:]:
        if not (np.array_equal(s.periods, first.periods) and np.array_equal(s.damping, first.damping)):
            raise InputError(f"spectrum {s.name!r} is on other periods or damping ratios than {first.name!r}")
    stack = np.stack([s.sa for s in spectra])
    with np.errstate(divide="ignore"):
        logs = np.log(stack)
    mu = logs.mean(axis=0)
    beta = logs.std(axis=0, ddof=1) if len(spectra) > 1 else np.zeros_like(mu)
    return SuiteStatistics(first.periods, first.damping, stack.mean(axis=0), np.exp(mu),
                           np.exp(mu - beta), np.exp(mu + beta))
