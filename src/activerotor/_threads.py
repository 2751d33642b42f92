"""Small linear algebra stays single-threaded.

The solvers' matrices are small ((48 x 858) @ (858 x 9) products, (48*78) x 9 tensordots, sparse
time-FE tangents); on a 2-core machine threaded OpenBLAS runs them 1.5-5x slower than one thread
and never faster (benchmarks/bench_trim.py).  The CLI and the tests set OPENBLAS_NUM_THREADS
before numpy loads; :func:`single_threaded_blas` does the same at run time (threadpoolctl) for a
caller that imported numpy first: the public solver entries (``trim``, ``solve_response``, the
march, the exact beam) are wrapped.  Nested entries (a trim's responses) cost nothing: only the
outermost call of a thread changes the limit (threadpoolctl's scan of the loaded libraries takes
about a millisecond).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from functools import wraps
from typing import TypeVar

from threadpoolctl import threadpool_limits

F = TypeVar("F", bound=Callable)

_state = threading.local()      # .depth: the wrapped calls active in this thread


def single_threaded_blas(func: F) -> F:
    """Decorator: run ``func`` with one BLAS thread (the previous limit is restored after)."""
    @wraps(func)
    def wrapper(*args, **kwargs):
        depth = getattr(_state, "depth", 0)
        _state.depth = depth + 1
        try:
            if depth:
                return func(*args, **kwargs)
            with threadpool_limits(1, user_api="blas"):
                return func(*args, **kwargs)
        finally:
            _state.depth = depth
    return wrapper  # type: ignore[return-value]
