"""The compiler behind the hot loops: numba's ``njit`` with an on-disk cache.

The first call of a kernel in a fresh install compiles it (a few seconds, reported apart by
``benchmarks/bench_compile.py``); later processes load it from the cache next to the module.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import njit

__all__ = ["jit", "jit_inline", "jit_typed"]

jit = njit(cache=True, nogil=True)

jit_inline = njit(cache=True, nogil=True, inline="always")
"""For small helpers that take arrays, in loops: inlined into the caller, which saves a reference count per array
per call."""


def jit_typed(signature: str) -> Callable[[Callable[..., Any]], Any]:
    """For helpers called with constant arguments (row numbers of a scratch array): compiled once for
    ``signature``, where a plain ``jit`` helper would be compiled anew for every literal value it is called with (a
    second or more of compile time per literal in a fresh install).

    Parameters
    ----------
    signature : str
        A numba signature, such as ``"int64(float64[:, ::1], int64, int64, float64)"``.

    Returns
    -------
    callable
        The decorator ``njit(signature, cache=True, nogil=True)``: it compiles the function it is given for that
        signature at once (or loads it from the cache) and returns numba's dispatcher.
    """
    return njit(signature, cache=True, nogil=True)
