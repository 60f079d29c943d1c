"""The kernel layer: the recursive Newton–Euler algorithm and what is derived from it.

spatial      the spatial algebra (Ad_T, ad_V, inertia products, sincos) under every algorithm
reference    the reference recursion as the book writes it, numpy over rows
crba, aba    M(q) and forward dynamics (and simulate) the same way
core         the Python side of the compiled core, :mod:`rnea.kernel._core` (C++), which
             equals the reference to 1e-13 relative
dynamics     inverse dynamics over trajectory rows (:func:`inverse_dynamics`,
             :func:`newton_euler`): the library's entry points to either
terms        M(q), g, c, J^T f, friction, forward dynamics, simulation

The names below are the kernel's internal API for the layers above it (jobs): the checks
that put arrays of rows in the kernel's layout, and the kernel run on such rows.
"""

from .dynamics import checked_base, checked_loads, checked_rows, prepare, run, worker_count
from .terms import checked_vector, forward_rows

__all__ = [
    "checked_base",
    "checked_loads",
    "checked_rows",
    "checked_vector",
    "forward_rows",
    "prepare",
    "run",
    "worker_count",
]
