"""Every device array of a run made in one place, and counted there.

A tile's state (``TileStepper``) and the interface of several tiles (``CoupledTiles``) make
their arrays and record their launches through a ``DeviceMemory``. A run's memory is what it
counted (``nbytes``). Built with ``allocate=False`` (``warpsonar plan``), the same code runs
without touching the device: each array is a ``PlannedArray`` of the same shape, type and
bytes, whose values live on the host for the code that reads them back while preparing, and
no kernel is loaded or launch recorded. So a plan's device bytes are the run's, by
construction.
"""

from __future__ import annotations

import numpy as np
import warp as wp

_NUMPY = {wp.float32: np.float32, wp.float64: np.float64, wp.int32: np.int32}


def _numpy_dtype(dtype):
    dtype = wp.int32 if dtype is int else dtype
    if dtype not in _NUMPY:
        raise TypeError(f"no host stand-in for device arrays of {dtype}")
    return _NUMPY[dtype]


class PlannedArray:
    """A device array counted but not made, its values on the host.

    Parameters
    ----------
    dtype
        The Warp scalar type (``int``: ``wp.int32``).
    shape : int or tuple of int, optional
        The shape of a zeroed array.
    data : array_like, optional
        The values of an array made from data (its shape then theirs).

    Attributes
    ----------
    shape, dtype, capacity
        As Warp would allocate the array: its shape, scalar type and bytes.
    """

    def __init__(self, dtype, shape=None, data=None):
        self.dtype = wp.int32 if dtype is int else dtype
        self._np = _numpy_dtype(self.dtype)
        self._data = None if data is None else np.ascontiguousarray(data, dtype=self._np)
        self.shape = tuple(self._data.shape if data is not None else (shape if isinstance(shape, tuple) else (shape,)))
        self.capacity = int(np.prod(self.shape)) * np.dtype(self._np).itemsize

    def numpy(self) -> np.ndarray:
        """The values on the host (zeros until assigned), as ``wp.array.numpy``."""
        if self._data is None:
            self._data = np.zeros(self.shape, dtype=self._np)
        return self._data

    def assign(self, values):
        """Set every value from ``values``, as ``wp.array.assign``."""
        self.numpy()[...] = np.asarray(values)

    def fill_(self, value):
        """Set every value to ``value``, as ``wp.array.fill_``."""
        self.numpy()[...] = value

    def zero_(self):
        """Set every value to 0, as ``wp.array.zero_``."""
        self.fill_(0)


class DeviceMemory:
    """Makes (or plans) a run's device arrays and counts their bytes.

    Parameters
    ----------
    device
        The Warp device.
    allocate : bool
        False: every array is a ``PlannedArray``, and no launch is recorded and no kernel
        module loaded (a plan).

    Attributes
    ----------
    nbytes : int
        The bytes of every array made or planned so far.
    """

    def __init__(self, device, allocate: bool = True):
        self.device, self.allocate = device, bool(allocate)
        self.nbytes = 0

    def _count(self, a):
        self.nbytes += a.capacity
        return a

    def zeros(self, shape, dtype):
        """A zeroed array.

        Parameters
        ----------
        shape : int or tuple of int
            Its shape.
        dtype
            The Warp scalar type (``int``: ``wp.int32``).

        Returns
        -------
        warp.array or PlannedArray
        """
        if not self.allocate:
            return self._count(PlannedArray(dtype, shape=shape))
        return self._count(wp.zeros(shape, dtype=dtype, device=self.device))

    def array(self, data, dtype):
        """An array holding ``data``.

        Parameters
        ----------
        data : ndarray
            The values, already of the matching precision.
        dtype
            The Warp scalar type.

        Returns
        -------
        warp.array or PlannedArray
        """
        if not self.allocate:
            return self._count(PlannedArray(dtype, data=data))
        return self._count(wp.array(data, dtype=dtype, device=self.device))

    def launch(self, kernel, dim, inputs):
        """A recorded launch (``record_cmd``), to replay or capture.

        Parameters
        ----------
        kernel : warp.Kernel
            The kernel.
        dim : int or tuple of int
            The launch's dimensions.
        inputs : list
            Its arguments, in order.

        Returns
        -------
        warp.Launch or None
            None when planning.
        """
        if not self.allocate:
            return None
        return wp.launch(kernel, dim=dim, inputs=inputs, device=self.device, record_cmd=True)

    def load(self, *kernels):
        """Load the kernels' modules on the device before any worker launches them (nothing when planning)."""
        if self.allocate:
            for kern in kernels:
                kern.module.load(self.device, 1 if self.device.is_cpu else 256)


__all__ = ["DeviceMemory", "PlannedArray"]
