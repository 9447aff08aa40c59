"""How the finite-roller kernels are compiled: numba, in nopython mode, cached on disk.

numba is on the package registry as wheels (no compiler toolchain needed) and caches the
machine code with ``cache=True`` in ``__pycache__`` beside each module (in the source tree
for an editable install, in site-packages otherwise); where that directory is not writable
it falls back to a per-user cache directory (``NUMBA_CACHE_DIR`` overrides both), and where
no cache can be written it compiles again in each process.
"""

from __future__ import annotations

from typing import Any

import numba

compiled = numba.njit(cache=True, error_model="numpy", nogil=True)
"""The compilation of every kernel: cached on disk; floating-point errors follow numpy
(a division by zero gives inf or nan instead of raising, as the numpy model did)."""

_WITHOUT_WRAPPERS: dict[str, Any] = {"no_cpython_wrapper": True, "no_cfunc_wrapper": True}
"""numba's options that leave out a kernel's wrappers (numba's type stubs do not list them)."""

internal = numba.njit(cache=True, error_model="numpy", nogil=True, **_WITHOUT_WRAPPERS)
"""The compilation of the kernels that only compiled code calls: as :data:`compiled`,
without the wrappers that convert Python objects to arguments, which a call from Python
needs and which take a large share of each function's compile time."""
