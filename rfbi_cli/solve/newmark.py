"""The paper's reference integrator: Newmark-beta with a velocity threshold (docs/model.md section 8).

Average acceleration (``gamma = 1/2``, ``beta = 1/4``) on the free DOFs of the current
phase (:class:`~rfbi_cli.model.system.Phase`), with the paper's step control:

- a coarse step ``dt`` (``solver.dt``, default 2e-4 s) away from transitions;
- a coarse step is first tried; if at its end an isolator would change phase (the
  friction law of :mod:`rfbi_cli.model.isolators.rfbi` asks for it: a sticking isolator's needed
  force reaches ``mu N``, a sliding isolator's velocity changes sign or drops under
  1e-5 m/s and sticking or reversing follows, a normal force changes sign), the trial
  is thrown away and the interval is redone with fine steps ``dt / 10`` (2e-5 s);
- the phase switches at the first fine step whose end triggers the condition, and the
  integration stays on fine steps for :data:`FINE_AFTER` fine steps after a
  transition, then returns to coarse steps at the next point of the coarse grid.

At a switch every isolator is checked again with the new phases until they are
consistent (docs/model.md section 11), and the accelerations are recomputed in the new phase
(both one-sided values enter the peaks). Sliding velocities under :data:`V_ZERO` count as
zero: the slip-to-stick test is made with the isolator stuck at that velocity.

The effective stiffness of each (phase, step) is factorised once and cached. The state
lives in one vector ``X = [z, z', z'', u]`` of the full coordinates, so that every output
channel is one row of a matrix (:attr:`~rfbi_cli.model.system.CoupledSystem.outputs`) and the
samples are turned into channels in blocks.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.linalg.lapack import dgetrs

from . import register
from ..model.isolators import SLIPS, STICK
from ..model.system import Phase
from .base import Excitation, SolveResult, SolverOptions
from .skeleton import Run

#: Newmark parameters (average acceleration: unconditionally stable, no numerical damping).
GAMMA, BETA = 0.5, 0.25
#: The paper's coarse step [s].
DEFAULT_DT = 2e-4
#: Fine steps per coarse step near transitions (2e-4 s / 2e-5 s).
FINE_RATIO = 10
#: Fine steps kept after a transition before returning to the coarse step.
FINE_AFTER = 10
#: Sliding velocities below this are taken as zero [m/s] (the paper's 0.01 mm/s).
V_ZERO = 1e-5
#: Spacing of the decimated time histories [s] (0: every sample, both limits at events).
HISTORY_DT = 1e-3
#: Samples collected before they are turned into output channels.
CHUNK = 4096


@dataclass
class _PhaseData:
    """What a phase needs beyond :class:`~rfbi_cli.model.system.Phase`, in ``X`` indices.

    ``load`` (when not None) maps the stuck DOFs' displacements into a constant force on
    the free DOFs (``-K[free, stuck]``); the model's isolator springs act on their own DOF
    only, so it is None for every system :func:`~rfbi_cli.model.system.assemble` builds.
    """

    key: tuple[int, ...]
    free: np.ndarray
    idx2: np.ndarray  # [z_f, z_f'] in X
    idx3: np.ndarray  # [z_f, z_f', z_f''] in X
    acc: np.ndarray  # z_f'' in X
    zero: np.ndarray  # z', z'' of the DOFs that do not move (stuck and locked)
    stuck: np.ndarray  # z of the stuck isolator DOFs
    phase: Phase  # M, C, K, Bu, Ax, Au of the phase
    load: np.ndarray | None
    load_acc: np.ndarray | None  # M^-1 load
    carried: np.ndarray  # (w, s) of the moving internal coordinates (their value: z_s - v_w)


@dataclass
class _Stepper:
    """One Newmark step of one phase at one step length (effective stiffness factorised)."""

    dt: float
    nf: int
    idx3: np.ndarray
    lu: tuple[np.ndarray, np.ndarray]
    Q: np.ndarray  # effective load from [z_f, z_f', z_f'']
    Bu: np.ndarray
    load: np.ndarray | None
    stuck: np.ndarray
    c1: float
    c2: float
    c3: float
    carried: np.ndarray  # z_w set to z_s - v_w after each step (see _PhaseData)

    @classmethod
    def build(cls, pd: _PhaseData, dt: float) -> "_Stepper":
        """Factorise ``K + gamma/(beta dt) C + 1/(beta dt^2) M`` of the phase."""
        c1, c2, c3 = 1.0 / (BETA * dt**2), 1.0 / (BETA * dt), 1.0 / (2.0 * BETA) - 1.0
        c4, c5, c6 = GAMMA / (BETA * dt), GAMMA / BETA - 1.0, dt * (GAMMA / (2.0 * BETA) - 1.0)
        ph = pd.phase
        keff = ph.K + c4 * ph.C + c1 * ph.M
        Q = np.hstack([c1 * ph.M + c4 * ph.C, c2 * ph.M + c5 * ph.C, c3 * ph.M + c6 * ph.C])
        return cls(dt, len(pd.free), pd.idx3, sla.lu_factor(keff), Q, ph.Bu, pd.load, pd.stuck, c1, c2, c3, pd.carried)

    def step(self, X: np.ndarray, u1: np.ndarray, n: int) -> np.ndarray:
        """The state one step after ``X`` under the input ``u1`` at the step's end."""
        if not self.nf:  # everything stuck: only the input moves on
            out = X.copy()
            out[3 * n :] = u1
            return out
        xs = X[self.idx3]
        rhs = self.Bu @ u1 + self.Q @ xs
        if self.load is not None:
            rhs += self.load @ X[self.stuck]
        z1 = dgetrs(self.lu[0], self.lu[1], rhs)[0]  # = scipy.linalg.lu_solve, without its checks
        nf = self.nf
        z0, v0, a0 = xs[:nf], xs[nf : 2 * nf], xs[2 * nf :]
        a1 = self.c1 * (z1 - z0) - self.c2 * v0 - self.c3 * a0
        v1 = v0 + self.dt * ((1.0 - GAMMA) * a0 + GAMMA * a1)
        out = X.copy()
        out[self.idx3] = np.concatenate([z1, v1, a1])
        out[3 * n :] = u1
        if len(self.carried):  # nothing depends on such a slot's position: it holds the value
            w, s = self.carried[:, 0], self.carried[:, 1]
            out[w] = out[s] - out[n + w]
        return out


