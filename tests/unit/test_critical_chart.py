"""The critical-energy chart's legend names the bound each marker stands for."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from embank_design.plots.critical import plot_critical_energy  # noqa: E402


def test_lower_and_upper_bounds_are_labelled_by_what_they_are():
    critical = pd.DataFrame({"mass_kg": [8700.0], "shape": ["cubic"], "sp_over_h": [0.8],
                             "critical_energy_kJ": [3900.0], "status": ["bracketed"]})
    nan = float("nan")
    brackets = pd.DataFrame({"mass_kg": [2000.0, 5000.0, 8700.0], "shape": ["cubic"] * 3, "sp_over_h": [0.8] * 3,
                             "stable_max_kJ": [2000.0, nan, 3750.0], "collapse_min_kJ": [nan, 250.0, 4000.0]})
    fig, ax = plt.subplots()
    plot_critical_energy(ax, critical, brackets)
    handles, labels = ax.get_legend_handles_labels()
    marker = dict(zip(labels, (h.get_marker() for h in handles)))
    plt.close(fig)
    assert marker["cubic, 2 t (no run failed: E_crit above)"] == "^"
    assert marker["cubic, 5 t (all runs failed: E_crit below)"] == "v"
    assert "cubic, 8.7 t" in marker and not any("8.7 t (" in k for k in marker)
