"""Floor response spectra of a run: the absolute acceleration at a location, as an input.

A run's absolute accelerations come from the solver's output history. The exact method
records every output at its sample times: ``solver.substeps`` equal sub-steps of each input
interval (10 by default, 1 ms for a 0.01 s record), plus the instants of its events (a stick
or a slip of an isolator), where a jump of an acceleration is recorded as two samples at one
time. Each value is exact (the closed-form solution of the phase, not an approximation), and
the spectrum (:func:`~rfbi_cli.motions.spectra.spectrum_of`, Nigam-Jennings) is exact for the
piecewise-linear function through those samples. Between samples the true response is
curved: the spectrum converges as ``solver.substeps`` grows (a test holds the default to a
finer output step). The ground spectrum is that of the input itself (its own breakpoints).
After the run every location's acceleration ramps to zero over the input's last interval
and the oscillator's free vibration is followed (as for a record's spectrum): a location
still shaking at the window's end is treated as the input is.

``ground`` is the horizontal input, ``floor`` the machine's floor N (``machine_floor_acc``),
``mat`` the machine's mat (``machine_mat_acc``) and ``floor_K`` floor K (``floor_K_acc``),
all absolute x-accelerations.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..config.schema import Spectra
from ..errors import InputError
from ..motions.spectra import period_grid, spectrum_of
from ..solve.base import Excitation
from ..units import G

#: Location -> the output channel of its absolute acceleration (``ground``: the input).
CHANNELS: dict[str, str] = {"floor": "machine_floor_acc", "mat": "machine_mat_acc"}


def channel_of(location: str) -> str | None:
    """The output channel of a location's absolute acceleration (None: the ground input).

    Examples
    --------
    >>> channel_of("mat"), channel_of("floor_2"), channel_of("ground")
    ('machine_mat_acc', 'floor_2_acc', None)
    """
    if location == "ground":
        return None
    if location.startswith("floor_"):
        return f"{location}_acc"
    return CHANNELS[location]


def check_locations(spec: Spectra, storeys: int, key: str = "spectra.locations") -> None:
    """Every ``floor_K`` of ``spec`` a floor of the building (1..storeys), else :class:`InputError`."""
    for i, loc in enumerate(spec.locations):
        if loc.startswith("floor_") and not 1 <= int(loc[len("floor_"):]) <= storeys:
            raise InputError(f"expected floor_1..floor_{storeys} (the building has {storeys} storeys), got {loc!r}",
                             key=f"{key}.{i}")


@dataclass(frozen=True)
class FloorSpectra:
    """The spectra of one run: ``sa_g[location, damping, period]`` (in g)."""

    locations: tuple[str, ...]
    damping: np.ndarray
    periods: np.ndarray
    sa_g: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        """The tidy columns (``location``, ``damping``, ``period_s``, ``sa_g``, ``sa_m_s2``),
        location slowest, period fastest."""
        nl, nd, npd = self.sa_g.shape
        return {
            "location": np.repeat(np.array(self.locations, dtype=object), nd * npd),
            "damping": np.tile(np.repeat(self.damping, npd), nl),
            "period_s": np.tile(self.periods, nl * nd),
            "sa_g": self.sa_g.reshape(-1),
            "sa_m_s2": self.sa_g.reshape(-1) * G,
        }


def location_history(history: dict[str, np.ndarray], excitation: Excitation,
                     location: str) -> tuple[np.ndarray, np.ndarray]:
    """``(t, a)``: the breakpoints of a location's absolute x-acceleration [m/s^2]."""
    channel = channel_of(location)
    if channel is None:
        return np.asarray(excitation.t, dtype=float), np.asarray(excitation.ax, dtype=float)
    if channel not in history:
        raise InputError(f"the run has no output {channel!r} for the spectrum at {location!r}", key="spectra.locations")
    t = np.asarray(history["time"], dtype=float)
    order = np.argsort(t, kind="stable")
    t, a = t[order], np.asarray(history[channel], dtype=float)[order]
    # after the run, the acceleration ramps to zero over the input's last interval, as the
    # input's own does (spectrum_of), so that every location's tail is treated alike
    last = float(excitation.t[-1] - excitation.t[-2]) if len(excitation.t) > 1 else 0.0
    if last > 0 and t.size:
        t, a = np.append(t, t[-1] + last), np.append(a, 0.0)
    return t, a


def floor_spectra(history: dict[str, np.ndarray], excitation: Excitation, spec: Spectra) -> FloorSpectra:
    """The spectra of ``spec`` from a run's output ``history`` (:attr:`SolveResult.history`)."""
    periods = period_grid(spec.periods)
    damping = np.asarray(spec.damping, dtype=float)
    sa = np.empty((len(spec.locations), len(damping), len(periods)))
    for i, loc in enumerate(spec.locations):
        t, a = location_history(history, excitation, loc)
        sa[i] = spectrum_of(t, a, periods, damping, loc).sa
    return FloorSpectra(tuple(spec.locations), damping, periods, sa)


def spectra_frame(runs: Sequence[tuple[str, FloorSpectra]]):
    """A tidy table of ``(configuration, spectra)`` pairs: ``configuration`` first."""
    import pandas as pd

    frames = []
    for configuration, fs in runs:
        cols = fs.columns()
        frames.append(pd.DataFrame({"configuration": configuration, **cols}))
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(
        columns=["configuration", "location", "damping", "period_s", "sa_g", "sa_m_s2"])


def format_spectra(runs: Sequence[tuple[str, FloorSpectra]]) -> str:
    """What ``rfbi run`` prints of its floor spectra: per location (rows) and configuration
    (columns), the largest Sa over the periods and its period, at each damping ratio."""
    if not runs:
        return "floor spectra: none (no run ended ok)"
    first = runs[0][1]
    width = max(18, *(len(c) + 2 for c, _ in runs))
    lines = []
    for d, zeta in enumerate(first.damping):
        lines.append(f"floor spectra, {zeta:.0%} damping: largest Sa [g] (at T [s])")
        lines.append(f"{'':32}" + "".join(f"{c:>{width}}" for c, _ in runs))
        for i, loc in enumerate(first.locations):
            cells = []
            for _, fs in runs:
                j = int(np.argmax(fs.sa_g[i, d]))
                cells.append(f"{fs.sa_g[i, d, j]:.4f} ({fs.periods[j]:.3g})")
            lines.append(f"{loc:32}" + "".join(f"{c:>{width}}" for c in cells))
    return "\n".join(lines)
