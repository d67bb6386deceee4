"""Issue 25 item 10 on a synthetic state of the README's section (4.2 m high, 5.0 m base, the
simulate defaults): 2400 broken bonds (what the README's 5 t, 31 m/s impact breaks at campaign
resolution) hide under a tenth of the section; a block thrown back and still in flight is drawn
where it is and said to be in flight; the extent holds the block wherever it ends."""

from __future__ import annotations

import numpy as np
import pytest

from embank_design.cli import build_case
from embank_design.embankment.builder import ROLE_GEOGRID, ROLE_SOIL
from embank_design.impact.block import outline_points
from embank_design.impact.pictures import section_area_m2, section_figure
from embank_design.impact.runner import ImpactRun
from embank_design.plots.impact_snapshots import block_outline, drawn_block_centre, section_extent

CASE = build_case(5000, 31, None, "cubic", 3.0, 4.2, 5.0, 67.0, False, "campaign", None, 0, 5.0)
R = 0.04   # campaign fill disks are 0.04 m in radius (median)


def _section_disks(g, rng):
    x, y = np.meshgrid(np.arange(0.0, g.base_width_m, 2 * R), np.arange(R, g.height_m, 2 * R))
    x, y = x.ravel(), y.ravel()
    inside = (x > g.uphill_face_x(y) + R) & (x < g.downhill_face_x(y) - R)
    xy = np.c_[x[inside], y[inside]]
    group = np.zeros(len(xy), int)
    group[np.isclose(xy[:, 1] % 0.6, R, atol=1e-9)] = 1   # a geogrid row every 0.6 m
    return xy, np.full(len(xy), R), group


def _run(block_centre, n_broken=2400, seed=0):
    rng = np.random.default_rng(seed)
    g = CASE.embankment.geometry
    xy, r, group = _section_disks(g, rng)
    member_r = 0.04
    block = outline_points(type("B", (), {"size_m": 0.4, "shape": "cubic"})(), member_r) + block_centre
    before = {"xy": xy, "r": r, "group": group}
    after = {"xy": xy + rng.normal(0.0, 0.01, xy.shape), "r": r, "group": group, "block_xy": block,
             "block_r": member_r, "block_centre": np.asarray(block_centre, float), "t_s": 2.38}
    broken = xy[rng.choice(len(xy), n_broken, replace=True)] + R
    role = np.where(np.arange(n_broken) < 6, ROLE_GEOGRID, ROLE_SOIL)
    hist = {"t": np.linspace(0, 2.38, 50), "bx": np.linspace(-0.5, block_centre[0], 50),
            "by": np.linspace(3.0, block_centre[1], 50)}
    outputs = {"ended_by": "clear", "uphill_penetration_m": 0.315, "uphill_penetration_peak_m": 0.082}
    return ImpactRun(CASE, None, outputs, before, after, hist, broken, role)


def test_2400_broken_bonds_hide_under_a_tenth_of_the_readme_section():
    fig, numbers = section_figure(_run((-0.6, 0.93)))
    assert numbers["broken_bonds"] == 2400
    assert numbers["broken_bonds_by_role"] == {"soil": 2394, "geogrid": 6}
    # each dot: 1 pt across on a 170 mm wide picture of 8 m: 1/50 of a fill disk's area
    assert 0.05 < numbers["broken_bond_cover_fraction"] < 0.10
    ax = fig.axes[1]
    pt_per_m = ax.get_window_extent().width * 72 / fig.dpi / np.ptp(ax.get_xlim())
    area = 2394 * np.pi * (0.5 * 1.0 / pt_per_m) ** 2
    assert numbers["broken_bond_cover_fraction"] == pytest.approx(area / section_area_m2(CASE.embankment.geometry))
    labels = [ln.get_label() for ln in ax.lines]
    assert "broken bonds, fill (2394)" in labels and "broken bonds, geogrid and facing (6)" in labels


def test_a_block_in_flight_is_drawn_where_it_is_and_said_so():
    fig, numbers = section_figure(_run((-0.6, 0.93)))
    assert numbers["block_centre_m"] == [-0.6, 0.93]
    np.testing.assert_allclose(drawn_block_centre(fig.axes[1]), (-0.6, 0.93), atol=1e-9)
    # its lowest point 0.93 - 0.2 = 0.73 m above the nearest disk's top (the fill's lowest row, R)
    assert numbers["block_clearance_m"] > 0.5
    assert "in flight" in fig.axes[1].get_title() and f"{numbers['block_clearance_m']:.2f} m" in fig.axes[1].get_title()


def test_the_extent_holds_a_block_beyond_the_default_frame():
    g = CASE.embankment.geometry
    run = _run((-2.5, 5.6))
    fig, numbers = section_figure(run)
    xlim, ylim = section_extent(g, run.after["block_xy"])
    assert tuple(numbers["xlim_m"]) == xlim == fig.axes[0].get_xlim() == fig.axes[1].get_xlim()
    assert tuple(numbers["ylim_m"]) == ylim == fig.axes[0].get_ylim() == fig.axes[1].get_ylim()
    v = block_outline(run.after["block_xy"], run.after["block_r"])
    assert xlim[0] < v[:, 0].min() and v[:, 1].max() < ylim[1]
    # the default frame otherwise: the section with 1.5 m either side, 0.8 m over the crest
    assert section_extent(g) == ((-1.5, 6.5), (-0.2, 5.0))


def test_the_block_outline_is_the_envelope_of_its_members():
    members = outline_points(type("B", (), {"size_m": 0.4, "shape": "cubic"})(), 0.04)
    v = block_outline(members, 0.04)
    assert v[:, 0].max() == pytest.approx(0.2, abs=1e-12) and v[:, 1].min() == pytest.approx(-0.2, abs=1e-12)