@register
class Newmark:
    """Newmark-beta (average acceleration) with the paper's fine steps near transitions.

    Parameters
    ----------
    options : SolverOptions
        ``dt`` the coarse step (default 2e-4 s; the fine step is ``dt / 10``),
        ``divergence_ratio`` (journal displacement in clearances), ``history``.

    Examples
    --------
    A rigid machine on its isolator on the ground, shaken at twice mu g:

    >>> from rfbi_cli.case.build import build_parts
    >>> from rfbi_cli.config import load_config
    >>> from rfbi_cli.motions import combine, harmonic
    >>> from rfbi_cli.model.system import assemble
    >>> cfg = load_config(sets=["machine.type=rigid", "building.storeys=0"])
    >>> system = assemble(build_parts(cfg), "rotor-rfbi-structure", 0.0)
    >>> t, ax, ay = combine(harmonic(2.0, 1.0, 1.0))
    >>> res = Newmark(SolverOptions()).solve(system, Excitation(t, ax, ay))
    >>> res.status, res.transitions["machine"].stick_to_slip, res.steps > 5000
    ('ok', 1, True)
    """

    name = "newmark"

    def __init__(self, options: SolverOptions):
        self.options = options

    def solve(self, system, excitation: Excitation) -> SolveResult:
        """Integrate ``system`` from rest (every isolator sticking) under ``excitation``."""
        return _Run(system, excitation, self.options).execute()


