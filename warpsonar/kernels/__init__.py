"""Warp kernels, built by factories specialised per order, precision and feature.

Each factory takes one coefficient table and emits both of a device's fast forms: a per-cell
Warp-language kernel (CUDA) and, where it pays, a row-loop kernel whose thread runs a native
C++ loop over a block of rows that the CPU compiler vectorises. Tests run both forms
on the CPU and compare them, so the CUDA path is exercised without a GPU.
"""

from __future__ import annotations

import warp as wp

# the library logs, it never prints: keep Warp's start-up banner and module-load timings quiet
wp.config.quiet = True
wp.config.log_level = max(wp.config.log_level, wp.LOG_WARNING)

#: Rows per CPU work item of every row form: a block is one thread of the row kernel's 1-D launch,
#: and the workers share a tile's rows in whole blocks.
ROW_BLOCK = 32

_DTYPES = {"float32": wp.float32, "float64": wp.float64}
_CTYPES = {"float32": "float", "float64": "double"}


#: The head and tail of a native CPU loop: flush-to-zero and denormals-are-zero while it runs
#: (x86; denormals in the decaying tails of a field would make the loop many times slower,
#: docs/numerics.md).
FTZ_ON = """
#if defined(__x86_64__) || defined(__i386__)
    const unsigned int mxcsr = __builtin_ia32_stmxcsr();
    __builtin_ia32_ldmxcsr(mxcsr | 0x8040u);   // flush-to-zero + denormals-are-zero for this loop
#endif
"""
FTZ_OFF = """
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_ldmxcsr(mxcsr);
#endif
"""


def warp_dtype(name: str):
    """The Warp scalar type of a precision.

    Parameters
    ----------
    name : str
        "float32" or "float64".

    Returns
    -------
    type
        ``wp.float32`` or ``wp.float64``.
    """
    return _DTYPES[name]


def c_type(name: str) -> str:
    """The C++ scalar type of a precision, for the native loops.

    Parameters
    ----------
    name : str
        "float32" or "float64".

    Returns
    -------
    str
        "float" or "double".
    """
    return _CTYPES[name]
