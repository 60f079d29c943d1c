"""The kernel layer: the recursive Newton–Euler algorithm and what is derived from it.

reference    the readable reference recursion, in Python on scalars
core         the Python side of the compiled core, :mod:`rnea.kernel._core` (C++), which
             gives the same bits as the reference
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
