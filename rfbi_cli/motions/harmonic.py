"""Harmonic (sine) ground motion, sampled finely enough to be read as piecewise linear."""

from __future__ import annotations

import hashlib
import math

import numpy as np

from rfbi_cli.errors import InputError
from rfbi_cli.motions.record import GroundMotion, canonical_units, check_finite, unit_factor

SOURCE = "harmonic"

#: Samples per period by default; the chord of a sine over 2*pi/200 deviates from it by at
#: most (2*pi/200)**2 / 8 = 1.2e-4 of the amplitude.
SAMPLES_PER_PERIOD = 200

#: Largest default time step, in s.
MAX_DEFAULT_DT = 1e-3

#: Refuse to generate more samples than this (memory guard).
MAX_SAMPLES = 20_000_000


def default_dt(frequency: float) -> float:
    """Default time step for a sine of ``frequency`` Hz: ``min(period / 200, 1e-3)``.

    Examples
    --------
    >>> default_dt(2.0)
    0.001
    >>> default_dt(10.0)
    0.0005
    """
    return min(1.0 / (SAMPLES_PER_PERIOD * frequency), MAX_DEFAULT_DT)


def _positive(value: float, key: str, what: str) -> float:
    number = check_finite(value, source=SOURCE, key=key, what=what)
    if number <= 0.0:
        raise InputError(f"expected {what}, found {value!r}", source=SOURCE, key=key)
    return number


def harmonic(
    amplitude: float,
    frequency: float,
    duration: float,
    *,
    dt: float | None = None,
    phase: float = 0.0,
    units: str = "m/s2",
) -> GroundMotion:
    """Ground acceleration ``a(t) = amplitude * sin(2 pi frequency t + phase)`` on ``[0, duration]``.

    Parameters
    ----------
    amplitude
        Peak acceleration in ``units`` (finite; zero or negative allowed).
    frequency
        Frequency in Hz (> 0).
    duration
        Length in s (> 0). The last sample is exactly at ``duration``.
    dt
        Time step in s (> 0). Default :func:`default_dt`, so that the piecewise-linear
        input is within about 1.2e-4 of the amplitude of the sine. The step actually used is
        ``duration / ceil(duration / dt)`` (never larger than ``dt``).
    phase
        Phase in rad (finite).
    units
        ``"m/s2"`` (default) or ``"g"`` (also ``"cm/s2"``) for ``amplitude``.

    Returns
    -------
    GroundMotion
        ``source`` is ``"harmonic"``; ``checksum`` is the SHA-256 of the generating parameters.

    Raises
    ------
    InputError
        With source ``"harmonic"``: amplitude or phase not finite, frequency, duration or dt
        not > 0, unknown units, or more than 2e7 samples.

    Examples
    --------
    >>> m = harmonic(2.0, 1.0, 1.0, dt=0.25)
    >>> m.time.tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    >>> [round(a, 12) for a in m.acc.tolist()]
    [0.0, 2.0, 0.0, -2.0, -0.0]
    """
    amplitude = check_finite(amplitude, source=SOURCE, key="amplitude")
    frequency = _positive(frequency, "frequency", "a frequency > 0 Hz")
    duration = _positive(duration, "duration", "a duration > 0 s")
    phase = check_finite(phase, source=SOURCE, key="phase")
    step = default_dt(frequency) if dt is None else _positive(dt, "dt", "a time step > 0 s")
    units = canonical_units(units, source=SOURCE)
    intervals = max(1, math.ceil(duration / step - 1e-9))
    if intervals > MAX_SAMPLES:
        raise InputError(
            f"expected at most {MAX_SAMPLES} samples, found {intervals + 1} "
            f"({duration:g} s at dt = {step:g} s); shorten the duration or lower the frequency",
            source=SOURCE,
            key="duration",
        )
    time = np.linspace(0.0, duration, intervals + 1)
    acc = (amplitude * unit_factor(units)) * np.sin(2.0 * math.pi * frequency * time + phase)
    params = f"harmonic:A={amplitude!r};f={frequency!r};T={duration!r};dt={step!r};phase={phase!r};units={units}"
    name = f"harmonic {amplitude:g} {units} {frequency:g} Hz"
    return GroundMotion(name, time, acc, SOURCE, hashlib.sha256(params.encode()).hexdigest())
