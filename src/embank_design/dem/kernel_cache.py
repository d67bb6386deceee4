"""Where numba caches the compiled kernels: a directory named by a hash of all kernel sources.

Kernels are `@numba.njit(cache=True)` and call each other across the files of `dem/kernels/`;
numba keys a cached function on its own file only, so editing a callee would leave the caller's
stale machine code in the cache. Pointing numba's cache at `<base>/<hash of every kernel file>`
makes any kernel edit a fresh, empty cache: everything is compiled once again, then served from
there.

The base directory is, in order: `$EMBANK_NUMBA_CACHE_DIR`; the package's
`dem/kernels/__pycache__/numba` when writable (a checkout, an editable install); else the user's
cache, `$XDG_CACHE_HOME/embank-design/numba` (default `~/.cache/...`); else the system temp dir.
`configure()` runs when `embank_design.dem` is imported, before any kernel is decorated, and sets
`NUMBA_CACHE_DIR` (and `numba.config.CACHE_DIR` if numba is already imported); a
`NUMBA_CACHE_DIR` set by the user is overridden.

Pure Python (no numba, no numpy): `model_hash` uses `kernel_source_hash` cheaply.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
import tempfile
from pathlib import Path

KERNELS_DIR = Path(__file__).resolve().parent / "kernels"
BASE_ENV = "EMBANK_NUMBA_CACHE_DIR"


def kernel_source_hash(directory: str | os.PathLike = KERNELS_DIR, n: int = 16) -> str:
    """sha256 (first n hex digits) over the names and bytes of every `*.py` in `directory`."""
    h = hashlib.sha256()
    for p in sorted(Path(directory).glob("*.py")):
        h.update(p.name.encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:n]


@functools.lru_cache(maxsize=1)
def current_kernel_hash() -> str:
    """`kernel_source_hash` of the installed kernels (read once per process)."""
    return kernel_source_hash()


# Kernel sources whose numbers are bitwise those of an earlier source: speed-only edits that keep
# every operation and its order (hoisted array reads, locals for sums), checked by
# tests/physics/test_kernel_plain_forms.py (each fast kernel against its plain form, on any
# machine) and by bench/fingerprint.py (build + impact digests before and after, one machine).
# The model and the build cache are named by the earliest source, so the campaign rows and the
# cached builds made by it stay current; numba's cache is named by the real source. Any later
# edit of a kernel file gives a hash not listed here, hence a new model, until it is checked and
# listed in turn.
SAME_NUMBERS_AS = {
    # session 6: rolling_resistance and bond_forces hoisted (locals, unsigned indices)
    "adab6927c32090b9": "65aeb69f0e73b831",
    # session 6: and the contact dashpots filled per listed pair (contacts.pair_damping)
    "7807d726cb360acb": "65aeb69f0e73b831",
    # session 6: and the bond dashpots filled per bond (bonds.bond_damping)
    "98e960a00824e84b": "65aeb69f0e73b831",
    # session 6: and the rolling spring's R*, k_r filled per listed pair (contacts.pair_constants)
    "20b6d2537745e2c5": "65aeb69f0e73b831",
    # session 7: and a bond's stored energy taken only when it breaks; a clump's cos/sin once per
    # run of members (place_members)
    "d57d85a5403aa75e": "65aeb69f0e73b831",
    # session 7: and the neighbour build hoisted (locals, one test for index and distance)
    "7aa85be466dd2961": "65aeb69f0e73b831",
    # session 7: and an overflowing build gives back the list it was given (no shipped case
    # overflows 12 slots: the default grid rebuilt from scratch gives the same 89 rows)
    "7c89429834c17c25": "65aeb69f0e73b831",
    # session 7: and kick_drift_reset sums member forces in its main pass, places and tests the
    # members in one pass (the default grid rebuilt from scratch: the same 89 rows)
    "ac84fce70e82eb2c": "65aeb69f0e73b831",
    # session 7 review: drift_reset places and tests its members with the same helper (_place)
    "1dde8f889fa2cbf7": "65aeb69f0e73b831",
}


def numbers_hash(source_hash: str | None = None) -> str:
    """The kernel source that names the numbers `source_hash` (default: the installed kernels)
    computes: the earliest source listed as giving the same numbers, else itself."""
    h = source_hash or current_kernel_hash()
    return SAME_NUMBERS_AS.get(h, h)


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
        return True
    except OSError:
        return False


def base_candidates() -> list[Path]:
    """Base directories in order of preference (see module docstring)."""
    env = os.environ.get(BASE_ENV)
    if env:
        return [Path(env)]
    out = [KERNELS_DIR / "__pycache__" / "numba"]
    try:
        out.append(Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
                   / "embank-design" / "numba")
    except RuntimeError:  # no home directory
        pass
    out.append(Path(tempfile.gettempdir()) / f"embank-design-{os.getuid()}" / "numba")
    return out


def cache_dir(source_hash: str | None = None) -> Path:
    """`<first writable base>/<source hash>`, created."""
    source_hash = source_hash or current_kernel_hash()
    candidates = base_candidates()
    for base in candidates:
        if _writable(base / source_hash):
            return base / source_hash
    return candidates[-1] / source_hash  # nothing writable: numba then compiles without caching


@functools.lru_cache(maxsize=1)
def configure() -> Path:
    """Point numba's cache at `cache_dir()` for this process and its children; returns it."""
    path = cache_dir()
    os.environ["NUMBA_CACHE_DIR"] = str(path)
    numba = sys.modules.get("numba")
    if numba is not None:  # already imported: its config read the environment before us
        numba.config.CACHE_DIR = str(path)
    return path
