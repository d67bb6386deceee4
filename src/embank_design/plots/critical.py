"""Critical impact energy vs sp/h (the seed's Fig. 4 right)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from embank_design.plots import style
from embank_design.plots.energy import group_label


def plot_critical_energy(ax: Axes, critical: pd.DataFrame, brackets: pd.DataFrame | None = None,
                         mark: dict | None = None) -> Axes:
    """Critical energy [kJ] against sp/h [-], one line per (mass, shape).

    critical : mass_kg, shape, sp_over_h, critical_energy_kJ (estimate; from laws.json); may be empty
    brackets : mass_kg, shape, sp_over_h, stable_max_kJ, collapse_min_kJ; drawn as vertical bars
               from the highest holding run to the lowest failing run, an upward triangle (lower
               bound) where no run failed, a downward triangle (upper bound) where every run failed
    mark : optional {"sp_over_h", "energy_kJ", "label"}: this design's sp/h and design energy
    """
    keys = set()
    for t in (critical, brackets):
        if t is not None and len(t):
            keys |= set(map(tuple, t[["mass_kg", "shape"]].itertuples(index=False, name=None)))
    for i, (m, s) in enumerate(sorted(keys)):
        c = style.colour(i)
        marker = style.SHAPE_MARKERS.get(s, "o")
        label = group_label(mass_kg=m, shape=s)
        g = critical[(critical["mass_kg"] == m) & (critical["shape"] == s)
                     & critical["critical_energy_kJ"].notna()].sort_values("sp_over_h")
        if "status" in g:
            g = g[g["status"] == "bracketed"]
        if len(g):   # the bracket's estimate, a marker per group: not joined (they are brackets, not a curve)
            ax.plot(g["sp_over_h"], g["critical_energy_kJ"], marker, color=c, mfc="none", label=label)
            label = None
        if brackets is not None and len(brackets):
            b = brackets[(brackets["mass_kg"] == m) & (brackets["shape"] == s)]
            lo = b["stable_max_kJ"].to_numpy(float)
            hi = b["collapse_min_kJ"].to_numpy(float)
            x = b["sp_over_h"].to_numpy(float)
            both = np.isfinite(lo) & np.isfinite(hi)
            if both.any():
                ax.vlines(x[both], lo[both], hi[both], color=c, lw=3, alpha=0.35,
                          label=None if label is None else label + " (bracket)")
                label = None
            # a legend entry only for a marker drawn, each with the bound it stands for (a group with
            # lower bounds only was listed under the upper bound's triangle)
            lower = np.isfinite(lo) & ~both
            if lower.any():
                ax.plot(x[lower], lo[lower], "^", color=c, alpha=0.6,
                        label=None if label is None else label + " (no run failed: E_crit above)")
                label = None
            upper = np.isfinite(hi) & ~both
            if upper.any():
                ax.plot(x[upper], hi[upper], "v", color=c, alpha=0.8, ms=7,
                        label=None if label is None else label + " (all runs failed: E_crit below)")
    if mark is not None:
        ax.plot([mark["sp_over_h"]], [mark["energy_kJ"]], "*", ms=12, color=style.DESIGN_COLOUR,
                label=mark.get("label", "this design (E_d)"), zorder=5)
    ax.set_xlabel("sp/h: thickness at impact / impact height [-]")
    ax.set_ylabel("Critical impact energy [kJ]")
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6.5, frameon=False)   # off the data
    return ax
