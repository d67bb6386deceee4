"""Displacement vs impact energy: the seed's Fig. 6 (per mass and shape) and Fig. 4 left (per sp/h).

Points are campaign runs; lines are the fitted laws (displacement = a + b·E) of the same groups.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from embank_design.design.table import SP_H_DECIMALS
from embank_design.plots import style
from embank_design.plots.inputs import OUTPUT_LABELS, LawLine, truthy


def group_label(mass_kg: float | None = None, shape: str | None = None,
                sp_over_h: float | None = None) -> str:
    parts = []
    if shape is not None:
        parts.append(shape)
    if mass_kg is not None:
        parts.append(f"{mass_kg / 1000:g} t")
    if sp_over_h is not None:
        parts.append(f"sp/h = {sp_over_h:.2f}")
    return ", ".join(parts)


def _same(column: str, law_value, group_value) -> bool:
    """A law belongs to a plotted group: the law's sp/h is rounded as the laws group runs
    (design/table.py SP_H_DECIMALS), the runs' is not (0.818 vs 0.8177: no line was drawn)."""
    if column == "shape":
        return law_value == group_value
    if column == "sp_over_h":
        return round(float(law_value), SP_H_DECIMALS) == round(float(group_value), SP_H_DECIMALS)
    return bool(np.isclose(law_value, group_value))


def plot_response_vs_energy(ax: Axes, points: pd.DataFrame, lines: list[LawLine], output: str,
                            by: tuple[str, ...], mark: dict | None = None) -> Axes:
    """Plot `output` [m] against energy [kJ], one colour per group of columns `by`.

    points : rows with energy_kJ, `output` and the `by` columns (campaign runs)
    lines : fitted laws; those of `output` whose group matches a plotted group are drawn
    by : grouping columns, e.g. ("mass_kg", "shape") or ("sp_over_h",)
    mark : optional {"energy_kJ", "value_m", "upper_m", "label"} of this design, drawn in red
    """
    groups = sorted({tuple(k) for k in points[list(by)].itertuples(index=False, name=None)}) if len(points) else []
    e_max = float(points["energy_kJ"].max()) if len(points) else 1.0
    # limit-state runs (collapsed: block not stopped or the section destroyed) are drawn as
    # crosses, and the axis is scaled on the runs that held: a destroyed face reads a "footprint"
    # of ~10 m, which squashed every law into the bottom tenth of the plot
    limit = truthy(points["collapsed"]).to_numpy() if "collapsed" in points else np.zeros(len(points), dtype=bool)
    held = points[output].to_numpy(float)[~limit] if len(points) else np.zeros(0)
    y_top = 1.2 * float(np.nanmax(held)) if len(held) and np.isfinite(held).any() else None
    if y_top is not None and mark is not None and mark.get("value_m") is not None:
        y_top = max(y_top, 1.1 * float(mark.get("upper_m") or mark["value_m"]))
    n_off = 0
    if mark is not None:
        e_max = max(e_max, float(mark["energy_kJ"]))
    for i, key in enumerate(groups):
        sel = np.ones(len(points), dtype=bool)
        for col, val in zip(by, key):
            sel &= (points[col] == val).to_numpy()
        g = points[sel]
        kw = dict(zip(by, key))
        c = style.colour(i)
        marker = style.SHAPE_MARKERS.get(kw.get("shape", g["shape"].iloc[0] if "shape" in g else ""), "o")
        lim = limit[sel]
        ax.plot(g["energy_kJ"][~lim], g[output][~lim], marker, color=c, mfc="none", mew=1.1,
                label=group_label(**kw))
        if lim.any():
            y = g[output][lim].to_numpy(float)
            off = y_top is not None and y > y_top
            n_off += int(np.sum(off)) if y_top is not None else 0
            ax.plot(g["energy_kJ"][lim], np.where(off, y_top, y) if y_top is not None else y, "x",
                    color=c, mew=1.3, clip_on=False)
        for law in lines:
            if law.output == output and all(_same(col, getattr(law, col), val) for col, val in kw.items()):
                # solid over the energies the law was fitted on, dotted beyond (extrapolation)
                lo = law.energy_min_kJ if law.energy_min_kJ is not None else 0.0
                hi = law.energy_max_kJ if law.energy_max_kJ is not None else e_max * 1.05
                e = np.linspace(lo, hi, 30)
                ax.plot(e, law.at(e), "-", color=c, lw=1.2)
                for seg in ((0.0, lo), (hi, e_max * 1.05)):
                    if seg[1] > seg[0]:
                        e = np.linspace(*seg, 10)
                        ax.plot(e, law.at(e), ":", color=c, lw=1.0)
                break
    if mark is not None:
        ax.axvline(mark["energy_kJ"], color=style.DESIGN_COLOUR, lw=0.9, ls="--")
        if mark.get("value_m") is not None:
            upper = mark.get("upper_m")
            yerr = None if upper is None else [[0.0], [max(upper - mark["value_m"], 0.0)]]
            ax.errorbar([mark["energy_kJ"]], [mark["value_m"]], yerr=yerr, fmt="*", ms=11,
                        color=style.DESIGN_COLOUR, capsize=3, label=mark.get("label", "this design"),
                        zorder=5)
    if limit.any():
        ax.plot([], [], "x", color="0.3", mew=1.3,
                label="collapsed" + (f" ({n_off} off scale)" if n_off else ""))
    ax.set_xlabel("Impact energy E [kJ]")
    ax.set_ylabel(OUTPUT_LABELS.get(output, output))
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0, top=y_top)
    if groups or mark is not None:   # many groups (sp/h): two columns, small, so the points show
        ax.legend(loc="upper left", ncol=2 if len(groups) > 6 else 1, fontsize=7 if len(groups) > 6 else None)
    return ax


def curve_numbers(points: pd.DataFrame, lines: list[LawLine], output: str,
                  by: tuple[str, ...]) -> pd.DataFrame:
    """The plotted numbers: every point, and each law line's a and b, in one long table."""
    cols = list(by) + ["energy_kJ", output]
    pts = points[cols].rename(columns={output: "value_m"}).assign(kind="campaign run", output=output)
    law_rows = [{"kind": "fitted law", "output": output, "mass_kg": law.mass_kg, "shape": law.shape,
                 "sp_over_h": law.sp_over_h, "a_m": law.a_m, "b_m_per_kJ": law.b_m_per_kJ}
                for law in lines if law.output == output]
    return pd.concat([pts, pd.DataFrame(law_rows)], ignore_index=True)
