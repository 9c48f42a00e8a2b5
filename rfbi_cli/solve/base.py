"""The integrator interface, the input it takes and the plain result it returns.

Like ``scipy.integrate._ivp``: one small base interface, one module per method
(:mod:`.exact`, :mod:`.newmark`), a name-to-class registry (:data:`rfbi_cli.solve.METHODS`)
and a plain result object. Every method integrates the same
:class:`~rfbi_cli.model.system.CoupledSystem` under the same piecewise-linear
:class:`Excitation` and reports through the same :class:`PeakTracker`; what a run does
around its own stepping (set-up, phase consistency, verdict, result) is :mod:`.skeleton`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np


@dataclass(frozen=True)
class Excitation:
    """Ground acceleration, piecewise linear between the breakpoints ``t``.

    ``ax`` (horizontal, x) and ``ay`` (vertical, y) in m/s^2 on the same grid.
    """

    t: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    name: str = ""
    checksum: str = ""

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def input_at(self, t: float) -> np.ndarray:
        """``u = [x_g'', y_g'', 1]`` at time ``t``."""
        return np.array([np.interp(t, self.t, self.ax), np.interp(t, self.t, self.ay), 1.0])


@dataclass(frozen=True)
class SolverOptions:
    """Options shared by the integrators (``solver.*`` in the config).

    ``dt`` is the method's step (None: its default), ``tolerance`` the relative tolerance
    of event times and peak refinement, ``substeps`` the exact method's history points per
    input interval (where its numpy path, the one that records histories and the energy
    account, checks switching functions and peaks), ``check_points`` the points per input
    interval where its compiled path checks them (neither moves an event or a peak beyond
    the tolerance: both are bounded between the points), ``divergence_ratio`` the
    journal displacement (in bearing clearances) beyond which a run is declared diverged.
    """

    dt: float | None = None
    tolerance: float = 1e-9
    substeps: int = 10
    check_points: int = 2
    divergence_ratio: float = 100.0
    history: bool = False
    energy: bool = False
    time_limit: float | None = None  # wall-clock seconds; beyond it the run ends as "timeout"
    compiled: bool = True  # exact method: the compiled inner loop (False: the pure-Python one)


#: Channels ``<base>_x`` / ``<base>_y`` with these prefixes are also tracked as the
#: magnitude ``<base>``: a journal's eccentricity, a bearing's force.
PAIRED: tuple[str, ...] = ("journal_", "bearing_")


class PeakTracker:
    """Running maxima of |y| for every output channel, with their times.

    Channels named ``journal_K_x`` / ``journal_K_y`` are also combined into the orbit radius
    ``journal_K`` (its peak is the largest distance of the journal from its centre), and
    likewise every pair of :data:`PAIRED` channels (``bearing_K_force``).

    Given ``limits`` (the run's journal limits, ``(x channel, y channel, limit)``), the
    peaks are those *up to the divergence*: the first sample with a journal beyond its
    limit, or with any value not finite, and every later one, are left out (a diverged
    run reports what it reached while the model held, not the 1e269 g its last steps
    computed).
    """

    def __init__(self, names: list[str], limits: list[tuple[int, int, float]] | None = None):
        self.names = list(names)
        self.limits = list(limits or [])
        self.stopped = False  # a sample beyond the limits was seen: no later one counts
        self.peak = np.zeros(len(names))
        self.time = np.zeros(len(names))
        self.journals: list[tuple[str, int, int]] = []
        for n in names:
            if n.startswith(PAIRED) and n.endswith("_x"):
                base = n[:-2]
                self.journals.append((base, names.index(n), names.index(base + "_y")))
        self.journal_peak = np.zeros(len(self.journals))
        self.journal_time = np.zeros(len(self.journals))

    def update(self, t: np.ndarray, Y: np.ndarray) -> None:
        """Take the samples ``Y`` (channels x len(t)) at times ``t`` (those before the
        divergence, with ``limits``)."""
        if self.stopped or Y.shape[1] == 0:
            return
        if self.limits:
            with np.errstate(invalid="ignore"):
                bad = ~np.isfinite(Y).all(axis=0)
                for ix, iy, lim in self.limits:
                    bad |= (np.abs(Y[ix]) > lim) | (np.abs(Y[iy]) > lim)
            if bad.any():
                self.stopped = True
                cut = int(np.argmax(bad))
                Y, t = Y[:, :cut], np.asarray(t)[:cut]
                if cut == 0:
                    return
        A = np.abs(Y)
        k = np.argmax(A, axis=1)
        vals = A[np.arange(A.shape[0]), k]
        better = vals > self.peak
        if better.any():
            self.peak[better] = vals[better]
            self.time[better] = t[k[better]]
        for i, (_, ix, iy) in enumerate(self.journals):
            r = np.hypot(Y[ix], Y[iy])
            j = int(np.argmax(r))
            if r[j] > self.journal_peak[i]:
                self.journal_peak[i] = r[j]
                self.journal_time[i] = t[j]

    def offer(self, channel: int, t: float, value: float) -> None:
        """A refined extremum of one channel (found between samples)."""
        if self.stopped and self.limits:
            return
        if abs(value) > self.peak[channel]:
            self.peak[channel] = abs(value)
            self.time[channel] = t

    def as_dict(self) -> dict[str, tuple[float, float]]:
        out = {n: (float(p), float(t)) for n, p, t in zip(self.names, self.peak, self.time)}
        for (base, _, _), p, t in zip(self.journals, self.journal_peak, self.journal_time):
            out[base] = (float(p), float(t))
        return out


@dataclass
class TransitionCounter:
    """Stick-slip transitions of one isolator (docs/model.md section 11)."""

    stick_to_slip: int = 0
    slip_to_stick: int = 0
    reversals: int = 0
    uplifts: int = 0

    def record(self, old: int, new: int) -> None:
        from ..model.isolators import FREE, STICK

        if old == new:
            return
        if new == FREE:
            self.uplifts += 1
        elif old == STICK:
            self.stick_to_slip += 1
        elif new == STICK:
            self.slip_to_stick += 1
        elif old != FREE:
            self.reversals += 1

    @property
    def total(self) -> int:
        return self.stick_to_slip + self.slip_to_stick + self.reversals


@dataclass
class SolveResult:
    """What an integrator returns: peaks, final values, counts and (optionally) histories.

    ``peaks`` maps an output channel to ``(max |y|, time)``; ``final`` its value at the end;
    ``min_normal`` the smallest normal force of each isolator [N]; ``history`` the channels
    on the method's output grid (``time`` plus every channel and ``phase_<isolator>``).
    """

    status: str
    message: str
    peaks: dict[str, tuple[float, float]]
    final: dict[str, float]
    transitions: dict[str, TransitionCounter]
    min_normal: dict[str, float]
    steps: int
    events: int
    t_end: float
    history: dict[str, np.ndarray] | None = None
    energy: dict[str, float] | None = None

    @property
    def bounded(self) -> bool:
        return self.status == "ok"


class Integrator(Protocol):
    """The interface of every time integrator."""

    name: ClassVar[str]

    def __init__(self, options: SolverOptions) -> None: ...

    def solve(self, system, excitation: Excitation):  # -> SolveResult
        """Integrate ``system`` from rest (every isolator sticking) under ``excitation``."""
        ...


@dataclass
class HistoryBuffer:
    """Collects output samples in chunks and joins them at the end."""

    names: list[str]
    times: list[np.ndarray] = field(default_factory=list)
    values: list[np.ndarray] = field(default_factory=list)
    phases: list[np.ndarray] = field(default_factory=list)

    def add(self, t: np.ndarray, Y: np.ndarray, phases: tuple[int, ...]) -> None:
        self.times.append(np.asarray(t, dtype=float))
        self.values.append(np.asarray(Y, dtype=float))
        self.phases.append(np.tile(np.asarray(phases, dtype=np.int8)[:, None], (1, len(t))))

    def result(self, isolator_names: list[str]) -> dict[str, np.ndarray]:
        t = np.concatenate(self.times) if self.times else np.zeros(0)
        Y = np.concatenate(self.values, axis=1) if self.values else np.zeros((len(self.names), 0))
        P = np.concatenate(self.phases, axis=1) if self.phases else np.zeros((len(isolator_names), 0))
        out = {"time": t}
        out.update({n: Y[i] for i, n in enumerate(self.names)})
        out.update({f"phase_{n}": P[i] for i, n in enumerate(isolator_names)})
        return out


def journal_verdict(system, tracker: PeakTracker, error: str) -> tuple[str, str]:
    """Status of a run the friction law could not continue (phases not consistent,
    chattering). Once a journal has left its bearing's clearance the response has grown
    beyond what the linear model describes (beyond the threshold speed the rotor's
    vertical inertia ends by lifting the isolators off): that is ``diverged``. Otherwise
    the run ``failed``."""
    rotor = system.parts.rotor
    if rotor is not None:
        peaks = tracker.as_dict()
        for k, b in enumerate(rotor.bearings):
            h = b.clearance
            if h and peaks.get(f"journal_{k}", (0.0, 0.0))[0] > h:
                return "diverged", f"{error}, after the journal left its clearance ({peaks[f'journal_{k}'][0] / h:.0f} h)"
    return "failed", error
