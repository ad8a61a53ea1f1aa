"""First-order recursive filters of the virtual lab (transducer bandwidth, lever lag, activation decay,
passive-tension fluctuation), without importing scipy.signal.

Every filter of the virtual lab is first order: ``y[k] = b0 x[k] + b1 x[k-1] - a1 y[k-1]``, from rest.
:func:`lfilter` computes it with the arithmetic of ``scipy.signal.lfilter`` (direct form II transposed,
coefficients divided by ``a[0]``, one delay ``z``: ``y = z + b0 x``, ``z = x b1 - y a1``, a missing
``b1`` counted as 0), in a compiled loop, so it returns the same bits (tests/test_virtual_lab_filters.py
compares it with scipy on the virtual lab's own signals). Importing scipy.signal costs 1.2 CPU-s (it loads
scipy.stats, optimize and interpolate); the virtual-lab jobs used nothing else of it (issue 16).
"""

from __future__ import annotations

import numpy as np


def lfilter(b, a, x) -> np.ndarray:
    """``scipy.signal.lfilter(b, a, x)`` for a first-order filter (``len(a) == 2``, ``len(b) <= 2``), 1-d ``x``."""
    b = np.asarray(b, dtype=float).ravel()
    a = np.asarray(a, dtype=float).ravel()
    x = np.ascontiguousarray(x, dtype=float)
    if a.size != 2 or not 1 <= b.size <= 2:
        raise ValueError(f"first-order filter expected (a of 2, b of 1-2 coefficients), got b={b}, a={a}")
    if x.ndim != 1:
        raise ValueError(f"1-d input expected, got shape {x.shape}")
    if a[0] == 0.0:
        raise ValueError("a[0] must not be 0")
    b = np.concatenate([b, np.zeros(2 - b.size)]) / a[0]
    a = a / a[0]
    from insectmodel.virtual_lab import kernels  # numba: loaded where the virtual lab runs its compiled engine

    out = np.empty_like(x)
    kernels.first_order_filter(b[0], b[1], a[1], x, out)
    return out
