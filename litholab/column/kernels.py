"""Serial twins of the column's parallel numba kernels.

A ``parallel=True`` kernel launches numba's worker threads at every call;
for a small batch, or a caller that wants one thread, waking them (or
switching numba's thread count per call) costs more than the kernel. The
thermal step therefore has a serial twin compiled from the same source (its
``prange`` runs as ``range``), cached under its own name. (Not every kernel
gains: the interface-mixing kernel's twin measured 3x slower than the
parallel build on one thread, so it is run under ``numba.set_num_threads(1)``
instead; measure before adding a twin.)
"""

from __future__ import annotations

import types

from numba import njit


def serial_twin(kernel, *, cache: bool = True):
    """Compile the Python function behind the numba dispatcher ``kernel`` again without ``parallel``.

    The twin has the same target options otherwise (``error_model``, ...),
    the name ``<name>_serial`` and, with ``cache``, its own on-disk cache.

    Examples
    --------
    >>> import numpy as np
    >>> from numba import prange
    >>> @njit(parallel=True)
    ... def total(x):
    ...     s = 0.0
    ...     for i in prange(x.size):
    ...         s += x[i]
    ...     return s
    >>> twin = serial_twin(total, cache=False)
    >>> twin(np.arange(4.0)), twin.__name__
    (6.0, 'total_serial')
    """
    fn = kernel.py_func
    twin = types.FunctionType(fn.__code__, fn.__globals__, f"{fn.__name__}_serial", fn.__defaults__, fn.__closure__)
    twin.__qualname__ = f"{fn.__qualname__}_serial"
    twin.__doc__ = f"Serial twin of :func:`{fn.__name__}` (same arguments and results, one thread)."
    options = {k: v for k, v in kernel.targetoptions.items() if k not in ("parallel", "nopython")}
    return njit(cache=cache, **options)(twin)   # ``cache`` is a dispatcher setting, not among the target options
