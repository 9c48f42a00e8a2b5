"""The eigenvalues ``numpy.linalg.eig`` returns, bit for bit, without its eigenvectors.

numpy's ``eig`` of a real matrix is LAPACK's ``dgeev`` asking for right eigenvectors:
balance (``dgebal``, permute and scale), reduce to Hessenberg form (``dgehrd``), form the
orthogonal factor (``dorghr``), the Schur form with its vectors (``dhseqr``, ``JOB = 'S'``,
``COMPZ = 'V'``), then the eigenvectors from it (``dtrevc3``) and back (``dgebak``). The
eigenvalues are the Schur form's diagonal: the QR iteration's arithmetic on the Hessenberg
matrix does not depend on whether the Schur vectors are accumulated beside it (they are
only updated by the same rotations), so ``dgebal``, ``dgehrd`` and ``dhseqr('S', 'N')``,
called on the same library with the workspaces ``dgeev`` hands them, give the same numbers
for about 70% of the cost (3.6 ms instead of 5.2 at 130 x 130, one thread). Not the
eigenvalues-only path (``eigvals``, ``dhseqr('E', 'N')``): without the whole Schur form
the iteration updates less of the matrix in its blocked steps and rounds differently
(up to 5e-7 relative in an ill-conditioned eigenvalue).

The library is numpy's own (its wheels' ``scipy_openblas64``, called through ``ctypes``).
Where it cannot be found, or the first matrix of a process does not give ``eig``'s
eigenvalues bit for bit, or a matrix needs what ``dgeev`` does besides (non-finite
entries, a norm that ``dgeev`` would scale, a QR iteration that fails), the values are
``numpy.linalg.eig``'s own: :func:`eig_eigenvalues` is ``numpy.linalg.eig(a).eigenvalues``
whatever happens, only faster where it can be.
"""

from __future__ import annotations

import ctypes
import glob
import os
import threading

import numpy as np

#: The LAPACK symbols' names in numpy's wheels (``scipy_openblas64``: 64-bit integers).
_PREFIX, _SUFFIX = "scipy_", "64_"
#: ``dgeev`` scales a matrix whose largest entry is outside [SMALL, 1 / SMALL]
#: (``sqrt(safe minimum) / precision``); such a matrix goes to ``eig``.
_SMALL = np.sqrt(np.finfo(float).tiny) / (np.finfo(float).eps / 2)


class _Lapack:
    """numpy's ``dgeev``, ``dgebal``, ``dgehrd`` and ``dhseqr``."""

    def __init__(self, lib: ctypes.CDLL):
        self.geev, self.gebal, self.gehrd, self.hseqr = (
            getattr(lib, f"{_PREFIX}{name}_{_SUFFIX}") for name in ("dgeev", "dgebal", "dgehrd", "dhseqr"))
        for f in (self.geev, self.gebal, self.gehrd, self.hseqr):
            f.restype = None
        self._lwork: dict[int, int] = {}

    def lwork(self, n: int) -> int:
        """The workspace numpy gives ``dgeev`` (its optimal one, from a workspace query)."""
        if n not in self._lwork:
            ref, i = ctypes.byref, ctypes.c_int64
            one = np.zeros(1)
            work, info = np.zeros(1), i(0)
            self.geev(b"N", b"V", ref(i(n)), _ptr(one), ref(i(n)), _ptr(one), _ptr(one), _ptr(one), ref(i(1)),
                      _ptr(one), ref(i(n)), _ptr(work), ref(i(-1)), ref(info), ctypes.c_size_t(1), ctypes.c_size_t(1))
            self._lwork[n] = int(work[0])
        return self._lwork[n]

    def eigenvalues(self, a: np.ndarray) -> np.ndarray | None:
        """``dgeev``'s eigenvalues of ``a`` as numpy returns them; None when ``dhseqr`` fails."""
        ref, i = ctypes.byref, ctypes.c_int64
        n = a.shape[0]
        h = np.array(a, dtype=float, order="F")
        lwork = self.lwork(n)
        work = np.empty(max(lwork, 1))
        scale, tau, wr, wi = np.empty(n), np.empty(max(n - 1, 1)), np.empty(n), np.empty(n)
        ilo, ihi, info, nn = i(0), i(0), i(0), ref(i(n))
        self.gebal(b"B", nn, _ptr(h), nn, ref(ilo), ref(ihi), _ptr(scale), ref(info), ctypes.c_size_t(1))
        # dgeev: the balancing's scale in WORK(1:N), tau in WORK(N+1:2N), dgehrd's work after them
        self.gehrd(nn, ref(ilo), ref(ihi), _ptr(h), nn, _ptr(tau), _ptr(work), ref(i(lwork - 2 * n)), ref(info))
        # dgeev's dhseqr: JOB 'S', its workspace after tau (LWORK - N); no Schur vectors here
        self.hseqr(b"S", b"N", nn, ref(ilo), ref(ihi), _ptr(h), nn, _ptr(wr), _ptr(wi), _ptr(work), ref(i(1)),
                   _ptr(work), ref(i(lwork - n)), ref(info), ctypes.c_size_t(1), ctypes.c_size_t(1))
        if info.value != 0:
            return None
        if not wi.any():  # numpy's eig: real eigenvalues as a real array
            return wr
        w = np.empty(n, dtype=complex)  # the parts copied as they are (wr + 1j * wi could turn a -0.0)
        w.real, w.imag = wr, wi
        return w


