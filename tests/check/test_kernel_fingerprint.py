"""The tiny case's final state is bitwise the one the shipped kernels gave (impact/fingerprint.py).

A kernel edit meant for speed alone must keep it (and is then listed in
kernel_cache.SAME_NUMBERS_AS); an edit that changes the numbers changes the model hash, and this
digest is updated with it, on purpose. The digests were the same on the Intel Xeon VM of
sessions 1-5 and the AMD EPYC VM of session 6: on the Meano case, the shipped row
cub-m5000-E2402.5-h3-meano-R-s0 reran there to the same step count (96 641) and ending.
"""

from embank_design.impact.fingerprint import fingerprint

# recorded 2026-12-17 with the kernels of source 65aeb69f0e73b831 (the design basis's), and
# reproduced by the hoisted rolling and bond kernels (source adab6927c32090b9)
TINY_DIGESTS = {"disks": "47f61a270422a7ab", "bonds": "e79a1ed55bce504c", "ledger": "87f5fef8381e8427",
                "steps": "16820"}


def test_tiny_case_fingerprint_is_unchanged():
    assert fingerprint("tiny") == TINY_DIGESTS
