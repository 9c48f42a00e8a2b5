"""Eigen analysis: modes, whirl, Campbell data and the threshold speed (docs/model.md section 9).

The quadratic problem ``(M lambda^2 + C lambda + K) x = 0`` is solved through the
first-order form ``A = [[0, I], [-M^-1 K, -M^-1 C]]`` (paper Eq. 23). Per mode:
natural frequency ``|lambda|`` (paper Eq. 24), damped (whirl) frequency ``Im lambda``,
damping ratio ``-Re lambda / |lambda|``, and the whirl direction from the orbit of the
reference node. The module knows nothing of rotors or buildings: it takes a function
``omega -> (M, C, K)`` and the (ux, uy) index pairs of the rotor's nodes, so the rotor on
a rigid base and every coupled configuration share it.

:class:`EigenResult` is what an analysis gives, what ``rfbi eigen`` prints and writes
(:meth:`EigenResult.to_frame`, the mode table, and :meth:`EigenResult.metadata`) and what
``rfbi plot-eigen`` and ``rfbi report`` read back (:meth:`EigenResult.from_frame`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from .. import __version__
from ..units import rpm_to_hz, rpm_to_rad_s

if TYPE_CHECKING:
    import pandas as pd

MatricesFn = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]
_T = TypeVar("_T")
_R = TypeVar("_R")

#: An eigenvalue whose imaginary part is below this [rad/s] is overdamped (no whirl).
OVERDAMPED_TOL = 1e-6
#: |whirl ratio| below this is reported as planar (neither forward nor backward).
PLANAR_TOL = 1e-3
#: A mode is the rotor's when at least this share of its kinetic energy is in the rotor's
#: DOFs; below it, a building or isolator mode (the rotor rides along), not a rotor
#: critical speed where it crosses 1X.
ROTOR_MODE_ENERGY = 0.5


@dataclass(frozen=True)
class EigenModel:
    """What the eigen analysis needs from a model.

    Parameters
    ----------
    matrices : callable
        ``omega [rad/s] -> (M, C, K)``, the linearised system at that spin speed.
    orbit_dofs : sequence of (int, int)
        For every rotor node, the indices of its ``ux`` and ``uy`` in the DOF vector.
    reference_node : int or None
        Position in ``orbit_dofs`` of the disk, whose orbit decides the whirl direction
        when it moves; otherwise the node with the largest motion decides.
    configuration : str
        The model's name (``rotor`` or a coupled configuration), carried into the result.
    linearisation : str
        How the isolators' friction is linearised (``stick``, ``slide+``, ``slide-``,
        ``free``), "" when the model has no friction isolator; carried into the result.
    rotor_dofs : sequence of int or None
        The rotor's DOFs (their positions in the DOF vector), for each mode's share of
        kinetic energy in the rotor (:func:`rotor_energy_fraction`); None: every DOF is
        the rotor's (the rotor on a rigid base).
    """

    matrices: MatricesFn
    orbit_dofs: Sequence[tuple[int, int]]
    reference_node: int | None = None
    configuration: str = ""
    linearisation: str = ""
    rotor_dofs: Sequence[int] | None = None


@dataclass
class Modes:
    """The modes at one speed, one row per mode (one of each conjugate pair), sorted by
    natural frequency.

    The whirl frequency is kept in Hz, as the mode table and the Campbell diagram have
    it, so that a table that holds only that (a Campbell table) is read back exactly; its
    other columns then read as NaN.
    """

    eigenvalues: np.ndarray
    natural_frequency_rad_s: np.ndarray
    damped_frequency_hz: np.ndarray  # Im(lambda) / 2 pi, 0 for an overdamped mode
    damping_ratio: np.ndarray
    whirl_ratio: np.ndarray
    whirl: list[str]
    #: Each mode's share of kinetic energy in the rotor (NaN when not known, e.g. read from a CSV).
    rotor_energy: np.ndarray | None = None

    @property
    def rotor_share(self) -> np.ndarray:
        """:attr:`rotor_energy`, NaN where unknown."""
        n = len(self.eigenvalues)
        return np.full(n, np.nan) if self.rotor_energy is None else np.asarray(self.rotor_energy, dtype=float)

    @property
    def is_rotor_mode(self) -> np.ndarray:
        """Whether each mode is the rotor's (:data:`ROTOR_MODE_ENERGY`; unknown counts as the rotor's)."""
        share = self.rotor_share
        return ~(share < ROTOR_MODE_ENERGY)

    @property
    def log_decrement(self) -> np.ndarray:
        """The logarithmic decrement ``-2 pi Re(lambda) / Im(lambda)`` of each mode (NaN when overdamped)."""
        wd = self.eigenvalues.imag
        return np.where(wd > OVERDAMPED_TOL, -2 * np.pi * self.eigenvalues.real / np.where(wd > 0, wd, 1.0), np.nan)

    @property
    def damped_frequency_rad_s(self) -> np.ndarray:
        """The whirl frequency Im(lambda) [rad/s], 0 for an overdamped mode."""
        return np.clip(self.eigenvalues.imag, 0.0, None)

    @property
    def max_real(self) -> float:
        """The largest real part over the modes that are not neutral (:func:`growth_rate`)."""
        return growth_rate(self.eigenvalues)


#: Eigenvalues below this modulus [rad/s] (periods above 6000 s) are the neutral modes of an
#: isolator without restoring force (a pure-friction slider's double zero, split by round-off,
#: as a sliding EDF plate's bearing DOF: docs/model.md section 4.1); their real part is
#: round-off and says nothing of stability. No RFBI system has one (its isolator modes are
#: near 2 pi / T_b).
NEUTRAL_RAD_S = 1e-3


def growth_rate(lam: np.ndarray) -> float:
    """The largest real part of the eigenvalues ``lam`` with ``|lambda| >= NEUTRAL_RAD_S``.

    Examples
    --------
    >>> growth_rate(np.array([1e-11 + 6e-5j, -0.5 + 3j]))
    -0.5
    """
    live = lam[np.abs(lam) >= NEUTRAL_RAD_S]
    return float(live.real.max()) if live.size else float(lam.real.max())


def state_matrix(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> np.ndarray:
    """First-order state matrix ``[[0, I], [-M^-1 K, -M^-1 C]]`` (paper Eq. 23)."""
    n = M.shape[0]
    rhs = np.linalg.solve(M, np.hstack([K, C]))
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -rhs[:, :n]
    A[n:, n:] = -rhs[:, n:]
    return A


def default_jobs() -> int:
    """Threads for an analysis: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def parallel_map(fn: Callable[[_T], _R], items: Iterable[_T], jobs: int) -> list[_R]:
    """``[fn(x) for x in items]`` on ``jobs`` threads, in order.

    numpy's LAPACK calls release the GIL, so independent speeds run on separate cores;
    each call is the same single-threaded computation whatever ``jobs`` is, so the
    results do not depend on it.
    """
    items = list(items)
    if jobs <= 1 or len(items) < 2:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(max_workers=min(jobs, len(items))) as pool:
        return list(pool.map(fn, items))


