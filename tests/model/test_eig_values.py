"""eig_values.eig_eigenvalues: numpy.linalg.eig's eigenvalues bit for bit, through numpy's
own LAPACK without the eigenvectors (the rows' linear stability is computed with it)."""

from __future__ import annotations

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.config import load_config
from rfbi_cli.model import eig_values
from rfbi_cli.model.eig_values import eig_eigenvalues
from rfbi_cli.model.eigen import state_matrix
from rfbi_cli.model.isolators import LINEARISATIONS
from rfbi_cli.model.system import CONFIGURATIONS, assemble, linearised_matrices
from rfbi_cli.threads import one_blas_thread
from rfbi_cli.units import rpm_to_rad_s

from .test_isolator_types import TYPE_SETS, both


@pytest.fixture(autouse=True)
def _one_blas_thread():
    with one_blas_thread():
        yield


def same_bits(got: np.ndarray, want: np.ndarray) -> bool:
    return got.dtype == want.dtype and got.shape == want.shape and got.tobytes() == want.tobytes()


def coupled_state_matrices():
    """The linearised state matrices of the friction study's range (both ends of T_s and mu,
    the speed, a soft shaft that is unstable) and of every isolator type, every configuration
    and linearisation: 130 x 130 and smaller."""
    sets = [[f"building.period={ts}", f"isolators.machine.mu={mu}", f"isolators.building.mu={mu}"]
            for ts in (0.1, 1.0, 2.0) for mu in (0.01, 0.2)]
    sets += [["machine.speed_rpm=2300", "machine.shaft.ei_scale=0.01"], ["isolators.machine.mu=0"]]
    sets += [both(k, v) for k, v in TYPE_SETS.items()]
    for s in sets:
        cfg = load_config(sets=s)
        parts, omega = build_parts(cfg), rpm_to_rad_s(cfg.machine.speed_rpm)
        for conf in CONFIGURATIONS:
            full = assemble(parts, conf, omega)
            for lin in LINEARISATIONS:
                yield state_matrix(*linearised_matrices(full, lin))


def other_matrices():
    """Dense nonsymmetric matrices of every size up to past LAPACK's small-matrix crossover
    (75), symmetric ones (real eigenvalues), badly scaled ones (balancing scales them), block
    triangular ones (balancing isolates eigenvalues), a defective one, zeros, signed zeros."""
    rng = np.random.default_rng(12)
    for n in (1, 2, 3, 5, 10, 40, 74, 75, 76, 100, 129, 130, 131, 200):
        a = rng.standard_normal((n, n))
        yield a
        yield a + a.T
        d = 10.0 ** rng.uniform(-6, 6, n)
        yield (d[:, None] * a) / d[None, :]
        t = np.triu(a)
        t[: n // 2, : n // 2] = a[: n // 2, : n // 2]
        yield t
    yield np.array([[1.0, 1.0], [0.0, 1.0]])
    yield np.zeros((4, 4))
    # eigenvalues with a real part of -0.0 (a complex pair, a real one beside a pair): eig's signed zeros
    yield np.array([[-0.0, -1.0], [1.0, -0.0]])
    yield np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -0.0]])


@pytest.mark.parametrize("matrices", [coupled_state_matrices, other_matrices])
def test_the_eigenvalues_are_eigs_bit_for_bit(matrices):
    count = 0
    for a in matrices():
        want = np.linalg.eig(a).eigenvalues
        assert same_bits(eig_eigenvalues(a), want)
        count += 1
    assert count > 50
    # and numpy's own LAPACK did it, not a fall back to eig (numpy's wheels carry it)
    if eig_values._find() is not None:
        assert isinstance(eig_values._STATE, eig_values._Lapack)


def test_what_dgeev_would_scale_or_refuse_is_eigs_own(monkeypatch):
    """A matrix whose norm dgeev scales, or of another type than float64, is eig's computation;
    a non-finite one raises as eig does."""
    a = np.random.default_rng(1).standard_normal((6, 6))
    called = []
    monkeypatch.setattr(eig_values._Lapack, "eigenvalues", lambda self, m: called.append(m) or None)
    for m in (a * 1e-150, a * 1e150, a.astype(np.float32), np.arange(9).reshape(3, 3)):
        assert same_bits(eig_eigenvalues(m), np.linalg.eig(m).eigenvalues)
    bad = a.copy()
    bad[0, 0] = np.nan
    with pytest.raises(np.linalg.LinAlgError):
        eig_eigenvalues(bad)
    assert called == []


def test_a_library_that_disagrees_with_eig_is_not_used(monkeypatch):
    """The first matrix of a process is checked against eig: a library that gives other
    numbers (here, the last bit of one eigenvalue) is dropped, and every value is eig's."""
    monkeypatch.setattr(eig_values, "_STATE", None)
    real = eig_values._Lapack.eigenvalues

    def off(self, m):
        w = real(self, m)
        return None if w is None else np.nextafter(w.real, np.inf) + 1j * w.imag

    monkeypatch.setattr(eig_values._Lapack, "eigenvalues", off)
    rng = np.random.default_rng(3)
    for n in (8, 30):
        a = rng.standard_normal((n, n))
        assert same_bits(eig_eigenvalues(a), np.linalg.eig(a).eigenvalues)
    assert eig_values._STATE is False
