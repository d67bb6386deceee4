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


# Kernel sources checked to give bitwise the same trajectories as an earlier source (as
# dem/kernel_cache.SAME_NUMBERS_AS): a built segment cached under the earlier one is still
# the same state. Checked on the tiny reinforced segment (tests/physics3d/test_segment3d.py's
# section, seed 0): every free sphere's position, velocity, spin, force and torque equal.
SAME_NUMBERS_AS = {
    # session 10: fixed–fixed pairs and fixed spheres' wall contacts no longer listed (the
    # foundation's forces and the ledger's NaN from its spheres centred on the symmetry plane
    # change; the free spheres' do not)
    "817be4276552df0b": "43a2bfc82fad2f13",
}


def numbers_hash(source_hash: str | None = None) -> str:
    """The 3D kernel source whose trajectories the installed kernels (or `source_hash`)
    reproduce: the one SAME_NUMBERS_AS names, else itself."""
    h = source_hash or current_kernel_hash()
    return SAME_NUMBERS_AS.get(h, h)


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
