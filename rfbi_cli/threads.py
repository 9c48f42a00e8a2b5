"""One BLAS thread for the solvers: faster on ~130x130 matrices, and bit-reproducible.

A multi-threaded BLAS sums in an order that depends on its thread count, and a
stick-slip response amplifies the last bit; results must not depend on the machine or
the number of workers. ``rfbi_cli/__init__.py`` sets the environment for processes that
import rfbi before numpy; this context manager covers the others (a user's script that
imported numpy first, a test runner).
"""

from __future__ import annotations

from contextlib import AbstractContextManager

from threadpoolctl import threadpool_limits


def one_blas_thread() -> AbstractContextManager:
    """Limit BLAS to one thread inside the ``with`` block."""
    return threadpool_limits(limits=1, user_api="blas")
