"""The tiny 3D segment, built once per test session into a session cache directory and loaded
fresh (embankment/cache3d.get_segment) by each test that runs on it: the segment builder's tests
and the impact's tests share one build (about a minute)."""

import contextlib
import os

import pytest

from embank_design.config import EmbankmentSpec, GeometrySpec

TINY_SPEC = EmbankmentSpec(GeometrySpec(1.2, 2.0, 67.0, 67.0, 2), resolution="tiny")
TINY_HALF_LENGTH_M = 0.6


@contextlib.contextmanager
def cache_dir_set(path):
    """EMBANK_CACHE_DIR = path inside the block, as it was after (for module and session
    fixtures, which cannot use monkeypatch)."""
    old = os.environ.get("EMBANK_CACHE_DIR")
    os.environ["EMBANK_CACHE_DIR"] = str(path)
    try:
        yield path
    finally:
        if old is None:
            os.environ.pop("EMBANK_CACHE_DIR", None)
        else:
            os.environ["EMBANK_CACHE_DIR"] = old


@pytest.fixture(scope="session")
def tiny_cache(tmp_path_factory):
    """EMBANK_CACHE_DIR for the session, holding the tiny reinforced segment (seed 0)."""
    from embank_design.embankment.cache3d import get_segment
    from embank_design.embankment.materials3d import Fill3D, preset3d

    with cache_dir_set(tmp_path_factory.mktemp("segments3d")) as path:
        get_segment(TINY_SPEC, 0, Fill3D(), preset3d("tiny"), TINY_HALF_LENGTH_M)
        yield path


@pytest.fixture()
def tiny_segment(tiny_cache, monkeypatch):
    """A fresh copy of the tiny segment (loaded from the session's cache)."""
    from embank_design.embankment.cache3d import get_segment
    from embank_design.embankment.materials3d import Fill3D, preset3d

    monkeypatch.setenv("EMBANK_CACHE_DIR", str(tiny_cache))
    seg = get_segment(TINY_SPEC, 0, Fill3D(), preset3d("tiny"), TINY_HALF_LENGTH_M)
    assert seg.info["cached"] is True
    return seg
