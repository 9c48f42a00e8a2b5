"""The default integrator: exact within each phase, event-driven between phases.

Inside a phase the equations are linear and time-invariant (:class:`~rfbi_cli.model.system.Phase`)
and the ground input is linear on each interval of its breakpoints, so the solution has
a closed form. With the phase's state matrix diagonalised once, ``A = V diag(lambda) V^-1``,
the modal coordinates ``eta = V^-1 x`` obey, for ``u(tau) = u0 + s tau``,

    eta(tau) = e^{lambda tau} eta0 + phi1(lambda, tau) Bm u0 + phi2(lambda, tau) Bm s,
    phi1 = (e^{lambda tau} - 1) / lambda,  phi2 = (e^{lambda tau} - 1 - lambda tau) / lambda^2,

exact at any ``tau`` at the cost of a few vector operations. Every output, and every
switching function (a sliding isolator's velocity; a sticking one's ``+-F - mu N``; the
normal forces), is linear in ``eta`` and ``u``. They are evaluated on a sub-grid of each
input interval (``check_points`` points; in a run that records a history or the energy
account, at the history's ``substeps`` points or ``solver.dt``) and bounded between its
points
(:mod:`.bounds`): a sub-interval whose bound could reach zero is searched for its first
sign change (bisection with the bound, then Brent's method on the closed form), the
phase switches there (both one-sided limits of every output enter the peaks), and the
integration restarts from the event. A sub-interval whose bound could beat a reported
peak is kept, and at the end searched with the bound to the true maximum (``tolerance``).
So no event and no peak depends on the sub-grid, which only sets where the bounds are
first checked.

The per-phase work (eigen-decomposition, output maps, the sub-grid exponentials) is
cached by phase and step length (and, through ``shared_phases``, across cases with the
same phase matrices); a phase that is only tried at an event is not diagonalised (its
outputs come from its real output maps). The sampling runs in compiled code
(:mod:`..kernels`, on one mode of each conjugate pair), from any instant inside an input
interval to the next event, which it also locates (compiled Brent) and evaluates (its
left limit); here the phases are resolved and the new phase entered. ``SolverOptions(compiled=False)`` runs the same
algorithm in numpy alone (it is also the path for histories and the energy account); a
test holds the two equal.

The package: :mod:`.modal` (the phi functions, a phase's modal form), :mod:`.segment`
(a segment's closed form, the full state), :mod:`.run` (the loop), :mod:`.compiled` (the
compiled march), :mod:`.events` (location, the friction law's phase resolution),
:mod:`.peaks` (candidates and their search), :mod:`.bounds` (the bound), :mod:`.energy` (the energy account).
"""

from __future__ import annotations

from collections.abc import MutableMapping

import numpy as np

from .. import register
from ..base import Excitation, SolveResult, SolverOptions
from .modal import ModalPhase, phi_functions, segment_taus
from .run import ExactRun


@register
class Exact:
    """Event-driven integrator, exact for the linear equations inside each phase.

    Parameters
    ----------
    options : SolverOptions
        ``check_points`` sub-grid points per input interval, ``substeps`` history points
        per input interval (or the spacing ``dt``, the sub-grid of a run recording a history),
        ``tolerance`` for event times (relative to the interval), ``divergence_ratio``.
    """

    name = "exact"

    def __init__(self, options: SolverOptions, shared_phases: "MutableMapping | None" = None):
        self.options = options
        self.shared_phases = shared_phases

    # ------------------------------------------------------------------ helpers
    def _substeps(self, h: float) -> int:
        """History points per input interval of length ``h`` (``substeps``, or the spacing ``dt``)."""
        if self.options.dt is not None:
            return max(1, int(np.ceil(h / self.options.dt - 1e-9)))
        return self.options.substeps

    def points_per_interval(self, h: float, recording: bool) -> int:
        """Where a run checks its bounds first in an input interval of length ``h``: at the
        history's points when it records a history or the energy account (``recording``),
        else at ``check_points`` (only the cost depends on them)."""
        return self._substeps(h) if recording else self.options.check_points

    def solve(self, system, excitation: Excitation) -> SolveResult:
        run = ExactRun(system, excitation, self)
        return run.execute()


__all__ = ["Exact", "ExactRun", "ModalPhase", "phi_functions", "segment_taus"]
