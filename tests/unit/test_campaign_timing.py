"""Wall time per case against DESIGN §11's 15 s: summary over rows, the printed line, status."""

import math

import pytest

from embank_design.campaign.timing import IMPACT_TARGET_S, case_wall_times, timing_line


def test_summary_over_rows_with_a_wall_time():
    rows = [{"wall_time_s": t} for t in (4.0, 12.0, 16.0, 30.0)] + [{"wall_time_s": None}, {}]
    s = case_wall_times(rows)
    assert s["n"] == 4                      # rows without a wall time are left out
    assert s["median_s"] == pytest.approx(14.0)
    assert s["max_s"] == 30.0
    assert s["over_target"] == 2            # 16 and 30 s; 15 s itself would not be over
    assert s["target_s"] == IMPACT_TARGET_S == 15.0
    assert 16.0 < s["p90_s"] <= 30.0 and math.isfinite(s["p90_s"])


def test_line_names_the_figures_and_the_target():
    line = timing_line(case_wall_times([{"wall_time_s": 10.0}, {"wall_time_s": 20.0}]), "cases run")
    assert "2 cases run" in line and "median 15.0 s" in line and "longest 20.0 s" in line
    assert "1 over DESIGN's 15 s" in line
    assert "no cases done" in timing_line(None, "cases done")
    assert case_wall_times([{"wall_time_s": None}]) is None
