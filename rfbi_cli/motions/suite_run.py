"""A suite as a study runs it: every record with its scale factor, its vertical's factor
and the PGA of its scaled, windowed horizontal input.

The factors come from :func:`.suite_spectra.suite_spectra` (each record's whole horizontal
component, the same factors ``rfbi spectra`` prints for the same rule and periods); the
window (``start``, ``duration``, ``taper``) is the one the runs apply, so that ``pga_g`` is
the peak of the input a run sees.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..units import G
from .scaling import ScalingRule
from .suite import Suite, SuiteRecord
from .suite_spectra import suite_spectra
from .targets import Target

#: The periods a suite's factors are computed on unless a study says otherwise: those of
#: ``rfbi spectra`` (100 log-spaced from 0.01 to 10 s).
DEFAULT_PERIODS = "0.01:10:100"


@dataclass(frozen=True)
class ScaledRecord:
    """One record of a suite, scaled.

    Attributes
    ----------
    record
        The suite record (its files, event, remark).
    factor
        The horizontal's scale factor.
    vertical_factor
        The vertical's (the horizontal's unless the study fixes it), or None without a vertical.
    pga_g
        Peak |acceleration| of the scaled horizontal over the run's window [g].
    """

    record: SuiteRecord
    factor: float
    vertical_factor: float | None
    pga_g: float


def parse_periods(text: str | Sequence[float]) -> list[float]:
    """``LO:HI[:N]`` (N log-spaced periods, 100 by default) or a list ``A,B,C`` [s].

    Examples
    --------
    >>> [round(t, 3) for t in parse_periods("0.1:10:3")]
    [0.1, 1.0, 10.0]
    >>> parse_periods("0.2, 1")
    [0.2, 1.0]
    """
    from ..errors import InputError

    if not isinstance(text, str):
        values = [float(t) for t in text]
    elif ":" in text:
        parts = text.split(":")
        try:
            lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2]) if len(parts) > 2 else 100
        except (ValueError, IndexError):
            raise InputError(f"expected LO:HI[:N], got {text!r}", key="periods") from None
        if not (0 < lo < hi) or n < 2:
            raise InputError(f"expected 0 < LO < HI and N >= 2, got {text!r}", key="periods")
        return np.geomspace(lo, hi, n).tolist()
    else:
        try:
            values = [float(p) for p in text.split(",") if p.strip()]
        except ValueError:
            raise InputError(f"expected numbers separated by commas, got {text!r}", key="periods") from None
    if not values or any(not t >= 0 for t in values):
        raise InputError(f"expected periods >= 0 s, got {text!r}", key="periods")
    return values


def scale_suite(suite: Suite, target: Target | None, rule: ScalingRule, *, periods: Sequence[float],
                vertical: bool = True, vertical_factor: float | None = None, start: float = 0.0,
                duration: float | None = None, taper: float = 0.0) -> tuple[list[ScaledRecord], tuple[str, ...]]:
    """Every record of ``suite`` with its factor by ``rule`` against ``target``.

    Returns the scaled records (in the suite's order) and the warnings of clipped factors.
    ``vertical=False`` runs no vertical; ``vertical_factor`` fixes the verticals' factor
    (None: each with its horizontal's).

    Raises
    ------
    InputError
        As :func:`.scaling.scale_factors` (a factor outside the bounds names its record).
    """
    result = suite_spectra(suite, periods, [rule.damping], target, rule)
    out = []
    for record, f in zip(suite.records, result.scaled.factors):
        hor = _horizontal(record, f, start, duration, taper)
        fv = None
        if vertical and record.vertical is not None:
            fv = f if vertical_factor is None else float(vertical_factor)
        out.append(ScaledRecord(record, float(f), fv, float(np.max(np.abs(hor.acc))) / G))
    return out, result.scaled.warnings


def _horizontal(record: SuiteRecord, factor: float, start: float, duration: float | None, taper: float):  # noqa: ANN202
    import warnings

    from .library import load_record
    from .record import MotionWarning

    from ..errors import InputError

    with warnings.catch_warnings():  # the run itself warns about its window, once
        warnings.simplefilter("ignore", MotionWarning)
        try:
            return load_record(record.horizontal, scale=factor, start=start, duration=duration, taper=taper)
        except InputError as err:
            hint = ("; the window (excitation.start, excitation.duration) must fit every record of the suite "
                    "(duration: null runs each record whole)") if err.key == "duration" else ""
            raise InputError(f"record {record.name!r}: {err.message}{hint}", key=err.key) from None
