"""The DEM solver. Importing it points numba's kernel cache at a directory named by a hash of
the kernel sources (`kernel_cache`), before any kernel is decorated."""

from embank_design.dem.kernel_cache import configure as _configure_kernel_cache

_configure_kernel_cache()