def max_real_part(model: EigenModel, omega: float) -> float:
    """Largest real part of the eigenvalues at ``omega`` [rad/s] (no eigenvectors)."""
    return growth_rate(np.linalg.eigvals(state_matrix(*model.matrices(omega))))


def linear_max_real(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> float:
    """The largest real part of the system ``(M, C, K)``: :attr:`Modes.max_real` of
    :func:`modes_at` bit for bit, without what else a mode needs (whirl, energy shares,
    sorting: half of :func:`modes_at`'s cost).

    numpy's ``eig``'s eigenvalues, and not ``eigvals``: LAPACK's
    eigenvalues-only path reorders the QR iteration's work, and on the coupled systems the
    least-damped rotor mode (|lambda| ~ 1e3, real part ~ -0.08 1/s) is ill-conditioned
    enough that the two differ by up to 5e-7 relative (1.6e-8 1/s) in its real part: within
    what the number means, but not the value the eigen analysis and the result tables hold.
    The eigenvalues are ``eig``'s without its eigenvectors' cost
    (:func:`~rfbi_cli.model.eig_values.eig_eigenvalues`: 3.6 ms instead of 5.2 at 130 x 130).
    """
    from .eig_values import eig_eigenvalues

    lam = eig_eigenvalues(state_matrix(M, C, K))
    return growth_rate(lam[lam.imag > -OVERDAMPED_TOL])


def _ranked_eigenvalues(model: EigenModel, omega: float) -> np.ndarray:
    """Eigenvalues (one per conjugate pair) sorted by natural frequency, as in :func:`modes_at`."""
    lam = np.linalg.eigvals(state_matrix(*model.matrices(omega)))
    lam = lam[lam.imag > -OVERDAMPED_TOL]
    return lam[np.argsort(np.abs(lam), kind="stable")]


def whirl_ratio(ux: np.ndarray, uy: np.ndarray) -> np.ndarray:
    """Whirl of the orbit ``x = Re(ux e^{i w t}), y = Re(uy e^{i w t})``, w > 0.

    Returns ``(|f|^2 - |b|^2) / (|f|^2 + |b|^2)`` with the forward and backward circular
    components ``f = (ux + i uy)/2``, ``b = (ux - i uy)/2``: +1 is a circular orbit turning
    from +x toward +y (the direction of spin), -1 the reverse, 0 a straight line.

    Examples
    --------
    >>> float(whirl_ratio(np.array([1.0]), np.array([-1j]))[0])   # x = cos, y = sin
    1.0
    """
    f = np.abs(ux + 1j * uy) ** 2
    b = np.abs(ux - 1j * uy) ** 2
    total = f + b
    return np.where(total > 0, (f - b) / np.where(total > 0, total, 1.0), 0.0)


def rotor_energy_fraction(M: np.ndarray, shapes: np.ndarray, rotor_dofs: Sequence[int] | None) -> np.ndarray:
    """Each mode's share of kinetic energy in the rotor's DOFs: ``u_R^H M_RR u_R / u^H M u``
    (the symmetric part of ``M``) for every column ``u`` of ``shapes``; 1 when every DOF is
    the rotor's.

    Examples
    --------
    Two unit masses, the rotor's first: a mode moving only the second has none.

    >>> rotor_energy_fraction(np.eye(2), np.array([[1.0, 0.0], [1.0, 1.0]]), [0]).tolist()
    [0.5, 0.0]
    """
    if rotor_dofs is None:
        return np.ones(shapes.shape[1])
    Ms = 0.5 * (M + M.T)
    idx = np.asarray(rotor_dofs)
    total = np.einsum("im,ij,jm->m", shapes.conj(), Ms, shapes).real
    rotor = np.einsum("im,ij,jm->m", shapes[idx].conj(), Ms[np.ix_(idx, idx)], shapes[idx]).real
    return np.clip(np.where(total > 0, rotor / np.where(total > 0, total, 1.0), 1.0), 0.0, 1.0)


def modes_at(model: EigenModel, omega: float, n_modes: int | None = None) -> Modes:
    """Eigenvalues, frequencies, damping ratios, whirl and the rotor's energy share at one speed."""
    M, C, K = model.matrices(omega)
    A = state_matrix(M, C, K)
    lam, vec = np.linalg.eig(A)  # numpy's releases the GIL (scipy's does not): see parallel_map
    keep = lam.imag > -OVERDAMPED_TOL  # one of each conjugate pair, and the real ones
    # a real eigenvalue appears once; drop exact duplicates of conjugates with |Im| < tol
    lam, vec = lam[keep], vec[:, keep]
    wn = np.abs(lam)
    order = np.argsort(wn, kind="stable")
    if n_modes is not None:
        order = order[:n_modes]
    lam, vec, wn = lam[order], vec[:, order], wn[order]
    wd = np.clip(lam.imag, 0.0, None)
    zeta = np.where(wn > 0, -lam.real / np.where(wn > 0, wn, 1.0), 1.0)
    ratio = _whirl_of(model, vec)
    share = rotor_energy_fraction(M, vec[:M.shape[0]], model.rotor_dofs)
    return Modes(lam, wn, wd / (2 * np.pi), zeta, ratio, [whirl_label(w, r) for w, r in zip(wd, ratio)], share)


def whirl_label(damped_frequency: float, ratio: float) -> str:
    """``overdamped``, ``planar``, ``forward`` or ``backward`` (see :func:`whirl_ratio`)."""
    if damped_frequency < OVERDAMPED_TOL:
        return "overdamped"
    if abs(ratio) < PLANAR_TOL:
        return "planar"
    return "forward" if ratio > 0 else "backward"


def mode_shape(model: EigenModel, omega: float, lam: complex) -> np.ndarray:
    """The mode shape of eigenvalue ``lam`` at ``omega``: the null vector of
    ``lam^2 M + lam C + K`` by two steps of inverse iteration (one small complex solve
    each), where a full eigen decomposition would cost a hundred times more."""
    M, C, K = model.matrices(omega)
    Q = lam * lam * M + lam * C + K
    v = np.ones(M.shape[0], dtype=complex)
    for _ in range(2):
        try:
            v = np.linalg.solve(Q, v)
        except np.linalg.LinAlgError:  # exactly singular: the null vector from the SVD
            v = np.linalg.svd(Q)[2][-1].conj()
        v /= np.abs(v).max()
    return v


def _whirl_of(model: EigenModel, vec: np.ndarray) -> np.ndarray:
    if not model.orbit_dofs:
        return np.zeros(vec.shape[1])
    idx = np.asarray(model.orbit_dofs)
    ux, uy = vec[idx[:, 0], :], vec[idx[:, 1], :]  # (nodes, modes)
    amp = np.abs(ux) ** 2 + np.abs(uy) ** 2
    pick = np.argmax(amp, axis=0)
    if model.reference_node is not None:
        ref = model.reference_node
        use_ref = amp[ref] >= 1e-2 * amp.max(axis=0)
        pick = np.where(use_ref, ref, pick)
    cols = np.arange(vec.shape[1])
    return whirl_ratio(ux[pick, cols], uy[pick, cols])


@dataclass
class ThresholdSpeed:
    """Where the largest real part first crosses zero."""

    rpm: float | None
    status: str  # "found", "stable" (over the whole range) or "unstable" (at the lowest speed)

    def summary(self, rpm_min: float, rpm_max: float, running_rpm: float | None = None) -> str:
        """One line; with the machine's ``running_rpm``, the margin to it.

        Examples
        --------
        >>> ThresholdSpeed(2441.0, "found").summary(500, 3000, 880)
        'threshold speed of instability: 2441 rpm, 2.8x the running speed 880 rpm'
        >>> ThresholdSpeed(None, "stable").summary(500, 3000, 880)
        'stable over 500-3000 rpm: no threshold speed in this range (running speed 880 rpm: stable)'
        """
        run = running_rpm if running_rpm else None
        if self.status == "found":
            text = f"threshold speed of instability: {self.rpm:.0f} rpm"
            if run is not None:
                text += f", {self.rpm / run:.1f}x the running speed {run:.0f} rpm"
                if run >= self.rpm:
                    text += ": UNSTABLE at the running speed"
            return text
        if self.status == "stable":
            text = f"stable over {rpm_min:g}-{rpm_max:g} rpm: no threshold speed in this range"
            if run is not None:
                inside = rpm_min <= run <= rpm_max
                text += f" (running speed {run:.0f} rpm" + (": stable)" if inside else ": outside the range)")
            return text
        text = f"already unstable at {rpm_min:g} rpm: the threshold speed lies below the range"
        if run is not None and run >= rpm_min:
            text += f" (running speed {run:.0f} rpm: UNSTABLE)"
        return text


def refine_root(f: Callable[[float], float], a: float, b: float, fa: float, fb: float, xtol: float) -> float:
    """A root of ``f`` in ``[a, b]`` (``fa fb < 0``) to within ``xtol``.

    The grid's linear interpolation is usually within ``xtol`` of the root of these
    smooth curves, so ``f`` is tried first at that guess and one ``xtol`` beyond it on
    the side of the root: a sign change there brackets the root in ``xtol`` at the cost
    of two evaluations (the root is then the secant's within that bracket). Otherwise
    Brent's method runs on the part of ``[a, b]`` that is still known to hold the root.

    Examples
    --------
    >>> round(refine_root(lambda x: x * x - 2.0, 1.0, 2.0, -1.0, 2.0, 1e-6), 6)
    1.414214
    """
    from scipy.optimize import brentq  # lazily: 0.2-0.4 s of every ``rfbi run`` otherwise

    guess = a + (b - a) * fa / (fa - fb)
    if not a < guess < b:
        return brentq(f, a, b, xtol=xtol)
    fg = f(guess)
    if fg == 0.0:
        return guess
    if np.sign(fg) == np.sign(fa):  # the root lies above the guess
        x1 = min(guess + xtol, b)
        f1 = f(x1) if x1 < b else fb
        if np.sign(f1) != np.sign(fg):
            return guess + (x1 - guess) * fg / (fg - f1)
        return brentq(f, x1, b, xtol=xtol) if x1 < b else b
    x1 = max(guess - xtol, a)
    f1 = f(x1) if x1 > a else fa
    if np.sign(f1) != np.sign(fg):
        return x1 + (guess - x1) * f1 / (f1 - fg)
    return brentq(f, a, x1, xtol=xtol) if x1 > a else a


def threshold_speed(model: EigenModel, rpm: np.ndarray, max_real: np.ndarray, xtol: float = 0.5) -> ThresholdSpeed:
    """Locate the first zero crossing of the largest real part by root finding.

    The grid brackets the first sign change; :func:`refine_root` then refines it to
    ``xtol`` rpm (0.5 rpm: the speed is known to 1 rpm).
    """
    if max_real[0] >= 0.0:
        return ThresholdSpeed(None, "unstable")
    above = np.nonzero(max_real >= 0.0)[0]
    if above.size == 0:
        return ThresholdSpeed(None, "stable")
    j = int(above[0])
    root = refine_root(lambda r: max_real_part(model, rpm_to_rad_s(r)), float(rpm[j - 1]), float(rpm[j]),
                       float(max_real[j - 1]), float(max_real[j]), xtol)
    return ThresholdSpeed(float(root), "found")


@dataclass
class CriticalSpeed:
    """A speed where a mode's whirl frequency equals the running speed (the 1X line)."""

    rpm: float
    mode: int
    frequency_hz: float
    whirl: str
    #: The mode's share of kinetic energy in the rotor there (NaN when not known).
    rotor_energy: float = float("nan")

    @property
    def is_rotor(self) -> bool:
        """A critical speed of the rotor (not a building or isolator mode crossing 1X)."""
        return not self.rotor_energy < ROTOR_MODE_ENERGY


#: The mode table's columns (``rfbi eigen --out``, one row per speed and mode; see the README).
MODE_TABLE_COLUMNS = (
    "configuration", "rpm", "mode", "natural_frequency_hz", "natural_frequency_rad_s", "damped_frequency_hz",
    "damping_ratio", "real_part", "imag_part", "whirl", "whirl_ratio", "max_real_part", "one_x_hz",
    "log_decrement", "rotor_energy_fraction",
)
#: What a table must hold to be read back (:meth:`EigenResult.from_frame`); the others read as NaN.
REQUIRED_COLUMNS = ("rpm", "mode", "damped_frequency_hz", "whirl", "max_real_part")
_WHIRL_MARK = {"forward": "F", "backward": "B", "planar": "P", "overdamped": "O"}


@dataclass
class EigenResult:
    """One model's eigen analysis over a speed range: what ``rfbi eigen`` prints and writes.

    :meth:`to_frame` and :meth:`metadata` give the mode table and what its Parquet file
    carries; :meth:`from_frame` reads them back without computing anything again (a table
    without the metadata, a CSV, gets its threshold and critical speeds read off its grid).

    Attributes
    ----------
    rpm : ndarray
        The speeds [rpm], increasing.
    modes : list of Modes
        The modes at every speed.
    max_real : ndarray
        The largest real part of the eigenvalues at every speed [1/s].
    threshold : ThresholdSpeed
    critical_speeds : list of CriticalSpeed
        By speed.
    configuration : str
        The model (``rotor`` or a coupled configuration).
    config : dict or None
        The case's configuration as JSON, carried into the metadata.
    linearisation : str
        How the model's isolators were linearised ("" without a friction isolator).
    """

    rpm: np.ndarray
    modes: list[Modes]
    max_real: np.ndarray
    threshold: ThresholdSpeed
    critical_speeds: list[CriticalSpeed] = field(default_factory=list)
    configuration: str = ""
    config: dict[str, Any] | None = None
    linearisation: str = ""

    # ------------------------------------------------------------------ tables
    def to_frame(self) -> "pd.DataFrame":
        """The mode table: one row per speed and mode, the columns of :data:`MODE_TABLE_COLUMNS`."""
        import pandas as pd

        cols: dict[str, list] = {k: [] for k in MODE_TABLE_COLUMNS[1:]}
        for r, m, mr in zip(self.rpm, self.modes, self.max_real):
            n = len(m.eigenvalues)
            cols["rpm"].extend([r] * n)
            cols["mode"].extend(range(1, n + 1))
            cols["natural_frequency_hz"].extend(m.natural_frequency_rad_s / (2 * np.pi))
            cols["natural_frequency_rad_s"].extend(m.natural_frequency_rad_s)
            cols["damped_frequency_hz"].extend(m.damped_frequency_hz)
            cols["damping_ratio"].extend(m.damping_ratio)
            cols["real_part"].extend(m.eigenvalues.real)
            cols["imag_part"].extend(m.eigenvalues.imag)
            cols["whirl"].extend(m.whirl)
            cols["whirl_ratio"].extend(m.whirl_ratio)
            cols["max_real_part"].extend([mr] * n)
            cols["one_x_hz"].extend([rpm_to_hz(r)] * n)
            cols["log_decrement"].extend(m.log_decrement)
            cols["rotor_energy_fraction"].extend(m.rotor_share)
        frame = pd.DataFrame({k: np.asarray(v) for k, v in cols.items()})
        frame.insert(0, "configuration", self.configuration)
        return frame

    def metadata(self) -> dict[str, Any]:
        """What the Parquet files of the result carry beside the table."""
        thr = self.threshold
        return {
            "package_version": __version__,
            "configuration": self.configuration,
            "threshold_speed_rpm": thr.rpm,
            "threshold_status": thr.status,
            "critical_speeds": [asdict(c) for c in self.critical_speeds],
            "config": self.config,
            "linearisation": self.linearisation,
        }

    @classmethod
    def from_frame(cls, frame: "pd.DataFrame", metadata: Mapping[str, Any] | None = None) -> "EigenResult":
        """The result a mode table (of one configuration) and its metadata hold.

        Parameters
        ----------
        frame : DataFrame
            A mode table (:meth:`to_frame`); it needs the :data:`REQUIRED_COLUMNS`, the
            other columns read as NaN when missing. Rows in any order; the modes of a
            speed numbered 1, 2, ...
        metadata : mapping, optional
            :meth:`metadata`. Without ``threshold_status`` the threshold and the critical
            speeds are read off the table's grid by linear interpolation
            (:func:`threshold_from_table`, :func:`critical_from_table`).

        Raises
        ------
        ValueError
            When the table lacks a required column, has no rows, holds several
            configurations, or numbers the modes of a speed otherwise.
        """
        meta = dict(metadata or {})
        missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
        if missing:
            raise ValueError(f"not an eigen mode table: it lacks the column(s) {', '.join(missing)}")
        if frame.empty:
            raise ValueError("the eigen table has no rows")
        if "configuration" in frame.columns:
            confs = list(dict.fromkeys(frame["configuration"]))
            if len(confs) > 1:
                raise ValueError(f"expected the table of one configuration, got {', '.join(map(str, confs))}")
            configuration = str(confs[0])
        else:
            configuration = str(meta.get("configuration") or "")
        table = frame.sort_values(["rpm", "mode"], kind="stable").reset_index(drop=True)
        speed = table["rpm"].to_numpy(dtype=float)
        starts = np.flatnonzero(np.r_[True, speed[1:] != speed[:-1]])
        ends = np.r_[starts[1:], len(table)]

        def col(name: str) -> np.ndarray:
            return table[name].to_numpy(dtype=float) if name in table.columns else np.full(len(table), np.nan)

        lam = np.empty(len(table), dtype=complex)
        lam.real, lam.imag = col("real_part"), col("imag_part")
        wn, fd, zeta, ratio = col("natural_frequency_rad_s"), col("damped_frequency_hz"), col("damping_ratio"), \
            col("whirl_ratio")
        whirl = [str(w) for w in table["whirl"]]
        share = col("rotor_energy_fraction")
        number = table["mode"].to_numpy()
        modes = []
        for a, b in zip(starts, ends):
            if not np.array_equal(number[a:b], np.arange(1, b - a + 1)):
                raise ValueError(f"expected the modes at {speed[a]:g} rpm numbered 1 to {b - a}")
            modes.append(Modes(lam[a:b], wn[a:b], fd[a:b], zeta[a:b], ratio[a:b], whirl[a:b], share[a:b]))
        rpm, max_real = speed[starts], col("max_real_part")[starts]
        if meta.get("threshold_status"):
            threshold = ThresholdSpeed(meta.get("threshold_speed_rpm"), str(meta["threshold_status"]))
            crit = [CriticalSpeed(c["rpm"], c["mode"], c["frequency_hz"], c["whirl"],
                                  float(c.get("rotor_energy", np.nan)))
                    for c in meta.get("critical_speeds", [])]
        else:
            import pandas as pd

            threshold = ThresholdSpeed(*threshold_from_table(pd.DataFrame({"rpm": rpm, "max_real_part": max_real})))
            crit = [CriticalSpeed(**c) for c in critical_from_table(table)]
        return cls(rpm, modes, max_real, threshold, crit, configuration, meta.get("config"),
                   str(meta.get("linearisation") or ""))

    def campbell_frame(self) -> "pd.DataFrame":
        """One row per speed: every mode's whirl frequency [Hz] and the 1X line."""
        import pandas as pd

        n = min(len(m.eigenvalues) for m in self.modes)
        data: dict[str, np.ndarray] = {"rpm": self.rpm, "one_x_hz": rpm_to_hz(self.rpm)}
        for k in range(n):
            data[f"mode_{k + 1}_hz"] = np.array([m.damped_frequency_hz[k] for m in self.modes])
            data[f"mode_{k + 1}_whirl"] = np.array([m.whirl[k] for m in self.modes])
        data["max_real_part"] = self.max_real
        return pd.DataFrame(data)

    def write_modes(self, path: str | Path) -> Path:
        """Write :meth:`to_frame` (.parquet with :meth:`metadata`, or .csv)."""
        from ..tables import write_table

        return write_table(self.to_frame(), path, self.metadata())

    def write_campbell(self, path: str | Path) -> Path:
        """Write :meth:`campbell_frame` (.parquet with :meth:`metadata`, or .csv)."""
        from ..tables import write_table

        return write_table(self.campbell_frame(), path, self.metadata())

    # ------------------------------------------------------------------ text
    def summary(self) -> str:
        """One line: the configuration, its threshold speed, its margin to the machine's
        running speed (``machine.speed_rpm`` of :attr:`config`, when known) and how friction
        was linearised."""
        running = ((self.config or {}).get("machine") or {}).get("speed_rpm")
        line = f"{self.configuration}: " + self.threshold.summary(float(self.rpm[0]), float(self.rpm[-1]),
                                                                  None if running is None else float(running))
        return line + (f" [isolators linearised: {self.linearisation}]" if self.linearisation else "")

    def text(self, show: int = 6) -> str:
        """A readable table: per speed the largest real part and the lowest modes (F/B)."""
        lines = [f"{'rpm':>7} {'max Re [1/s]':>13}  whirl frequencies [Hz] (F forward, B backward)"]
        for rpm, m, mr in zip(self.rpm, self.modes, self.max_real):
            cells = " ".join(f"{f:8.2f}{_WHIRL_MARK[h]}" for f, h in zip(m.damped_frequency_hz[:show], m.whirl[:show]))
            lines.append(f"{rpm:7.0f} {mr:13.4f}  {cells}")
        rotor = [c for c in self.critical_speeds if c.is_rotor]
        other = [c for c in self.critical_speeds if not c.is_rotor]
        if rotor:
            lines.append("critical speeds (whirl frequency = 1X): " + ", ".join(
                f"{c.rpm:.0f} rpm (mode {c.mode}, {c.whirl})" for c in rotor))
        else:
            lines.append("critical speeds (whirl frequency = 1X): none in the range")
        if other:
            lines.append("building and isolator modes at 1X (not the rotor's critical speeds): " + ", ".join(
                f"{c.rpm:.0f} rpm (mode {c.mode}, {100 * c.rotor_energy:.0f}% of its energy in the rotor)"
                for c in other))
        return "\n".join(lines)


def threshold_from_table(stability: "pd.DataFrame") -> tuple[float | None, str]:
    """The first zero crossing of ``max_real_part`` against ``rpm`` (linear on the grid): the
    threshold speed of a table that does not carry the root-found one.

    Examples
    --------
    >>> import pandas as pd
    >>> threshold_from_table(pd.DataFrame({"rpm": [1000.0, 2000.0], "max_real_part": [-1.0, 1.0]}))
    (1500.0, 'found')
    """
    r = stability["rpm"].to_numpy(dtype=float)
    m = stability["max_real_part"].to_numpy(dtype=float)
    if m[0] >= 0:
        return None, "unstable"
    above = np.nonzero(m >= 0)[0]
    if above.size == 0:
        return None, "stable"
    j = int(above[0])
    return float(r[j - 1] + (r[j] - r[j - 1]) * (-m[j - 1]) / (m[j] - m[j - 1])), "found"


def critical_from_table(modes: "pd.DataFrame") -> list[dict[str, Any]]:
    """Crossings of each mode's whirl frequency with rpm/60 (linear on the grid): the critical
    speeds of a table that does not carry the root-found ones."""
    out = []
    for k, rows in modes.groupby("mode", sort=True):
        rows = rows.sort_values("rpm")
        r = rows["rpm"].to_numpy(dtype=float)
        f = rows["damped_frequency_hz"].to_numpy(dtype=float)
        g = f - rpm_to_hz(r)
        for j in range(len(g) - 1):
            if f[j] <= 0 or f[j + 1] <= 0 or g[j + 1] == 0 or (g[j] != 0 and g[j] * g[j + 1] > 0):
                continue  # no crossing in [r_j, r_j+1) (a zero on the grid counts once, at its own point)
            root = r[j] + (r[j + 1] - r[j]) * g[j] / (g[j] - g[j + 1])
            share = rows["rotor_energy_fraction"].iloc[j] if "rotor_energy_fraction" in rows.columns else np.nan
            out.append({"rpm": float(root), "mode": int(k), "frequency_hz": float(rpm_to_hz(root)),
                        "whirl": str(rows["whirl"].iloc[j]), "rotor_energy": float(share)})
    return sorted(out, key=lambda c: c["rpm"])

def critical_speeds(model: EigenModel, rpm: np.ndarray, modes: list[Modes], n_modes: int | None,
                    jobs: int = 1) -> list[CriticalSpeed]:
    """Crossings of each mode's whirl frequency with the 1X line, refined by root finding.

    Modes are followed by their rank in natural frequency; where a bracket fails to hold
    under refinement (two modes swap rank), the grid's linear interpolation is used. The
    crossings are refined independently, on ``jobs`` threads.
    """
    brackets: list[tuple[int, int, float, float]] = []  # (mode rank, grid index, gap at j, at j + 1)
    n = min(len(m.eigenvalues) for m in modes)
    for k in range(n):
        f = np.array([m.damped_frequency_hz[k] for m in modes])
        g = f - rpm_to_hz(rpm)
        for j in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]:
            if f[j] > 0 and f[j + 1] > 0:
                brackets.append((k, int(j), float(g[j]), float(g[j + 1])))

    def refine(item: tuple[int, int, float, float]) -> CriticalSpeed:
        k, j, ga, gb = item

        seen: dict[float, complex] = {}  # speed -> the rank-k eigenvalue there

        def gap(r: float) -> float:
            seen[r] = _ranked_eigenvalues(model, rpm_to_rad_s(r))[k]
            return seen[r].imag / (2 * np.pi) - rpm_to_hz(r)

        a, b = float(rpm[j]), float(rpm[j + 1])
        try:
            root = refine_root(gap, a, b, ga, gb, 0.5)
        except ValueError:  # the rank-k mode changed between the grid and the refinement
            root = a + (b - a) * ga / (ga - gb)
        if seen:  # the whirl of the mode at the evaluated speed nearest the root (within 0.5 rpm)
            r_near = min(seen, key=lambda r: abs(r - root))
            lam = seen[r_near]
            shape = mode_shape(model, rpm_to_rad_s(r_near), lam)[:, None]
            ratio = _whirl_of(model, shape)[0]
            whirl = whirl_label(max(lam.imag, 0.0), ratio)
            share = float(rotor_energy_fraction(model.matrices(rpm_to_rad_s(r_near))[0], shape, model.rotor_dofs)[0])
        else:
            at = modes_at(model, rpm_to_rad_s(root), n_modes)
            whirl, share = at.whirl[k], float(at.rotor_share[k])
        return CriticalSpeed(float(root), k + 1, float(rpm_to_hz(root)), whirl, share)

    return sorted(parallel_map(refine, brackets, jobs), key=lambda c: c.rpm)


