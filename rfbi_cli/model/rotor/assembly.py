"""Assembly of the rotor's global matrices (docs/model.md section 2, paper Eq. 14).

DOF map: node ``i`` (0-based, along +z) owns global DOFs ``4 i + (0, 1, 2, 3)`` =
``[ux, uy, tx, ty]``; ``n_dof = 4 (n_elements + 1)``. Coordinates are relative to the
machine's rigid base (its mat). The matrices are dense: at 60 DOF dense LAPACK beats
any sparse format, and every consumer (eigen, the coupled system) works densely.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .bearings import Bearing
from .disk import Disk
from .shaft import ShaftElement

UX, UY, TX, TY = 0, 1, 2, 3


def dof(node: int, component: int) -> int:
    """Global index of ``component`` (UX, UY, TX or TY) at ``node``.

    Examples
    --------
    >>> dof(7, UX), dof(7, TY)
    (28, 31)
    """
    return 4 * node + component


def _read_only(a: np.ndarray) -> np.ndarray:
    """``a``, no longer writeable: a rotor's cached matrices are shared by every system built
    on it (a sweep's worker keeps its rotors across cases), so none may change them."""
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class Rotor:
    """A flexible rotor: shaft elements in series, rigid disks, bearings.

    Parameters
    ----------
    elements : tuple of ShaftElement
        Element ``e`` joins nodes ``e`` and ``e + 1``.
    disks : tuple of Disk
    bearings : tuple of Bearing
    bearing_stiffness_scale, bearing_damping_scale : float
        Factors on every bearing's K and C (the paper's K/100 and C/3 studies).

    Examples
    --------
    >>> from rfbi_cli.model.rotor import LinearBearing
    >>> els = tuple(ShaftElement(0.25, 0.05, 0.0, 2.1e11, 7800.0) for _ in range(4))
    >>> r = Rotor(els, (), (LinearBearing(0, kxx=1e9, kyy=1e9), LinearBearing(4, kxx=1e9, kyy=1e9)))
    >>> r.n_dof, round(r.mass, 2)
    (20, 15.32)
    """

    elements: tuple[ShaftElement, ...]
    disks: tuple[Disk, ...] = ()
    bearings: tuple[Bearing, ...] = ()
    bearing_stiffness_scale: float = 1.0
    bearing_damping_scale: float = 1.0

    @property
    def n_nodes(self) -> int:
        return len(self.elements) + 1

    @property
    def n_dof(self) -> int:
        return 4 * self.n_nodes

    @cached_property
    def node_z(self) -> np.ndarray:
        """Axial position of every node [m], node 0 at z = 0."""
        return _read_only(np.concatenate([[0.0], np.cumsum([e.length for e in self.elements])]))

    def _assemble(self, per_element: str, per_disk: str | None) -> np.ndarray:
        out = np.zeros((self.n_dof, self.n_dof))
        for e, el in enumerate(self.elements):
            out[4 * e : 4 * e + 8, 4 * e : 4 * e + 8] += getattr(el, per_element)()
        if per_disk is not None:
            for d in self.disks:
                out[4 * d.node : 4 * d.node + 4, 4 * d.node : 4 * d.node + 4] += getattr(d, per_disk)()
        return out

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """M^R [kg, kg m, kg m^2], symmetric positive definite."""
        return _read_only(self._assemble("mass_matrix", "mass_matrix"))

    @cached_property
    def gyroscopic(self) -> np.ndarray:
        """G, skew-symmetric, per unit spin speed: the damping-like term is Omega G."""
        return _read_only(self._assemble("gyroscopic", "gyroscopic"))

    @cached_property
    def shaft_stiffness(self) -> np.ndarray:
        """K_shaft [N/m, N, N m], symmetric positive semidefinite (rigid-body modes free)."""
        return _read_only(self._assemble("stiffness", None))

    def bearing_matrices(self, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """K_b and C_b of every bearing at ``omega`` [rad/s], scaled, as n_dof x n_dof."""
        K = np.zeros((self.n_dof, self.n_dof))
        C = np.zeros((self.n_dof, self.n_dof))
        for b in self.bearings:
            kb, cb = b.coefficients(omega)
            i = [dof(b.node, UX), dof(b.node, UY)]
            K[np.ix_(i, i)] += self.bearing_stiffness_scale * kb
            C[np.ix_(i, i)] += self.bearing_damping_scale * cb
        return K, C

    def matrices(self, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M^R, C^R, K^R)`` at spin speed ``omega`` [rad/s]: C^R = Omega G + C_b, K^R = K_shaft + K_b."""
        kb, cb = self.bearing_matrices(omega)
        return self.mass_matrix, omega * self.gyroscopic + cb, self.shaft_stiffness + kb

    @cached_property
    def r_x(self) -> np.ndarray:
        """Rigid translation along x: 1 on every ux DOF."""
        r = np.zeros(self.n_dof)
        r[UX::4] = 1.0
        return _read_only(r)

    @cached_property
    def r_y(self) -> np.ndarray:
        """Rigid translation along y: 1 on every uy DOF."""
        r = np.zeros(self.n_dof)
        r[UY::4] = 1.0
        return _read_only(r)

    @property
    def mass(self) -> float:
        """The rotor's mass m_R = r_x^T M^R r_x [kg]."""
        return float(self.r_x @ self.mass_matrix @ self.r_x)

    @property
    def disk_node(self) -> int | None:
        """Node of the heaviest disk (where the disk response is reported), if any."""
        if not self.disks:
            return None
        return max(self.disks, key=lambda d: d.mass).node
