"""The 3D DEM solver (spheres, rigid blocks, planar walls, nets): DESIGN §3a.

Importing it points numba's cache for the 3D kernels at a directory named by a hash of their
sources (`kernel_cache`), as the 2D solver does for its own, before any kernel is decorated.
"""

from embank_design.dem3d.kernel_cache import configure as _configure_kernel_cache

_configure_kernel_cache()
