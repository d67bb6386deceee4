"""Regions of the energy diagnostic (impact/ledger_regions.py)."""

import numpy as np

from embank_design.config import GeometrySpec
from embank_design.impact.ledger_regions import REGIONS, region_of


def test_regions_of_points_around_the_meano_impact():
    g = GeometrySpec()
    h, b = 3.0, 0.5
    x = np.array([g.uphill_face_x(h) + 0.1, 2.5, 4.5, 1.0])
    y = np.array([h, 4.0, 0.5, 0.3])
    names = [REGIONS[k] for k in region_of(x, y, g, h, b)]
    assert names == ["crater", "upper", "downhill", "base"]