def analyse(model: EigenModel, rpm: Sequence[float], n_modes: int | None = None,
            jobs: int | None = None) -> EigenResult:
    """Modes at every speed, the threshold speed, and the critical speeds.

    Parameters
    ----------
    model : EigenModel
    rpm : sequence of float
        Speeds [rpm], increasing, all > 0.
    n_modes : int, optional
        Keep the lowest ``n_modes`` modes per speed (all when None).
    jobs : int, optional
        Threads for the speeds and the root searches (default: every core this process
        may use). The results are the same for any value.

    Examples
    --------
    A single-disk Jeffcott-like rotor on two stiff linear bearings:

    >>> from rfbi_cli.model.rotor import Rotor, ShaftElement, Disk, LinearBearing
    >>> els = tuple(ShaftElement(0.25, 0.05, 0.0, 2.1e11, 7800.0) for _ in range(4))
    >>> bs = (LinearBearing(0, kxx=1e9, kyy=1e9, cxx=1e3, cyy=1e3),
    ...       LinearBearing(4, kxx=1e9, kyy=1e9, cxx=1e3, cyy=1e3))
    >>> rotor = Rotor(els, (Disk(2, 20.0, 0.1, 0.2),), bs)
    >>> res = analyse(rotor_model(rotor), [1000.0, 2000.0], n_modes=4)
    >>> res.threshold.status
    'stable'
    """
    rpm = np.asarray(rpm, dtype=float)
    jobs = default_jobs() if jobs is None else max(1, int(jobs))
    modes = parallel_map(lambda r: modes_at(model, rpm_to_rad_s(r), n_modes), rpm, jobs)
    max_real = np.array([m.max_real for m in modes])
    if jobs > 1 and len(rpm) > 1:  # the threshold search beside the critical speeds' refinement
        with ThreadPoolExecutor(max_workers=1) as pool:
            pending = pool.submit(threshold_speed, model, rpm, max_real)
            crit = critical_speeds(model, rpm, modes, n_modes, jobs)
            thr = pending.result()
    else:
        thr = threshold_speed(model, rpm, max_real)
        crit = critical_speeds(model, rpm, modes, n_modes) if len(rpm) > 1 else []
    return EigenResult(rpm, modes, max_real, thr, crit, model.configuration, linearisation=model.linearisation)


def rotor_model(rotor) -> EigenModel:  # noqa: ANN001 - avoid importing rotor here
    """The rotor on a rigid base (configuration ``rotor``) as an :class:`EigenModel`."""
    from .rotor import UX, UY, dof

    orbit = [(dof(i, UX), dof(i, UY)) for i in range(rotor.n_nodes)]
    return EigenModel(rotor.matrices, orbit, rotor.disk_node, "rotor")
