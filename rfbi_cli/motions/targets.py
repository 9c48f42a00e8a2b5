"""Target spectra: the ASCE 7 design spectrum, the Eurocode 8 elastic spectrum, a user CSV.

Every target is a :class:`Target`: a name and a function of the period (s) returning the
pseudo-acceleration in g. :func:`parse_target` reads the one-string form the command line
takes (``asce7:sds=1.0,sd1=0.6,tl=8``, ``ec8:ag=0.3,ground=B,type=1``, or a CSV path).

ASCE 7-22 two-period design response spectrum (section 11.4.5.2, as in ASCE 7-16 section
11.4.6), with ``T0 = 0.2 S_D1 / S_DS`` and ``Ts = S_D1 / S_DS``::

    T < T0:        Sa = S_DS (0.4 + 0.6 T / T0)
    T0 <= T <= Ts: Sa = S_DS
    Ts < T <= TL:  Sa = S_D1 / T
    T > TL:        Sa = S_D1 TL / T^2

The MCE_R spectrum is 1.5 times the design spectrum (``mce=true``).

Eurocode 8 (EN 1998-1:2004 section 3.2.2.2) horizontal elastic spectrum, ``a_g = gamma_I a_gR``
and ``eta = sqrt(10 / (5 + xi)) >= 0.55`` (``xi`` the damping in percent)::

    0 <= T <= TB:  Se = a_g S (1 + T / TB (2.5 eta - 1))
    TB <= T <= TC: Se = 2.5 a_g S eta
    TC <= T <= TD: Se = 2.5 a_g S eta TC / T
    TD <= T:       Se = 2.5 a_g S eta TC TD / T^2    (the code stops at 4 s; kept beyond)

with ``S, TB, TC, TD`` from Table 3.2 (Type 1) or 3.3 (Type 2), the recommended values.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from .record import FloatArray
from .record_file import read_record_file

#: EN 1998-1 Tables 3.2 (Type 1) and 3.3 (Type 2): ground type -> (S, TB, TC, TD).
EC8_GROUND: dict[int, dict[str, tuple[float, float, float, float]]] = {
    1: {
        "A": (1.0, 0.15, 0.4, 2.0),
        "B": (1.2, 0.15, 0.5, 2.0),
        "C": (1.15, 0.20, 0.6, 2.0),
        "D": (1.35, 0.20, 0.8, 2.0),
        "E": (1.4, 0.15, 0.5, 2.0),
    },
    2: {
        "A": (1.0, 0.05, 0.25, 1.2),
        "B": (1.35, 0.05, 0.25, 1.2),
        "C": (1.5, 0.10, 0.25, 1.2),
        "D": (1.8, 0.10, 0.30, 1.2),
        "E": (1.6, 0.05, 0.25, 1.2),
    },
}


@dataclass(frozen=True)
class Target:
    """A target spectrum: ``sa(periods)`` in g; ``t_range`` where it is defined (s)."""

    name: str
    function: Callable[[FloatArray], FloatArray]
    t_range: tuple[float, float] = (0.0, math.inf)

    def sa(self, periods: npt.ArrayLike) -> FloatArray:
        """Sa in g at ``periods`` (s); ``InputError`` outside :attr:`t_range`."""
        t = np.atleast_1d(np.asarray(periods, dtype=np.float64))
        lo, hi = self.t_range
        if np.any(t < lo * (1 - 1e-12)) or np.any(t > hi * (1 + 1e-12)):
            raise InputError(f"target {self.name!r} is defined for {lo:g} <= T <= {hi:g} s, "
                             f"asked at {t.min():g} to {t.max():g} s")
        return self.function(t)


def _positive(value: float, key: str) -> float:
    if not (math.isfinite(value) and value > 0.0):
        raise InputError(f"expected {key} > 0, found {value:g}", key=key)
    return float(value)


def asce7(sds: float, sd1: float, tl: float, *, mce: bool = False) -> Target:
    """The ASCE 7-22 two-period design spectrum (``mce=True``: the MCE_R, 1.5 times it).

    Examples
    --------
    >>> t = asce7(1.0, 0.6, 8.0)
    >>> [round(float(x), 6) for x in t.sa([0.0, 0.12, 0.6, 1.2, 16.0])]
    [0.4, 1.0, 1.0, 0.5, 0.01875]
    """
    sds, sd1, tl = _positive(sds, "sds"), _positive(sd1, "sd1"), _positive(tl, "tl")
    ts = sd1 / sds
    t0 = 0.2 * ts
    factor = 1.5 if mce else 1.0

    def sa(t: FloatArray) -> FloatArray:
        safe = np.where(t > 0.0, t, 1.0)
        out = np.where(t < t0, sds * (0.4 + 0.6 * t / t0),
                       np.where(t <= ts, sds, np.where(t <= tl, sd1 / safe, sd1 * tl / safe**2)))
        return factor * out

    kind = "MCE_R" if mce else "design"
    return Target(f"ASCE 7-22 {kind} (S_DS={sds:g} g, S_D1={sd1:g} g, T_L={tl:g} s)", sa)


def ec8_eta(damping_percent: float) -> float:
    """The damping correction ``eta = sqrt(10 / (5 + xi)) >= 0.55`` of EN 1998-1 (3.6).

    Examples
    --------
    >>> ec8_eta(5.0), round(ec8_eta(10.0), 6), ec8_eta(40.0)
    (1.0, 0.816497, 0.55)
    """
    if not (math.isfinite(damping_percent) and damping_percent >= 0.0):
        raise InputError(f"expected damping >= 0 %, found {damping_percent:g}", key="damping")
    return max(math.sqrt(10.0 / (5.0 + damping_percent)), 0.55)


def ec8(ag: float, ground: str = "B", spectrum_type: int = 1, *, importance: float = 1.0,
        damping_percent: float = 5.0) -> Target:
    """The Eurocode 8 horizontal elastic spectrum; ``ag`` is the reference a_gR in g.

    Examples
    --------
    >>> t = ec8(0.3, "B", 1)
    >>> [round(float(x), 6) for x in t.sa([0.0, 0.15, 0.5, 1.0, 4.0])]
    [0.36, 0.9, 0.9, 0.45, 0.05625]
    """
    ag = _positive(ag, "ag")
    importance = _positive(importance, "importance")
    ground = str(ground).strip().upper()
    if spectrum_type not in EC8_GROUND:
        raise InputError(f"expected type 1 or 2, found {spectrum_type!r}", key="type")
    if ground not in EC8_GROUND[spectrum_type]:
        raise InputError(f"expected ground type A, B, C, D or E, found {ground!r}", key="ground")
    s, tb, tc, td = EC8_GROUND[spectrum_type][ground]
    eta = ec8_eta(damping_percent)
    a = ag * importance

    def sa(t: FloatArray) -> FloatArray:
        safe = np.where(t > 0.0, t, 1.0)
        return np.where(
            t <= tb, a * s * (1.0 + t / tb * (2.5 * eta - 1.0)),
            np.where(t <= tc, 2.5 * a * s * eta,
                     np.where(t <= td, 2.5 * a * s * eta * tc / safe, 2.5 * a * s * eta * tc * td / safe**2)))

    return Target(f"EC8 Type {spectrum_type} ground {ground} (a_g={a:g} g, eta={eta:.3g})", sa)


def from_csv(path: str | Path) -> Target:
    """A target from a CSV of ``T [s], Sa [g]`` rows (a header line allowed), interpolated
    linearly in log-log between its points and defined only over its period range (a period
    of 0 is kept as the ``T = 0`` value, interpolated linearly up to the first positive one).
    """
    file = read_record_file(path)
    rows: list[tuple[float, float]] = []
    for number, line in enumerate(file.text("utf-8-sig").splitlines(), start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        parts = [p.strip() for p in text.replace(";", ",").split(",")] if "," in text or ";" in text else text.split()
        try:
            t, sa = float(parts[0]), float(parts[1])
        except (ValueError, IndexError):
            if not rows and number == 1:
                continue  # a header
            raise InputError(f"expected two numbers 'T, Sa', found {text!r}", source=file.source, line=number) from None
        if not (math.isfinite(t) and math.isfinite(sa) and t >= 0.0 and sa > 0.0):
            raise InputError(f"expected T >= 0 s and Sa > 0 g, found {text!r}", source=file.source, line=number)
        if rows and t <= rows[-1][0]:
            raise InputError(f"expected increasing periods, found {t:g} after {rows[-1][0]:g}",
                             source=file.source, line=number)
        rows.append((t, sa))
    if len(rows) < 2:
        raise InputError("expected at least two (T, Sa) rows", source=file.source)
    tt = np.array([r[0] for r in rows])
    ss = np.array([r[1] for r in rows])
    return Target(f"CSV {file.path.name}", loglog(tt, ss), (float(tt[0]), float(tt[-1])))


def loglog(tt: FloatArray, ss: FloatArray) -> Callable[[FloatArray], FloatArray]:
    """Sa(T) through the points ``(tt, ss)`` (increasing periods, Sa > 0): linear in log-log
    between positive periods, linear from a ``T = 0`` point to the first positive one."""
    pos = tt > 0.0

    def sa(t: FloatArray) -> FloatArray:
        out = np.empty_like(t)
        logs = t >= tt[pos][0]
        out[logs] = np.exp(np.interp(np.log(t[logs]), np.log(tt[pos]), np.log(ss[pos])))
        out[~logs] = np.interp(t[~logs], tt, ss)
        return out

    return sa


def _spec_fields(text: str, source: str) -> dict[str, str]:
    fields: dict[str, str] = {}
    for item in filter(None, (p.strip() for p in text.split(","))):
        key, sep, value = item.partition("=")
        if not sep:
            raise InputError(f"expected KEY=VALUE, found {item!r}", source=source)
        fields[key.strip().lower()] = value.strip()
    return fields


def _number(fields: dict[str, str], key: str, source: str, default: float | None = None) -> float:
    if key not in fields:
        if default is None:
            raise InputError(f"expected {key}=<number>", source=source)
        return default
    try:
        return float(fields.pop(key))
    except ValueError:
        raise InputError(f"expected a number for {key}", source=source) from None


def parse_target(spec: str) -> Target:
    """A target from its one-string form.

    ``asce7:sds=<g>,sd1=<g>,tl=<s>[,mce=true]``;
    ``ec8:ag=<g>[,ground=A..E][,type=1|2][,importance=<gamma_I>][,damping=<%>]``;
    ``gmm:m=<M>,r=<km>,vs30=<m/s>[,model=..][,mechanism=..][,epsilon=..]`` (a scenario
    spectrum, :mod:`.scenario`; needs the optional ``pygmm``);
    or the path of a CSV of ``T, Sa`` (see :func:`from_csv`).

    Examples
    --------
    >>> parse_target("asce7:sds=1.0,sd1=0.6,tl=8,mce=true").sa([0.3]).tolist()
    [1.5]
    """
    source = "target"
    kind, sep, rest = spec.partition(":")
    kind = kind.strip().lower()
    if sep and kind == "gmm":
        from .scenario import scenario_spectrum

        fields = _spec_fields(rest, source)
        model, mechanism = fields.pop("model", "bssa14").lower(), fields.pop("mechanism", "SS")
        args = [_number(fields, k, source) for k in ("m", "r", "vs30")] + [model, mechanism,
                                                                           _number(fields, "epsilon", source, 0.0)]
        if fields:
            raise InputError(f"unknown field(s) {', '.join(sorted(fields))} for gmm", source=source)
        name, tt, ss = scenario_spectrum(*args)
        return Target(name, loglog(tt, ss), (0.0, float(tt[-1])))
    if sep and kind in ("asce7", "ec8"):
        fields = _spec_fields(rest, source)
        if kind == "asce7":
            mce = fields.pop("mce", "false").lower() in ("1", "true", "yes")
            target = asce7(_number(fields, "sds", source), _number(fields, "sd1", source),
                           _number(fields, "tl", source), mce=mce)
        else:
            ground = fields.pop("ground", "B")
            kind_n = _number(fields, "type", source, 1.0)
            target = ec8(_number(fields, "ag", source), ground, int(kind_n),
                         importance=_number(fields, "importance", source, 1.0),
                         damping_percent=_number(fields, "damping", source, 5.0))
        if fields:
            raise InputError(f"unknown field(s) {', '.join(sorted(fields))} for {kind}", source=source)
        return target
    if Path(spec).suffix.lower() in (".csv", ".txt") or Path(spec).exists():
        return from_csv(spec)
    raise InputError(f"expected 'asce7:sds=..,sd1=..,tl=..', 'ec8:ag=..,ground=..', 'gmm:m=..,r=..,vs30=..' or a "
                     f"CSV file, found {spec!r}",
                     source=source)
