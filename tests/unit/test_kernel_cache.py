"""numba's kernel cache lives in a directory named by a hash of every kernel source, so an edit of
a callee (numba keys a cached function on its own file only) can never serve stale machine code:
the directory follows the sources, a kernel compiled once is served from it the next time, and a
read-only install falls back to the user's cache."""

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

from embank_design.dem import kernel_cache

SRC = Path(kernel_cache.__file__).resolve().parents[2]  # the directory holding embank_design

PROBE = """
import os, numpy as np, numba
from embank_design.dem.model import Model
from embank_design.dem.materials import Material
from embank_design.dem.kernels import neighbours
m = Model(gravity_m_s2=9.81, skin_m=0.01)
m.add_material(Material("soil", 1e7, 1e7, 0.5, 0.1, 0.1))
m.add_disks(np.array([0.0, 1.0]), np.zeros(2), np.full(2, 0.1), 2000.0, "soil", 0)
neighbours.needs_rebuild(m.disks, 0.01)
st = neighbours.needs_rebuild.stats
print(os.environ["NUMBA_CACHE_DIR"], numba.config.CACHE_DIR, sum(st.cache_hits.values()),
      sum(st.cache_misses.values()))
"""


def _run(code: str, **env) -> list[str]:
    full = {**os.environ, "NUMBA_NUM_THREADS": "1", **env,
            "PYTHONPATH": os.pathsep.join([str(SRC), env.get("PYTHONPATH", "")])}
    out = subprocess.run([sys.executable, "-c", code], env=full, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.split()


def test_kernels_are_cached_in_a_directory_named_by_their_sources(tmp_path):
    want = str(tmp_path / kernel_cache.current_kernel_hash())
    first = _run(PROBE, EMBANK_NUMBA_CACHE_DIR=str(tmp_path))
    assert first == [want, want, "0", "1"]  # compiled, and written there
    assert list(Path(want).rglob("neighbours.needs_rebuild-*.nbi"))
    second = _run(PROBE, EMBANK_NUMBA_CACHE_DIR=str(tmp_path))
    assert second == [want, want, "1", "0"]  # served from the cache, not compiled again


def test_a_kernel_edit_moves_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(kernel_cache.BASE_ENV, str(tmp_path / "cache"))
    copy = tmp_path / "kernels"
    shutil.copytree(kernel_cache.KERNELS_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert kernel_cache.cache_dir(kernel_cache.kernel_source_hash(copy)) == kernel_cache.cache_dir()
    p = copy / "integrate.py"
    p.write_text(p.read_text().replace("def kick(", "def kick(  ", 1))
    moved = kernel_cache.cache_dir(kernel_cache.kernel_source_hash(copy))
    assert moved != kernel_cache.cache_dir() and moved.parent == tmp_path / "cache"


CALLER = """
import os, sys
sys.path.insert(0, {pkg!r})
from embank_design.dem.kernel_cache import kernel_source_hash
os.environ["NUMBA_CACHE_DIR"] = {fixed!r} or os.path.join({base!r}, kernel_source_hash({pkg!r}))
import caller
print(caller.f(), sum(caller.f.stats.cache_hits.values()))
"""


def test_a_callee_edit_is_recompiled_not_served_stale(tmp_path):
    """Two cached kernels in two files, the caller unchanged, the callee edited."""
    pkg = tmp_path / "kernels"
    pkg.mkdir()
    (pkg / "caller.py").write_text(textwrap.dedent("""
        import numba
        from callee import g

        @numba.njit(cache=True)
        def f():
            return g()
        """))

    def callee(value):
        (pkg / "callee.py").write_text(f"import numba\n\n@numba.njit(cache=True)\n"
                                       f"def g():\n    return {value}\n")

    def run(fixed=""):
        return _run(CALLER.format(pkg=str(pkg), fixed=fixed, base=str(tmp_path / "cache")))

    callee(1)
    assert run() == ["1", "0"] and run() == ["1", "1"]       # compiled, then from the cache
    assert run(str(tmp_path / "fixed")) == ["1", "0"]
    callee(2)
    assert run() == ["2", "0"]                                # new sources, new cache: recompiled
    # what a cache not named by the sources does (why this module exists): the stale caller
    assert run(str(tmp_path / "fixed")) == ["1", "1"]


def test_read_only_package_falls_back_to_the_user_cache(tmp_path, monkeypatch):
    monkeypatch.delenv(kernel_cache.BASE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    in_tree = kernel_cache.KERNELS_DIR / "__pycache__"
    real = kernel_cache._writable
    monkeypatch.setattr(kernel_cache, "_writable",
                        lambda p: not str(p).startswith(str(in_tree)) and real(p))
    h = kernel_cache.current_kernel_hash()
    assert kernel_cache.cache_dir() == tmp_path / "xdg" / "embank-design" / "numba" / h


def test_numbers_hash_names_a_checked_edit_by_the_source_it_reproduces(tmp_path, monkeypatch):
    # cache_dir creates the directory it names: under a temporary base, not the real cache
    monkeypatch.setenv(kernel_cache.BASE_ENV, str(tmp_path / "cache"))
    monkeypatch.setattr(kernel_cache, "SAME_NUMBERS_AS", {"new0000000000000": "old0000000000000"})
    assert kernel_cache.numbers_hash("new0000000000000") == "old0000000000000"
    assert kernel_cache.numbers_hash("other00000000000") == "other00000000000"  # unlisted: itself
    # numba's cache stays keyed by the real source: compiled code of the two differs
    assert kernel_cache.cache_dir("new0000000000000") == tmp_path / "cache" / "new0000000000000"


def test_the_tests_leave_the_real_cache_alone():
    """No test here may create a directory under the real cache bases (a fake hash would
    linger there): run this module's tests and look for one. Placed last."""
    real = kernel_cache.base_candidates()
    fakes = [p for b in real if b.is_dir() for p in b.iterdir() if p.name.startswith(("new0", "other0"))]
    assert not fakes, fakes
