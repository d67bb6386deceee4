"""Build (or load from the cache) a 3D segment and print what it cost and what it is.

    python bench/build_segment3d.py --height 4.2 --base 5.0 --half-length 3.0 --seed 0 \
        [--unreinforced] [--resolution campaign] [--out bench/results/FILE.json]

Per layer: wall time, particles, steps, simulated time (a long build is watched as it goes);
at the end the segment's info (porosity, unit weight, plate stresses, at-rest drift, bonds
broken, build wall time) as JSON, written atomically to --out.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from embank_design.config import EmbankmentSpec, GeometrySpec
from embank_design.embankment.cache3d import get_segment
from embank_design.embankment.materials3d import Fill3D, preset3d
from embank_design.files import write_text_atomic


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--height", type=float, default=4.2)
    p.add_argument("--base", type=float, default=5.0)
    p.add_argument("--face-angle", type=float, default=67.0)
    p.add_argument("--half-length", type=float, default=3.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--resolution", default="campaign")
    p.add_argument("--unreinforced", action="store_true")
    p.add_argument("--out", default=None)
    a = p.parse_args()
    n_layers = int(round(a.height / 0.6))
    spec = EmbankmentSpec(GeometrySpec(a.height, a.base, a.face_angle, a.face_angle, n_layers),
                          resolution=a.resolution)
    t0 = time.perf_counter()

    def progress(done, total):
        print(f"layer {done}/{total}  {time.perf_counter() - t0:8.1f} s", flush=True)

    seg = get_segment(spec, a.seed, Fill3D(), preset3d(a.resolution), a.half_length,
                      reinforced=not a.unreinforced, progress=progress)
    info = dict(seg.info, wall_time_this_call_s=time.perf_counter() - t0)
    text = json.dumps(info, indent=1, default=float)
    print(text)
    if a.out:
        write_text_atomic(a.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
