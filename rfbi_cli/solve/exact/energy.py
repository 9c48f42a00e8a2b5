"""The energy account of an exact run (docs/model.md): its terms integrated per segment."""

from __future__ import annotations

import numpy as np

from ...units import G
from .segment import Segment, State

class EnergyAccount:
    """The energy balance of a run, integrated exactly enough to check the solver.

    Multiplying the equations by ``z'^T`` and integrating:
    ``E_input = E_kinetic + E_strain + E_damping + E_friction + E_circulatory`` with
    ``E_input = -int z'^T (P_x x_g'' + P_y y_g'') dt`` (relative formulation),
    ``E_kinetic = z'^T M z' / 2``, ``E_strain = z^T K_sym z / 2``,
    ``E_damping = int z'^T C_sym z' dt``, ``E_friction = int sum_j s_j' F_j dt`` and
    ``E_circulatory = int z'^T K_skew z dt``, the work of the bearings' cross-coupled
    forces (the gyroscopic forces, skew in z', do none). Each phase segment is integrated
    by 4-point Gauss-Legendre quadrature on every sub-interval of the sub-grid.
    """

    NODES, WEIGHTS = np.polynomial.legendre.leggauss(4)
    active = True

    def __init__(self, system):
        self.sys = system
        self.Ksym = 0.5 * (system.K + system.K.T)
        self.Kskew = 0.5 * (system.K - system.K.T)
        self.Csym = 0.5 * (system.C + system.C.T)
        self.terms = {"input": 0.0, "damping": 0.0, "friction": 0.0, "circulatory": 0.0}

    def add(self, seg: Segment, z_template: np.ndarray, tau: np.ndarray, end: float | None = None) -> None:
        """Integrate the power terms over a segment's samples ``tau`` (segment times; up to
        ``end`` where an event cuts the segment short)."""
        if end is None:
            edges = np.concatenate([[0.0], tau])
        else:
            edges = np.concatenate([[0.0], tau[tau < end], [end]])
        m, eta0, b0, b1, u0, slope = seg.m, seg.eta0, seg.b0, seg.b1, seg.u0, seg.slope
        edges = np.unique(edges)
        if len(edges) < 2:
            return
        a, b = edges[:-1], edges[1:]
        half = 0.5 * (b - a)
        taus = (0.5 * (a + b))[:, None] + half[:, None] * self.NODES[None, :]
        w = (half[:, None] * self.WEIGHTS[None, :]).ravel()
        taus = taus.ravel()
        eta = m.eta_at(eta0, b0, b1, taus)
        x = (m.V @ eta).real
        n = len(m.positions)
        U = u0[:, None] + slope[:, None] * taus[None, :]
        sys = self.sys
        N = sys.n
        z = np.repeat(z_template[:, None], len(taus), axis=1)
        v = np.zeros((N, len(taus)))
        acc = np.zeros((N, len(taus)))
        z[m.positions] = x[:n]
        v[m.free] = x[n:]
        if len(m.integ):  # their values (no force depends on them: for the record)
            z[m.integ] += m.drift(eta0, b0, b1, taus)
        acc[m.free] = m.Ax @ x + m.Au @ U
        p_in = -(sys.Px @ v) * U[0] - (sys.Py @ v) * U[1]
        p_damp = np.sum(v * (self.Csym @ v), axis=0)
        p_circ = np.sum(v * (self.Kskew @ z), axis=0)
        p_fric = np.zeros(len(taus))
        for j, ph, iso in zip(sys.isolator_dofs, m.key, sys.isolators):
            normal = iso.carried_mass * (G + U[1]) + sys.normal @ acc
            rate = v[j]
            if iso.moves_internal(ph):  # a plate moving in series: its damper works on s' - p', its friction on p'
                rate = v[j] - acc[sys.layout.internal_dof(iso.name)]  # p' = s' - e', e = v_w
                p_damp += iso.damping * ((v[j] - rate) ** 2 - v[j] ** 2)
            power = iso.dissipated_power(ph, rate, normal)
            if power is not None:
                p_fric += power
        self.terms["input"] += float(w @ p_in)
        self.terms["damping"] += float(w @ p_damp)
        self.terms["circulatory"] += float(w @ p_circ)
        self.terms["friction"] += float(w @ p_fric)

    def balance(self, st: "State") -> dict[str, float]:
        out = dict(self.terms)
        out["kinetic"] = float(0.5 * st.v @ self.sys.M @ st.v)
        out["strain"] = float(0.5 * st.z @ self.Ksym @ st.z)
        out["residual"] = out["input"] - (out["kinetic"] + out["strain"] + out["damping"] + out["friction"] + out["circulatory"])
        return out



class NoEnergy:
    """The energy account of a run that keeps none: adds nothing, balances to None."""

    active = False

    def add(self, seg: Segment, z_template: np.ndarray, tau: np.ndarray, end: float | None = None) -> None:
        pass

    def balance(self, st: State) -> None:
        return None
