"""Where numba caches the compiled 3D kernels: a directory named by a hash of their sources.

The same scheme as the 2D solver's (dem/kernel_cache.py, whose base directories it uses): the
kernels of `dem3d/kernels/` call each other across files and numba keys a cached function on its
own file only, so the cache is `<base>/3d-<hash of every 3D kernel file>`; any edit gives a fresh
cache. numba fixes a function's cache path when the function is decorated, so `configure()`
points numba at that directory while it imports the 3D kernel modules, then gives the setting
back: the 2D kernels keep their own directory (and the 2D model hash does not depend on the 3D
sources).
"""

from __future__ import annotations

import functools
import importlib
from pathlib import Path

from embank_design.dem.kernel_cache import cache_dir, kernel_source_hash

KERNELS_DIR = Path(__file__).resolve().parent / "kernels"
_MODULES = ("rolling", "contacts", "neighbours", "integrate", "energy", "bonds", "rigid", "step")


@functools.lru_cache(maxsize=1)
def current_kernel_hash() -> str:
    """Hash of the installed 3D kernel sources (read once per process)."""
    return kernel_source_hash(KERNELS_DIR)


@functools.lru_cache(maxsize=1)
def configure() -> Path:
    """Import the 3D kernel modules with numba's cache at `cache_dir("3d-<hash>")`."""
    import numba

    path = cache_dir("3d-" + current_kernel_hash())
    previous = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = str(path)
    try:
        for name in _MODULES:
            importlib.import_module(f"embank_design.dem3d.kernels.{name}")
    finally:
        numba.config.CACHE_DIR = previous
    return path