def _ptr(a: np.ndarray) -> ctypes.c_void_p:
    return ctypes.c_void_p(a.ctypes.data)


def _find() -> _Lapack | None:
    """numpy's LAPACK (the shared library its wheel carries beside the package), or None
    (elsewhere: another build of numpy, another platform's wheel)."""
    import numpy.linalg  # noqa: F401 - loads the library numpy links

    here = os.path.dirname(np.__file__)
    paths = glob.glob(os.path.join(here + ".libs", "libscipy_openblas64_*.so*"))  # Linux wheels
    paths += glob.glob(os.path.join(here, ".dylibs", "libscipy_openblas64_*.dylib"))  # macOS wheels
    for path in sorted(paths):
        try:
            return _Lapack(ctypes.CDLL(path))
        except (OSError, AttributeError):
            continue
    return None


_LOCK = threading.Lock()
#: None: not looked for yet; False: not usable in this process (eig's own values).
_STATE: "_Lapack | bool | None" = None


def _usable(a: np.ndarray) -> bool:
    """Whether ``a`` is a matrix ``dgeev`` takes as it is (float64, finite, square, not scaled;
    numpy's ``eig`` of another type computes and returns in another precision)."""
    if a.dtype != np.float64 or a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        return False
    big = float(np.abs(a).max())
    return bool(np.isfinite(big)) and (big == 0.0 or _SMALL <= big <= 1.0 / _SMALL)


def eig_eigenvalues(a: np.ndarray) -> np.ndarray:
    """``numpy.linalg.eig(a).eigenvalues``, bit for bit, without the eigenvectors.

    The first matrix of a process is checked against ``eig`` itself; everything
    ``dgeev`` would do differently goes to ``eig`` (see the module's docstring).
    """
    global _STATE
    a = np.asarray(a)
    lapack = _STATE
    if lapack is False or not _usable(a):
        return np.linalg.eig(a).eigenvalues
    if lapack is None:
        with _LOCK:
            if _STATE is None:  # the first matrix of the process: checked against eig itself
                found = _find()
                want = np.linalg.eig(a).eigenvalues
                got = found.eigenvalues(a) if found is not None else None
                same = got is not None and got.dtype == want.dtype and got.tobytes() == want.tobytes()
                _STATE = found if same else False
                return want
            lapack = _STATE
        if lapack is False:
            return np.linalg.eig(a).eigenvalues
    values = lapack.eigenvalues(a)
    return values if values is not None else np.linalg.eig(a).eigenvalues
