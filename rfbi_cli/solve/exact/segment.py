"""A segment of an exact run: one phase's closed form from an instant, and the full state.

A :class:`Segment` is what the event location, the peak candidates, their search and the
energy account need of the stretch of an input interval spent in one phase: the phase's
modal form, the start time, the modal state there, the modal inputs ``Bm u0`` and
``Bm s`` and the outputs' offset from the stuck slips.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base import Excitation
from .modal import ModalPhase, interval_inputs

#: Return codes of the compiled kernel (kept here so that numba loads only when a run starts).
DONE, EVENT, IRREGULAR, DIVERGED = 0, 1, 2, 3


@dataclass
class State:
    """The full state at an instant: coordinates and velocities of every DOF."""

    t: float
    z: np.ndarray
    v: np.ndarray


@dataclass(slots=True)
class Segment:
    """One phase's closed form from ``t0``: ``eta(tau)`` for ``tau = t - t0``.

    Attributes
    ----------
    m : ModalPhase
    key : tuple of int
        The phase.
    t0 : float
        The start time.
    off : ndarray
        The outputs' offset from the stuck slips.
    eta0, b0, b1, u0, slope : ndarray
        The full modal state at ``t0``, ``Bm u0``, ``Bm s``, the input at ``t0`` and its
        slope. A segment of the compiled loop builds them only when asked
        (:meth:`closed`), as most of its candidates are outgrown by a later peak first.
    """

    m: ModalPhase
    key: tuple
    t0: float
    off: np.ndarray
    eta0: np.ndarray | None = None
    b0: np.ndarray | None = None
    b1: np.ndarray | None = None
    u0: np.ndarray | None = None
    slope: np.ndarray | None = None
    lazy: tuple | None = None  # (reduced modal state, interval, its length, excitation)

    @classmethod
    def at(cls, m: ModalPhase, key: tuple, t0: float, eta0: np.ndarray, u0: np.ndarray, slope: np.ndarray,
           off: np.ndarray) -> "Segment":
        """The segment from a modal state and the input at ``t0``."""
        return cls(m, key, t0, off, eta0, m.Bm @ u0, m.Bm @ slope, u0, slope)

    @classmethod
    def deferred(cls, m: ModalPhase, t0: float, eta_red: np.ndarray, k: int, h: float, exc: Excitation,
                 off: np.ndarray) -> "Segment":
        """A segment of the compiled loop: the reduced modal state at ``t0`` in interval ``k``."""
        return cls(m, m.key, t0, off, lazy=(eta_red, k, h, exc))

    def closed(self) -> "Segment":
        """The closed form built (once) from a deferred segment's data; returns ``self``."""
        if self.eta0 is None:
            eta_red, k, h, exc = self.lazy
            u_k, slope = interval_inputs(exc, k, h)
            u0 = u_k + slope * (self.t0 - float(exc.t[k]))
            self.eta0, self.b0, self.b1, self.u0, self.slope = self.m.expand(eta_red), self.m.Bm @ u0, self.m.Bm @ slope, u0, slope
        return self

    def eta(self, tau) -> np.ndarray:
        """Modal states (modes x len(tau)) at the segment times ``tau``."""
        return self.m.eta_at(self.eta0, self.b0, self.b1, tau)
