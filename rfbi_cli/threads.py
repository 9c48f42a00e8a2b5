"""One BLAS thread for the solvers: faster on ~130x130 matrices, and bit-reproducible.

A multi-threaded BLAS sums in an order that depends on its thread count, and a
stick-slip response amplifies the last bit; results must not depend on the machine or
the number of workers. ``rfbi_cli/__init__.py`` sets the environment for processes that
import rfbi before numpy; this context manager covers the others (a user's script that
imported numpy first, a test runner).
"""

from __future__ import annotations

from contextlib import AbstractContextManager, nullcontext

#: Whether every BLAS of this process already runs one thread (checked once per process).
_ALREADY_ONE: bool | None = None


def one_blas_thread() -> AbstractContextManager:
    """Limit BLAS to one thread inside the ``with`` block.

    The process's BLAS libraries are inspected once: where they all run one thread
    already (``rfbi_cli`` imported before numpy, as in the CLI and a sweep's workers), the
    block needs nothing and costs nothing (threadpoolctl took about 1 ms a case)."""
    global _ALREADY_ONE
    if _ALREADY_ONE is None:
        from threadpoolctl import threadpool_info

        blas = [p for p in threadpool_info() if p.get("user_api") == "blas"]
        _ALREADY_ONE = bool(blas) and all(p.get("num_threads") == 1 for p in blas)
    if _ALREADY_ONE:
        return nullcontext()
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")
