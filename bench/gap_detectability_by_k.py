"""The paired blind checks' detectability tables side by side, one column per design seed count.

For each library effect at the middle and the top of the truth's strengths (gap check's
`detectability` and `detectability_top`): over the pool's conditions, the largest |shift| / noise
of the most-moved output under the paired seed scatter, how many conditions exceed 2 (DESIGN §10's
detectable), how many are detectable counting an outcome flip, and the same shift over the
surrogate's noise (the check's own surrogate). Nothing is run: the check files are read.

    python bench/gap_detectability_by_k.py data/gap/check/check_dem_paired_campaign_seed1.json \
        data/gap/check/check_dem_paired_campaign_k6_seed2.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

DETECTABLE_SHIFT = 2.0


def table(path: str) -> tuple[int, dict]:
    d = json.loads(Path(path).read_text())
    out = {}
    for at in ("detectability", "detectability_top"):
        for effect, by_s in d[at].items():
            for strength, by_e in by_s.items():
                cells = list(by_e.values())
                zp = [abs(v["shift_over_noise"]) for v in cells if v.get("shift_over_noise") is not None]
                zs = [abs(v["shift_over_surrogate_noise"]) for v in cells
                      if v.get("shift_over_surrogate_noise") is not None]
                out[(effect, strength)] = {"paired_max": max(zp), "paired_n": sum(z > DETECTABLE_SHIFT for z in zp),
                                           "detectable_n": sum(bool(v.get("detectable")) for v in cells),
                                           "n": len(cells), "surrogate_max": max(zs),
                                           "surrogate_n": sum(z > DETECTABLE_SHIFT for z in zs)}
    return len(d["design"]["seeds"]), out


def main(paths: list[str]) -> int:
    tabs = [table(p) for p in paths]
    head = " | ".join(f"k={k}: paired max, cells > 2 (detectable with flips); surrogate max, cells > 2"
                      for k, _ in tabs)
    print(f"{'effect':<19}{'strength':>9} | {head}")
    for key in tabs[0][1]:
        parts = []
        for _, t in tabs:
            v = t.get(key)
            parts.append("-" if v is None else
                         f"{v['paired_max']:4.1f} {v['paired_n']}/{v['n']} ({v['detectable_n']}); "
                         f"{v['surrogate_max']:4.1f} {v['surrogate_n']}/{v['n']}")
        print(f"{key[0]:<19}{key[1]:>9} | " + " | ".join(parts))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
