"""rfbi: seismic response of rotating machines in (base-isolated) buildings."""

import os as _os
import tempfile as _tempfile

# The matrices here are small (about 130 x 130): one BLAS thread is faster than several,
# and worker processes of a sweep must not oversubscribe the cores. A value the user set
# before importing rfbi wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")


def _numba_cache_dir() -> str | None:
    """Where numba should keep the compiled kernels when it cannot keep them beside the
    sources: None when the package's folder is writable (numba's own choice) or the user set
    ``NUMBA_CACHE_DIR``. Otherwise (a read-only install, a user without write access to it
    and without a writable home) numba finds no place for ``cache=True`` and refuses to
    define the kernels; a per-user folder in the temporary directory always works."""
    if "NUMBA_CACHE_DIR" in _os.environ or _os.access(_os.path.dirname(__file__), _os.W_OK):
        return None
    home_cache = _os.path.join(_os.path.expanduser("~"), ".cache")
    if _os.access(home_cache if _os.path.isdir(home_cache) else _os.path.expanduser("~"), _os.W_OK):
        return None  # numba's user-wide cache (~/.cache/numba...) works
    uid = _os.getuid() if hasattr(_os, "getuid") else "user"
    return _os.path.join(_tempfile.gettempdir(), f"rfbi-numba-cache-{uid}")


_cache = _numba_cache_dir()
if _cache is not None:  # read by numba when it is first imported (after this line)
    _os.environ["NUMBA_CACHE_DIR"] = _cache

__version__ = "0.1.0"
