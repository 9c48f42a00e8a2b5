"""A reduced rotor basis: component mode synthesis with a fixed interface (docs/model.md section 8).

The rotor's coordinates q are measured relative to its mat, so the mat is a fixed
interface and the rotor's own modes relative to it are the natural reduction basis. With

    q = Phi eta,

Phi (n_dof x m) spans

1. the k lowest undamped modes of ``(K_s, M^R)``, ``K_s = (K^R + K^R^T) / 2`` the symmetric
   part of the rotor's stiffness at the running speed (shaft and bearings): ``K_s phi = w^2 M^R phi``;
2. the static correction, the rotor's static responses to the two base-acceleration loads,
   ``K^R^-1 M^R r_x`` and ``K^R^-1 M^R r_y`` (the full, non-symmetric K^R): a base
   acceleration that changes slowly is then represented exactly, however few modes are kept;
3. the rigid translations r_x and r_y, so that the rotor's absolute acceleration stays
   continuous at a friction jump of its mat, as in the full model;

M-orthonormalised (``Phi^T M^R Phi = I``), vectors that depend on the ones before them dropped.
The coupled system is projected as a whole with ``R = blkdiag(I, Phi)`` (identity on the
isolator and building coordinates): ``M_r = R^T M_z R``, ``C_r = R^T C_z R``, ``K_r = R^T K_z R``
(the gyroscopic and cross-coupled bearing terms projected as they are, not symmetrised),
``P_r = R^T P``, ``n_r = R^T n`` and every output row ``o -> o R``. The reduced system is a
:class:`~rfbi_cli.model.system.CoupledSystem` in the coordinates ``[s_s, u, s_R, eta]``: the
isolator coordinates keep their indices, so the integrators run on it unchanged.

What is neglected: the modes above the k-th, except for their quasi-static share of the
base-acceleration response (which the static correction carries); their dynamic response
(resonant amplification, ringing after a stick-slip event) is lost.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg as sla

from .system import CoupledSystem, Layout, Output

#: A vector whose M-norm falls below this fraction of its own after the projection on the
#: vectors before it depends on them, and is dropped.
DEPENDENT = 1e-11


def m_orthonormalise(vectors: np.ndarray, M: np.ndarray, tol: float = DEPENDENT) -> np.ndarray:
    """An M-orthonormal basis of the span of the columns of ``vectors``, in their order.

    Gram-Schmidt in the inner product ``<a, b> = a^T M b``, each vector orthogonalised
    twice against those kept before it ("twice is enough"); a column whose remainder has
    ``||v||_M < tol ||v_0||_M`` depends on the earlier ones and is dropped.

    Parameters
    ----------
    vectors : (n, m) array
    M : (n, n) symmetric positive definite array
    tol : float

    Returns
    -------
    (n, r) array with ``Q^T M Q = I``, r <= m.

    Examples
    --------
    >>> Q = m_orthonormalise(np.array([[1.0, 2.0], [0.0, 0.0]]), np.diag([2.0, 1.0]))
    >>> Q.shape, float(Q[0, 0] ** 2 * 2)
    ((2, 1), 1.0)
    """
    kept: list[np.ndarray] = []
    for v0 in vectors.T:
        norm0 = np.sqrt(max(float(v0 @ M @ v0), 0.0))
        if norm0 == 0.0:
            continue
        v = v0.copy()
        if kept:
            Q = np.column_stack(kept)
            for _ in range(2):
                v = v - Q @ (Q.T @ (M @ v))
        norm = np.sqrt(max(float(v @ M @ v), 0.0))
        if norm > tol * norm0:
            kept.append(v / norm)
    return np.column_stack(kept) if kept else np.zeros((vectors.shape[0], 0))


@dataclass(frozen=True)
class RotorBasis:
    """The rotor's reduction basis at one speed.

    Attributes
    ----------
    Phi : (n_dof, m) array
        M^R-orthonormal columns: the modes, then what the static correction and the rigid
        translations add to their span.
    modes : int
        k, the undamped modes asked for.
    frequencies : (k,) array
        Their undamped frequencies sqrt(w^2) / (2 pi) [Hz] (negative for a negative w^2:
        a symmetric stiffness part that is not positive definite).
    """

    Phi: np.ndarray
    modes: int
    frequencies: np.ndarray

    @property
    def size(self) -> int:
        """m, the number of rotor coordinates eta."""
        return self.Phi.shape[1]


def rotor_basis(M: np.ndarray, K: np.ndarray, r_x: np.ndarray, r_y: np.ndarray, modes: int) -> RotorBasis:
    """The component-mode basis of a rotor with mass ``M`` = M^R and stiffness ``K`` = K^R(Omega).

    Columns, before M-orthonormalisation (:func:`m_orthonormalise`): the ``modes`` lowest
    eigenvectors of ``K_s phi = w^2 M phi``, ``K_s = (K + K^T) / 2``; the static corrections
    ``K^-1 M r_x`` and ``K^-1 M r_y`` (a least-squares solution when K is singular: a
    rotor without bearing stiffness, whose rigid motion the translations carry); ``r_x``, ``r_y``.

    Parameters
    ----------
    M, K : (n, n) arrays
        The rotor's mass (symmetric positive definite) and stiffness at the running speed.
    r_x, r_y : (n,) arrays
        The rigid translations (1 on every ux, resp. uy DOF).
    modes : int
        k, 1 <= k <= n.

    Examples
    --------
    One mode of three; the static correction of ``r_x = e_2`` is ``e_2 / 4``, parallel to it
    (``r_x`` is dropped as dependent), and ``r_y = 0`` adds nothing:

    >>> M, K = np.eye(3), np.diag([1.0, 4.0, 9.0])
    >>> b = rotor_basis(M, K, np.array([0.0, 1.0, 0.0]), np.zeros(3), 1)
    >>> b.size, np.round(b.frequencies * 2 * np.pi, 6).tolist()
    (2, [1.0])
    """
    n = M.shape[0]
    if not 1 <= modes <= n:
        raise ValueError(f"modes must be between 1 and {n}, got {modes}")
    Ks = 0.5 * (K + K.T)
    w2, vecs = sla.eigh(Ks, M, subset_by_index=[0, modes - 1])
    loads = M @ np.column_stack([r_x, r_y])
    static = np.linalg.lstsq(K, loads, rcond=None)[0]
    Phi = m_orthonormalise(np.column_stack([vecs, static, r_x, r_y]), M)
    freq = np.sign(w2) * np.sqrt(np.abs(w2)) / (2.0 * np.pi)
    return RotorBasis(Phi, modes, freq)


def projection(layout: Layout, Phi: np.ndarray) -> np.ndarray:
    """``R = blkdiag(I, Phi)``: ``z = R z_r`` from the reduced coordinates ``[s_s, u, s_R, eta]``.

    The rotor's coordinates are the last of z (:class:`~rfbi_cli.model.system.Layout`).
    """
    n_other = layout.n - layout.n_q
    R = np.zeros((layout.n, n_other + Phi.shape[1]))
    R[:n_other, :n_other] = np.eye(n_other)
    R[n_other:, n_other:] = Phi
    return R


@dataclass
class ReducedSystem(CoupledSystem):
    """A coupled system in the reduced coordinates ``z_r = [s_s, u, s_R, eta]``, ``z = R z_r``.

    Everything an integrator reads has its usual meaning, in z_r: ``M``, ``C``, ``K``,
    ``Px``, ``Py``, ``normal``, the isolator DOFs (the same indices as in the full system),
    and :attr:`outputs`, the full system's output rows times R. ``layout.q`` indexes eta.
    """

    R: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    full_outputs: list = field(default_factory=list, repr=False)
    basis: RotorBasis | None = field(default=None, repr=False)

    @cached_property
    def outputs(self) -> list[Output]:
        """The full system's channels, each row ``o`` (z, z', z'') mapped to ``o R``."""
        R = self.R
        return [Output(o.name, o.z @ R, o.v @ R, o.a @ R, o.u.copy(), o.refine) for o in self.full_outputs]


def reduce_system(system: CoupledSystem, basis: RotorBasis) -> ReducedSystem:
    """Project the coupled system ``system`` on ``R = blkdiag(I, basis.Phi)`` (module docstring).

    ``M_r = R^T M R``, ``C_r = R^T C R``, ``K_r = R^T K R``, ``P_r = R^T P``, ``n_r = R^T n``,
    ``T_r = T R`` (absolute velocities of the bodies), outputs ``o R``.
    """
    lay = system.layout
    if system.parts.rotor is None or lay.n_q != basis.Phi.shape[0]:
        raise ValueError("the basis does not belong to this system's rotor")
    R = projection(lay, basis.Phi)
    red = Layout(lay.storeys, basis.size, lay.internal)
    return ReducedSystem(
        system.parts, system.configuration, system.omega, red,
        system.T @ R, R.T @ system.M @ R, R.T @ system.C @ R, R.T @ system.K @ R,
        R.T @ system.Px, R.T @ system.Py, R.T @ system.normal,
        system.isolator_dofs, system.isolators, system.locked,
        R=R, full_outputs=system.outputs, basis=basis,
    )
