"""Constants passed to compiled kernels as plain values, so that each kernel compiles once.

Numba compiles a kernel once per distinct tuple of argument types, and a constant argument
(``0``, ``-1``, ``True``, a module-level code such as ``GREEDY``) has a type of its own, the
literal type of that value.  A kernel called with a constant in one place and with a variable
in another is therefore compiled twice (each compile costs seconds on an empty cache).
Wrapping the constant, ``kernel(q, runtime_int(0))``, gives it the plain ``int64`` (or
``bool``) type every other call site has; inlined, it costs nothing at run time.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def runtime_int(x: int) -> int:  # pragma: no cover - compiled
    """``x`` typed as a plain ``int64``."""
    return int(np.int64(x))


@njit(cache=True, inline="always")
def runtime_bool(x: bool) -> bool:  # pragma: no cover - compiled
    """``x`` typed as a plain ``bool``."""
    return bool(np.bool_(x))
