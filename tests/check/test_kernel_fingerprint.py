"""The tiny case's final state is bitwise the one the shipped kernels gave (impact/fingerprint.py).

A kernel edit meant for speed alone must keep it (and is then listed in
kernel_cache.SAME_NUMBERS_AS); an edit that changes the numbers changes the model hash, and this
digest is updated with it, on purpose. The digest was recorded on the AMD EPYC VM of session 6;
results there are those of the Intel Xeon VM of sessions 1-5 (the shipped Meano row
cub-m5000-E2402.5-h3-meano-R-s0 reran to the same 96 641 steps, ending and outputs), so it is
expected to hold on either; if another CPU gives other digests, the plain-form test
(tests/physics/test_kernel_plain_forms.py) still says whether a kernel edit kept the numbers.
"""

from embank_design.impact.fingerprint import fingerprint

# recorded 2026-12-17: the kernels of source 65aeb69f0e73b831 (the design basis's) from a cached
# build, reproduced by session 6's kernels (sources listed in kernel_cache.SAME_NUMBERS_AS). From
# a build made in the same process the old kernels gave other digests (47f61a27..., contact
# history not reset); a fresh build now goes on from its saved file (embankment/cache.py), so both
# paths give these.
TINY_DIGESTS = {"disks": "2ea00e49b914f96d", "bonds": "8ddbb803ea9130eb", "ledger": "e74bbc0390efa2fb",
                "steps": "16820"}


def test_tiny_case_fingerprint_is_unchanged():
    assert fingerprint("tiny") == TINY_DIGESTS


def test_a_fresh_build_and_its_cached_copy_give_the_same_run(tmp_path, monkeypatch):
    monkeypatch.setenv("EMBANK_CACHE_DIR", str(tmp_path))   # empty: the first call builds
    first = fingerprint("tiny", 0.1)
    assert len(list(tmp_path.glob("*.npz"))) == 1
    assert fingerprint("tiny", 0.1) == first                # the second loads the saved build
