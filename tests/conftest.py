"""Test session setup.

scipy's point location (``Delaunay.find_simplex``) computes per-triangle barycentric transforms through
LAPACK on first use; with a multi-threaded BLAS on a loaded machine those many tiny calls can take seconds.
One BLAS thread keeps the suite's run time steady. Set before numpy is imported; an explicit setting in
the environment wins.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
