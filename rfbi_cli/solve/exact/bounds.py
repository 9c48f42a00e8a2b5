"""Rigorous bounds between samples: no event and no peak hides between two evaluations.

On a sub-interval ``[a, a + delta]`` of a segment every output and switching function is
``g(tau) = Re sum_k c_k A_k e^{lambda_k (tau - a)} + (a part linear in tau)`` with
``lambda_k^2 A_k = lambda_k^2 eta_k(a) + lambda_k Bm u(a) + Bm s`` (the modal state and
input at ``a``: finite for ``lambda = 0`` too). The straight line through the two end
values then misses ``g`` by at most

    B = sum_k |c_k| G_k min(delta^2 / 8, 2 / |lambda_k|^2) |lambda_k^2 A_k|,
    G_k = max(1, e^{Re(lambda_k) delta}),

per mode the smaller of the interpolation error of a function whose second derivative
is bounded (slow modes) and twice its magnitude (fast modes); the modes are split by
the sub-interval's length, not at a fixed frequency. So ``g`` has no zero in the
sub-interval when both end values exceed ``B``, and ``|g|`` cannot exceed its larger
end value plus ``B`` (for a journal orbit, the length of the x and y bounds). A
sub-interval that fails is searched by bisection with the same bound
(:func:`~rfbi_cli.solve.kernels.first_negative`, :func:`~rfbi_cli.solve.kernels.peak_search`);
the event search also drops a piece whose quadratic or cubic Taylor minorant (the next
derivative bounded from the modes: ``eta''' = lambda eta''``) stays non-negative.
A conjugate pair is one reduced mode with its output coefficient doubled.
"""

from __future__ import annotations

import numpy as np

#: Relative inflation of every bound factor: covers the rounding of the sub-step lengths.
FACTOR_SLACK = 1e-9


def mode_factors(lam: np.ndarray, delta: np.ndarray | float) -> np.ndarray:
    """``G_k min(delta^2 / 8, 2 / |lambda_k|^2)`` (broadcast over ``lam`` and ``delta``).

    Examples
    --------
    >>> mode_factors(np.array([0j, -1e-9 + 1e4j]), 1e-3).round(12).tolist()
    [1.25e-07, 2e-08]
    """
    a2 = np.abs(lam) ** 2
    f = np.full(np.broadcast(lam, delta).shape, 0.0) + np.asarray(delta) ** 2 / 8.0
    with np.errstate(divide="ignore"):
        f = np.where(a2 > 0, np.minimum(f, 2.0 / np.where(a2 > 0, a2, 1.0)), f)
    return f * np.maximum(1.0, np.exp(lam.real * delta)) * (1.0 + FACTOR_SLACK)


def weights(lam: np.ndarray, eta_a: np.ndarray, b0: np.ndarray, b1: np.ndarray, tau_a: np.ndarray,
            delta: np.ndarray) -> np.ndarray:
    """Each mode's weight (modes x sub-intervals): ``factor |lambda^2 eta(a) + lambda (b0 + b1 a) + b1|``;
    a channel's bound is ``|C| @ weights``. ``eta_a`` holds the (reduced) modal states at
    the sub-intervals' starts ``tau_a`` (segment times), ``b0``, ``b1`` the segment's modal inputs."""
    L = lam[:, None]
    beta = b0[:, None] + b1[:, None] * tau_a[None, :]
    return mode_factors(L, delta[None, :]) * np.abs(L * L * eta_a + L * beta + b1[:, None])


def subintervals(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts and lengths of the sub-intervals ending at the samples ``tau`` (from 0)."""
    tau_a = np.concatenate([[0.0], tau[:-1]])
    return tau_a, tau - tau_a
