"""The 3D fill on a geogrid net in direct shear (calibration/element3d_interface.py) on several
packing seeds, written to data/calibration/element3d/interface3d.json with its curves.

    python bench/interface3d.py --seeds 0,1 [--contact-mu 0.299] [--out data/calibration/element3d]
"""

import argparse
import json
import sys

from embank_design.calibration.element3d_interface import interface_tests, write_interface
from embank_design.embankment.materials3d import Fill3D, preset3d
from embank_design.embankment.segment3d import FILL_GEOGRID_MU


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", default="0,1")
    p.add_argument("--contact-mu", type=float, default=FILL_GEOGRID_MU)
    p.add_argument("--resolution", default="campaign")
    p.add_argument("--out", default="data/calibration/element3d")
    a = p.parse_args()
    results = [interface_tests(Fill3D(), preset3d(a.resolution), seed=int(s), contact_mu=a.contact_mu)
               for s in a.seeds.split(",")]
    for path in write_interface(results, a.out):
        print("wrote", path)
    print(json.dumps({k: v for k, v in json.loads(open(f"{a.out}/interface3d.json").read()).items()
                      if k != "seeds"}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
