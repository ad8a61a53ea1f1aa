"""Compiled (numba) versions of the curve formulas, and the disk-cache rule of the compiled kernels.

numba is the standard just-in-time compiler for numerical Python.  Every kernel is compiled with
``cache=True``: the machine code is written next to the source (``__pycache__``) and reused by later
processes, so compilation is paid once per machine (``benchmarks/bench_reproduction.py --compile``
reports it).  numba's cache checks only the source file of the cached function itself, not the files
of the functions it calls (and it never reuses code whose closure holds a compiled function).  The
kernels are therefore defined inside a factory and refer to :data:`FORMULAS_HASH` (a hash of
:mod:`insectmodel.muscle.formulas`) as a closure variable, which numba hashes into the cache key, and
to each other through module globals: a changed formula recompiles every kernel that inlines it.

:func:`insectmodel.muscle.formulas.where_` (np.where in the formulas) is registered here as a plain
selection on scalars: numba's np.where on scalars allocates a 0-d array per call, which made the kernels'
Newton iterations allocation-bound (same bits either way; chapter-5 and virtual-lab kernels 2-5x faster).

This module imports numba; the library imports it only where a compiled kernel runs.
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
from numba import njit, types
from numba.extending import overload

from insectmodel.muscle import formulas as _f


def source_hash(*modules: ModuleType) -> str:
    """sha256 over the source files of ``modules`` (content, not time stamps)."""
    h = hashlib.sha256()
    for m in modules:
        h.update(Path(m.__file__).read_bytes())
    return h.hexdigest()


@overload(_f.where_)
def _where_scalar(condition, x, y):
    """formulas.where_ in compiled code: a selection on scalars (np.where would allocate a 0-d array per
    call), np.where on arrays."""
    if all(isinstance(a, (types.Number, types.Boolean)) for a in (condition, x, y)):
        def impl(condition, x, y):
            return x if condition else y
        return impl
    return lambda condition, x, y: np.where(condition, x, y)


FORMULAS_HASH = source_hash(_f, sys.modules[__name__])  # the formulas and the where_ overload above


def _jit(fn):
    return njit(cache=True, error_model="numpy")(fn)


# the formulas of chapter 3, compiled (same source as the numpy paths use)
passive_force = _jit(_f.passive_force)
se_force = _jit(_f.se_force)
se_stiffness = _jit(_f.se_stiffness)
se_extension = _jit(_f.se_extension)
force_activation = _jit(_f.force_activation)
fl_frequency = _jit(_f.fl_frequency)
fl_amplitude = _jit(_f.fl_amplitude)
fl_shape = _jit(_f.fl_shape)
fl_shape_slope = _jit(_f.fl_shape_slope)
vmax_of_activation = _jit(_f.vmax_of_activation)
fv_shortening = _jit(_f.fv_shortening)
fv_lengthening = _jit(_f.fv_lengthening)
fv_lengthening_hyperbola = _jit(_f.fv_lengthening_hyperbola)
# fv_lengthening_cap is not compiled on purpose: (v_j, w) are per-muscle constants, computed once with
# numpy by the callers and passed in, so the numpy and compiled paths use the same bits
fv_lengthening_velocity = _jit(_f.fv_lengthening_velocity)
fv_lengthening_saturated_balance = _jit(_f.fv_lengthening_saturated_balance)
hyperbola_balance_velocity = _jit(_f.hyperbola_balance_velocity)