class _Run(Run):
    """One integration: state, caches, peaks and counters."""

    def __init__(self, system, excitation: Excitation, options: SolverOptions):
        super().__init__(system, excitation, options)
        self.n = n = system.n
        self.O = np.array([np.concatenate([o.z, o.v, o.a, o.u]) for o in system.outputs])
        idx = self.idx
        self.dofs = system.isolator_dofs
        self.normal_ch = np.array([idx[f"normal_{nm}"] for nm in self.iso_names], dtype=int)
        # rows of [N_0, F_0, N_1, F_1, ...] over X
        rows = [self.O[idx[f"{kind}_{nm}"]] for nm in self.iso_names for kind in ("normal", "stick_force")]
        self.R = np.array(rows) if rows else np.zeros((0, 3 * n + 3))
        self.phases: dict[tuple[int, ...], _PhaseData] = {}
        self.steppers: dict[tuple[tuple[int, ...], float], _Stepper] = {}
        self.t_end = float(excitation.t[0])
        self.final = np.zeros(len(self.names))
        self._buf_X = np.zeros((CHUNK, 3 * n + 3))
        self._buf_t = np.zeros(CHUNK)
        self._buf_p = np.zeros((CHUNK, len(self.isos)), dtype=np.int8)
        self._buf_h = np.zeros(CHUNK, dtype=bool)
        self._m = 0
        self._next_hist = -np.inf
        self._t0 = float(excitation.t[0])
        self._final_pending = False

    # ------------------------------------------------------------------ set-up
    def phase_data(self, key: tuple[int, ...]) -> _PhaseData:
        """The cached :class:`_PhaseData` of the phase ``key``."""
        pd = self.phases.get(key)
        if pd is None:
            pd = self._build_phase(key)
            self.phases[key] = pd
        return pd

    def _build_phase(self, key: tuple[int, ...]) -> _PhaseData:
        sys, n = self.sys, self.n
        ph = sys.phase(key)
        f = ph.free
        fixed = np.setdiff1d(np.arange(n), f)
        stuck = np.array(sys.stuck_dofs(key), dtype=int)
        load = load_acc = None
        if len(stuck) and np.any(sys.K[np.ix_(f, stuck)]):
            load = -sys.K[np.ix_(f, stuck)]
            load_acc = np.linalg.solve(ph.M, load)
        return _PhaseData(
            key=key, free=f, idx2=np.concatenate([f, n + f]), idx3=np.concatenate([f, n + f, 2 * n + f]),
            acc=2 * n + f, zero=np.concatenate([n + fixed, 2 * n + fixed]), stuck=stuck,
            phase=ph, load=load, load_acc=load_acc, carried=np.array(sys.moving_internal(key), dtype=int).reshape(-1, 2),
        )

    def stepper(self, key: tuple[int, ...], dt: float) -> _Stepper:
        """The cached Newmark step of phase ``key`` at step ``dt``."""
        s = self.steppers.get((key, dt))
        if s is None:
            s = _Stepper.build(self.phase_data(key), dt)
            self.steppers[(key, dt)] = s
        return s

    # ------------------------------------------------------------------ phase logic
    def consistent(self, key: tuple[int, ...], X: np.ndarray) -> np.ndarray:
        """``X`` in phase ``key``: the fixed DOFs at rest, ``z_f'' = Ax [z_f, z_f'] + Au u``."""
        pd = self.phase_data(key)
        out = X.copy()
        out[pd.zero] = 0.0
        acc = pd.phase.Ax @ out[pd.idx2] + pd.phase.Au @ out[3 * self.n :]
        if pd.load_acc is not None:
            acc += pd.load_acc @ out[pd.stuck]
        out[pd.acc] = acc
        return out

    def desired(self, j: int, key: tuple[int, ...], X: np.ndarray, NF: np.ndarray) -> tuple[int, bool]:
        """The phase the friction law gives isolator ``j`` in state ``X`` of phase ``key``.

        ``NF`` holds ``[N_0, F_0, N_1, F_1, ...]`` evaluated on ``X``. Returns the phase and
        whether the slip velocity is to be taken as zero (it was under :data:`V_ZERO` or of
        the wrong sign, and the isolator sticks, reverses or its velocity was inconsistent).
        """
        iso = self.isos[j]
        cur = key[j]
        if not iso.switching:
            return cur, False
        if iso.sticks(cur) or iso.series_plate:  # a plate in series: its force decides, s' is kept
            return iso.next_phase(cur, float(NF[2 * j + 1]), float(NF[2 * j]), 0.0), False
        v = float(X[self.n + self.dofs[j]])
        wrong_sign = cur in SLIPS and v * cur < 0.0
        if wrong_sign or abs(v) < V_ZERO:
            F, N = self.stuck_force(j, key, X)
            new = iso.next_phase(cur, F, N, 0.0)
            return new, (new != cur or wrong_sign)
        return iso.next_phase(cur, float(NF[2 * j + 1]), float(NF[2 * j]), v), False

    def stuck_force(self, j: int, key: tuple[int, ...], X: np.ndarray) -> tuple[float, float]:
        """(F, N) of isolator ``j`` with it stuck at the state ``X`` (its velocity set to 0)."""
        trial = list(key)
        trial[j] = STICK
        Xs = self.consistent(tuple(trial), X)
        return float(self.R[2 * j + 1] @ Xs), float(self.R[2 * j] @ Xs)

    def triggered(self, key: tuple[int, ...], X: np.ndarray) -> bool:
        """Whether any isolator asks for a change at ``X`` (computed in phase ``key``)."""
        if not len(self.isos):
            return False
        NF = self.R @ X
        for j in range(len(self.isos)):
            new, zero = self.desired(j, key, X, NF)
            if new != key[j] or zero:
                return True
        return False

    def settle(self, key: tuple[int, ...], X: np.ndarray, t: float) -> tuple[tuple[int, ...], np.ndarray, bool]:
        """Switch isolators one at a time until the phases are consistent (docs/model.md section 11).

        Returns the phases, the state in them (accelerations recomputed) and whether any
        phase changed.
        """
        key_l = list(key)
        changes = [0] * len(key_l)
        X = self.consistent(key, X)
        now = {"X": X, "NF": self.R @ X, "changed": False}

        def wants(j: int, k: tuple[int, ...]) -> tuple[int, bool]:
            return self.desired(j, k, now["X"], now["NF"])

        def apply(j: int, new: int, zero: bool) -> None:
            X = now["X"]
            if zero:
                X[self.n + self.dofs[j]] = 0.0
            if new != key_l[j] and self.sys.internal_dofs:  # an internal coordinate set by the law
                self.sys.switch_internal(j, key_l[j], new, X[: self.n], float(now["NF"][2 * j]), X[self.n : 2 * self.n])
            if new != key_l[j]:
                self.record_switch(key_l, j, new, changes)
                now["changed"] = True
            X = self.consistent(tuple(key_l), X)
            now["X"], now["NF"] = X, self.R @ X

        self.settle_phases(key_l, changes, t, wants, apply)
        return tuple(key_l), now["X"], now["changed"]

    # ------------------------------------------------------------------ samples
    def record(self, t: float, X: np.ndarray, key: tuple[int, ...]) -> None:
        """Keep one sample; a full block is turned into channels first (so the last sample
        of the run is always in the final block)."""
        if self._m == CHUNK:
            self.flush()
            if self.status != "ok":
                return
        m = self._m
        self._buf_X[m] = X
        self._buf_t[m] = t
        if len(key):
            self._buf_p[m] = key
        if self.history is not None and t >= self._next_hist:
            self._buf_h[m] = True
            if HISTORY_DT > 0.0:  # the next multiple of HISTORY_DT (0: every sample)
                self._next_hist = self._t0 + HISTORY_DT * (np.floor((t - self._t0) / HISTORY_DT + 1e-6) + 1.0) - 1e-9
        self._m = m + 1

    def flush(self) -> None:
        """Peaks, minimum normal forces, divergence check and history of the block."""
        m = self._m
        if m == 0:
            return
        X, t = self._buf_X[:m], self._buf_t[:m]
        Y = self.O @ X.T
        bad = ~np.all(np.isfinite(X), axis=1)
        for ix, iy, lim in self.limits:
            bad |= (np.abs(Y[ix]) > lim) | (np.abs(Y[iy]) > lim)
        if bad.any():
            first = int(np.argmax(bad))
            self.status = "diverged"
            tb = float(t[first])
            if np.all(np.isfinite(X[first])):
                self.message = f"the journal left {self.opts.divergence_ratio:g} clearances at t = {tb:.4f} s"
            else:
                self.message = f"the state is not finite at t = {tb:.4f} s"
            m = first + 1
            X, t, Y = X[:m], t[:m], Y[:, :m]
        Yok = np.where(np.isfinite(Y), Y, 0.0)
        self.tracker.update(t, Yok)
        for i, nm in enumerate(self.iso_names):
            self.min_normal[nm] = min(self.min_normal[nm], float(Yok[self.normal_ch[i]].min()))
        self.final = Y[:, -1].copy()
        self.t_end = float(t[-1])
        if self.history is not None:
            self._add_history(t, Y, self._buf_p[:m], self._buf_h[:m])
        self._m = 0
        self._buf_h[:] = False

    def _add_history(self, t: np.ndarray, Y: np.ndarray, P: np.ndarray, keep: np.ndarray) -> None:
        sel = np.flatnonzero(keep)
        if self.status != "ok" or self._final_pending:
            sel = np.union1d(sel, [len(t) - 1])
        if not len(sel):
            return
        t, Y, P = t[sel], Y[:, sel], P[sel]
        cuts = np.flatnonzero(np.any(P[1:] != P[:-1], axis=1)) + 1 if P.shape[1] else np.zeros(0, dtype=int)
        for a, b in zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [len(t)]])):
            self.history.add(t[a:b], Y[:, a:b], tuple(int(p) for p in P[a]))

    # ------------------------------------------------------------------ main loop
    def _start(self) -> None:
        self.grid = _Grid.build(self.exc, self.opts.dt if self.opts.dt is not None else DEFAULT_DT)

    def _march(self) -> None:
        """From rest (the phases made consistent) to the end of the excitation (or to divergence)."""
        grid = self.grid
        X = np.zeros(3 * self.n + 3)
        X[3 * self.n :] = grid.coarse_input(0)
        key, X, changed = self.settle(self.initial_phases(), X, grid.t0)
        self.events += int(changed)
        self.record(grid.t0, X, key)
        self.march(grid, key, X)

    def _stopped(self) -> None:
        self.flush()

    def _finish(self) -> SolveResult:
        self._final_pending = True
        self.flush()
        return self.result(self.final, self.t_end)

    def march(self, grid: "_Grid", key: tuple[int, ...], X: np.ndarray) -> None:
        """The step loop, on an integer clock ``k`` counting fine steps.

        At a coarse-grid point with no recent transition a coarse step is tried; it is
        kept unless its end triggers a change of phase, in which case the interval is redone
        in fine steps, the phase switching at the first fine step that triggers. After a
        transition :data:`FINE_AFTER` fine steps follow before coarse steps resume.
        """
        n, R = self.n, FINE_RATIO
        k, k_end = 0, grid.n_coarse * R
        fine_left = 0
        started, limit = time.perf_counter(), self.opts.time_limit
        while k < k_end and self.status == "ok":
            i, r = divmod(k, R)
            if limit is not None and self.steps % 1024 == 0 and time.perf_counter() - started > limit:
                self.status = "timeout"
                self.message = f"the case exceeded its time limit of {limit:g} s at t = {grid.time(k):.3f} s"
                break
            if fine_left == 0 and r == 0:
                Xt = self.stepper(key, grid.dt).step(X, grid.coarse_input(i + 1), n)
                if not self.triggered(key, Xt):
                    X, k = Xt, k + R
                    self.steps += 1
                    self.record(grid.time(k), X, key)
                    continue
            X = self.stepper(key, grid.dt_fine).step(X, grid.fine_input(k + 1), n)
            k += 1
            self.steps += 1
            t = grid.time(k)
            self.record(t, X, key)  # at an event: the left limit
            if self.triggered(key, X):
                key, X, changed = self.settle(key, X, t)
                if changed:
                    self.events += 1
                    fine_left = FINE_AFTER
                    self.record(t, X, key)  # the right limit
                continue
            fine_left = max(0, fine_left - 1)


