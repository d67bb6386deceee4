"""Issue 25 item 7: the report's charts draw the laws at the design's own block and sp/h (as
`size` interpolates them), legends sit off the data, and the critical-energy chart shows
brackets, not a zig-zag line through their mid-points. On the shipped design basis."""

import numpy as np
import pytest

from embank_design.plots import charts as ch
from embank_design.plots import inputs
from embank_design.plots.sizing_source import sizing_function


@pytest.fixture(scope="module")
def design():
    d = inputs.resolve_data_dir(None)
    r = sizing_function(d)(3000.0)
    mark = {"energy_kJ": r["design_energy_kJ"], **r["predicted"], "label": "this design",
            "mass_kg": r["design_mass_kg"], "shape": r["shape"], "sp_over_h": r["geometry"]["sp_over_h"]}
    return ch.ChartData.load(d), r, mark


def legend_off_the_data(ax) -> bool:
    leg = ax.get_legend()
    assert leg is not None
    x, y = leg.get_bbox_to_anchor().transformed(ax.transAxes.inverted()).p0
    return x >= 1.0 or y <= 0.0


def test_the_displacement_chart_draws_the_law_at_the_designs_own_block(design):
    data, r, mark = design
    fig, numbers = ch.displacement_vs_energy(data, [], mark=mark, sp_over_h=mark["sp_over_h"])
    own = numbers[numbers["kind"] == "law at this design's block"]
    assert len(own) and np.allclose(own["mass_kg"], r["design_mass_kg"])
    assert np.allclose(own["sp_over_h"], r["geometry"]["sp_over_h"])
    for out, key in (("uphill_penetration_m", "uphill_penetration_m"),
                     ("downhill_displacement_m", "downhill_displacement_m")):
        o = own[own["output"] == out]
        at_ed = np.interp(r["design_energy_kJ"], o["energy_kJ"], o["value_m"])
        assert at_ed == pytest.approx(r["predicted"][key], rel=0.02)   # the star lies on the drawn law
    assert "this design's block" in fig.get_suptitle()
    for ax in fig.axes[:2]:
        assert legend_off_the_data(ax)


def test_the_critical_energy_chart_shows_brackets_not_a_line_through_midpoints(design):
    data, r, mark = design
    fig, _ = ch.critical_vs_sph(data, [], mark={"sp_over_h": mark["sp_over_h"], "energy_kJ": mark["energy_kJ"]})
    ax = fig.axes[0]
    joined = [ln for ln in ax.get_lines() if ln.get_linestyle() not in ("None", "") and len(ln.get_xdata()) > 1]
    assert joined == []
    assert legend_off_the_data(ax)
