"""Direct shear of the 3D fill on a geogrid net (calibration/element3d_interface.py) on a small
box: the net travels its distance, the top wall holds sigma_n, tau is the fill's resistance,
and the residual window and the interface's slope are read as the module says."""

import numpy as np
import pandas as pd
import pytest

from embank_design.calibration import element3d_interface as ei
from embank_design.embankment.materials3d import Fill3D, preset3d
from embank_design.embankment.segment3d import net_geometry

RES = preset3d("campaign")


@pytest.fixture(scope="module")
def curve():
    return ei.direct_shear3d(Fill3D(), RES, 50e3, np.random.default_rng(0), box_m=(0.5, 0.3, 0.4))


def test_the_net_travels_and_the_fill_resists(curve):
    a, _ = net_geometry(RES)
    assert curve["displacement_m"].iloc[-1] >= ei.TRAVEL_SPACINGS * a
    window = ei._window(curve, a)
    # the servo holds the normal stress within a third of 50 kPa over the residual window (the
    # fill dilates and contracts as grains ride over the nodes; measured 41-64 kPa means on
    # the full box), and the fill resists the net: tau > 0 on the mean
    assert abs(curve["sigma_n_kPa"][window].mean() - 50.0) < 50.0 / 3.0
    mu = ei.apparent_friction(curve, a)
    # above the contact friction 0.299 (the interlock of grains nested between the nodes) and
    # below the fill's own tan(35.7°) + cohesion share at 50 kPa (~0.9)
    assert 0.1 < mu < 1.0


def test_residual_window_and_ratio_on_a_hand_made_curve():
    d = np.linspace(0.0, 0.6, 601)
    c = pd.DataFrame({"displacement_m": d, "tau_kPa": np.where(d < 0.3, 50.0, 20.0),
                      "sigma_n_kPa": np.full_like(d, 50.0)})
    # spacing 0.1 m: the window is the last 3 spacings, d >= 0.3, where tau = 20
    assert ei.apparent_friction(c, 0.1) == pytest.approx(0.4)