@dataclass
class _Grid:
    """The time grid: ``n_coarse`` equal coarse steps over the excitation, each split in
    :data:`FINE_RATIO` fine steps; the input interpolated on it (piecewise linear)."""

    exc: Excitation
    t0: float
    dt: float
    n_coarse: int
    t_coarse: np.ndarray
    u_coarse: np.ndarray
    _fine: tuple[int, np.ndarray] = (-1, np.zeros((0, 3)))

    @property
    def dt_fine(self) -> float:
        return self.dt / FINE_RATIO

    @classmethod
    def build(cls, exc: Excitation, dt: float) -> "_Grid":
        """The grid of step ``dt`` or a little less (a whole number of steps)."""
        t0, t1 = float(exc.t[0]), float(exc.t[-1])
        n = max(1, int(np.ceil((t1 - t0) / dt - 1e-9)))
        h = (t1 - t0) / n
        tc = t0 + h * np.arange(n + 1)
        tc[-1] = t1
        return cls(exc, t0, h, n, tc, cls._inputs(exc, tc))

    @staticmethod
    def _inputs(exc: Excitation, t: np.ndarray) -> np.ndarray:
        """Rows ``u = [x_g'', y_g'', 1]`` at the times ``t``."""
        return np.column_stack([np.interp(t, exc.t, exc.ax), np.interp(t, exc.t, exc.ay), np.ones(len(t))])

    def time(self, k: int) -> float:
        """Time of fine-clock tick ``k`` (exactly the coarse grid's at multiples of FINE_RATIO)."""
        i, r = divmod(k, FINE_RATIO)
        return float(self.t_coarse[i]) if r == 0 else self.t0 + self.dt_fine * k

    def coarse_input(self, i: int) -> np.ndarray:
        return self.u_coarse[i]

    def fine_input(self, k: int) -> np.ndarray:
        """Input at fine tick ``k`` (the fine points of one coarse interval computed together)."""
        i = (k - 1) // FINE_RATIO
        if self._fine[0] != i:
            ks = i * FINE_RATIO + np.arange(FINE_RATIO + 1)
            t = self.t0 + self.dt_fine * ks
            t[-1] = self.t_coarse[i + 1]
            self._fine = (i, self._inputs(self.exc, t))
        return self._fine[1][k - i * FINE_RATIO]
