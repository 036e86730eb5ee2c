"""Optional numba acceleration for the time-marching kernels.

The kernels are plain Python loops over numpy arrays. With numba installed they are compiled (and cached on
disk); without it the same code runs as ordinary Python, much slower but with identical results, so the
physics core has no hard dependency on numba (e.g. in a stock ROS 2 installation).
"""

try:
    from numba import njit as _njit
except ImportError:  # pragma: no cover - exercised only where numba is absent
    _njit = None

HAVE_NUMBA = _njit is not None


def jit(func):
    """Compile ``func`` with ``numba.njit(cache=True)`` when numba is available, else return it unchanged."""
    if _njit is None:  # pragma: no cover
        return func
    return _njit(cache=True)(func)
