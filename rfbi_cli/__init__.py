"""rfbi: seismic response of rotating machines in (base-isolated) buildings."""

import os as _os

# The matrices here are small (about 130 x 130): one BLAS thread is faster than several,
# and worker processes of a sweep must not oversubscribe the cores. A value the user set
# before importing rfbi wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

__version__ = "0.1.0"
