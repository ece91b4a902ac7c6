"""arms-bt: a behaviour-tree executive for two-armed dexterous manipulation."""

import os

# One BLAS thread: every matrix arms-bt hands to NumPy/SciPy is tiny (7 joints), and OpenBLAS's thread pool
# costs more than it saves there: scipy.linalg.solve of a 3x3 system (toppra's spline through a short
# path's three points) takes about 8 ms with the pool and 0.03 ms without. It must be set before NumPy loads
# OpenBLAS; a caller's own setting is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"
__all__ = ["__version__"]
