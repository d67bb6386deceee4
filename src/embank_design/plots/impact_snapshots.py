"""Pictures of one simulated impact: the cross-section before and after, and time histories.

Each picture is a function of numbers that impact/pictures.py writes beside it:
`section_numbers` (the section's extent, the drawn block, the broken bonds' layer) and
`history_table` (the time histories from first contact).

The section after the impact keeps the colours of the section before (fill, geogrids, facing),
the fill shaded by its displacement, so that the geogrids stay visible; the original outline is
dashed, so that the crater shows as the gap between it and the fill. Broken bonds (thousands of
them at campaign resolution) are a light layer over the section: small dots at BROKEN_STYLE's
alpha, so that the fill, the geogrids and the crater under them stay visible; geogrid and facing
bonds, the few that decide a rupture, are marked apart (REINFORCEMENT_BREAK_STYLE). The block is
drawn as its outline (the envelope of its member disks) at the state's own positions.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle, Polygon

from embank_design.plots.style import BLOCK_COLOUR, FACING_COLOUR, GEOGRID_COLOUR, SOIL_COLOUR

_GROUP_COLOURS = np.array([SOIL_COLOUR, GEOGRID_COLOUR, FACING_COLOUR, BLOCK_COLOUR, "#999999"])
GROUP_SOIL, GROUP_GEOGRID = 0, 1   # dem.state's group ids (soil, geogrid, facing, block, wall)

# Broken bonds: a light layer of small dots. Each covers a fixed share of the picture whatever
# their number: mark_cover_fraction says how much of the section they could hide at most
# (written beside the picture; 2400 of them at campaign resolution cover under 10 % of it, and
# at alpha 0.5 the fill and the geogrids show through).
BROKEN_STYLE = {"marker": "o", "ms": 1.0, "alpha": 0.5, "color": "#B00000", "ls": "none", "mew": 0}
REINFORCEMENT_BREAK_STYLE = {"marker": "x", "ms": 3.0, "alpha": 0.9, "color": "#000000", "ls": "none", "mew": 0.8}
DISPLACEMENT_CMAP = "YlOrBr"     # fill shaded from its own colour (no displacement) to brown
OUTLINE_STYLE = {"ls": ":", "lw": 1.0, "color": "#444444"}


def plot_particles(ax: Axes, xy: np.ndarray, r: np.ndarray, colours, cmap=None, norm=None, edge="#00000040"):
    """Disks at their true size; `colours` is a list of colours or (with cmap) values."""
    coll = PatchCollection([Circle(p, rr) for p, rr in zip(xy, r)], linewidths=0.15, edgecolors=edge)
    if cmap is None:
        coll.set_facecolor(colours)
    else:
        coll.set_array(np.asarray(colours))
        coll.set_cmap(cmap)
        coll.set_norm(norm)
    ax.add_collection(coll)
    ax.set_aspect("equal")
    return coll


def section_extent(geometry, block_xy: np.ndarray | None = None, margin_m: float = 0.3):
    """(xlim, ylim) shared by both panels: the section with 1.5 m either side, 0.8 m above the
    crest, widened to hold the block wherever it ends."""
    x0, x1 = -1.5, geometry.base_width_m + 1.5
    y0, y1 = -0.2, geometry.height_m + 0.8
    if block_xy is not None and len(block_xy):
        x0 = min(x0, float(block_xy[:, 0].min()) - margin_m)
        x1 = max(x1, float(block_xy[:, 0].max()) + margin_m)
        y0 = min(y0, float(block_xy[:, 1].min()) - margin_m)
        y1 = max(y1, float(block_xy[:, 1].max()) + margin_m)
    return (x0, x1), (y0, y1)


def block_outline(member_xy: np.ndarray, member_r: float, n_arc: int = 24) -> np.ndarray:
    """Vertices of the convex envelope of the block's member disks (the block's outline)."""
    from scipy.spatial import ConvexHull  # noqa: PLC0415

    a = np.linspace(0.0, 2.0 * np.pi, n_arc, endpoint=False)
    pts = (member_xy[:, None, :] + member_r * np.c_[np.cos(a), np.sin(a)][None]).reshape(-1, 2)
    return pts[ConvexHull(pts).vertices]


def section_outline(geometry) -> np.ndarray:
    """The original (design) outline of the section: uphill toe, crest, downhill toe."""
    h = geometry.height_m
    return np.array([[0.0, 0.0], [geometry.uphill_face_x(h), h], [geometry.downhill_face_x(h), h],
                     [geometry.base_width_m, 0.0]])


def plot_before(ax: Axes, before: dict, xlim, ylim) -> Axes:
    plot_particles(ax, before["xy"], before["r"], _GROUP_COLOURS[before["group"]])
    ax.set(xlim=xlim, ylim=ylim, xlabel="x downhill [m]", ylabel="height y [m]", title="Before impact")
    return ax


def plot_after(ax: Axes, before: dict, after: dict, broken_xy: np.ndarray, block_path: np.ndarray, xlim, ylim,
               broken_role: np.ndarray | None = None, reinforcement_roles=(), outline: np.ndarray | None = None,
               title: str = "After impact"):
    """The section after the impact (group colours, fill shaded by displacement), the original
    outline dashed, broken bonds as a light layer (reinforcement breaks apart), the block's
    outline where the state has it and its centre's path. Returns the fill's collection (for a
    colour bar)."""
    import matplotlib.colors as mcolors

    xy, r, group = after["xy"], after["r"], np.asarray(after.get("group", before["group"]))
    disp = np.hypot(*(xy - before["xy"]).T)
    soil = group == GROUP_SOIL
    norm = mcolors.Normalize(0.0, max(float(np.percentile(disp[soil], 99)) if soil.any() else 0.0, 1e-3))
    coll = plot_particles(ax, xy[soil], r[soil], disp[soil], cmap=DISPLACEMENT_CMAP, norm=norm, edge="#00000030")
    plot_particles(ax, xy[~soil], r[~soil], _GROUP_COLOURS[group[~soil]])
    if outline is not None:
        ax.plot(outline[:, 0], outline[:, 1], label="original outline", **OUTLINE_STYLE)
    broken_xy = np.asarray(broken_xy).reshape(-1, 2)
    strong = np.isin(broken_role, reinforcement_roles) if broken_role is not None else np.zeros(len(broken_xy), bool)
    if len(broken_xy):
        light = broken_xy[~strong]
        ax.plot(light[:, 0], light[:, 1], label=f"broken bonds, fill ({len(light)})", **BROKEN_STYLE)
    if strong.any():
        ax.plot(broken_xy[strong, 0], broken_xy[strong, 1], label=f"broken bonds, geogrid and facing ({int(strong.sum())})",
                **REINFORCEMENT_BREAK_STYLE)
    ax.add_patch(Polygon(block_outline(after["block_xy"], after["block_r"]), closed=True, facecolor=BLOCK_COLOUR,
                         edgecolor="k", lw=0.8, zorder=4, label="block", gid="block"))
    if len(block_path):
        ax.plot(block_path[:, 0], block_path[:, 1], "--", color="k", lw=0.8, label="block centre path", zorder=5)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.2), ncol=3, markerscale=3)
    ax.set(xlim=xlim, ylim=ylim, xlabel="x downhill [m]", ylabel="height y [m]", title=title)
    return coll


def mark_cover_fraction(ax: Axes, n_marks: int, ms_pt: float, area_m2: float) -> float:
    """Upper bound of the share of `area_m2` that `n_marks` round marks of `ms_pt` points hide
    on `ax` as drawn (their summed area, overlaps counted twice, over the area)."""
    fig = ax.figure
    fig.canvas.draw()
    width_pt = ax.get_window_extent().width * 72.0 / fig.dpi
    pt_per_m = width_pt / abs(ax.get_xlim()[1] - ax.get_xlim()[0])
    return float(n_marks * np.pi * (0.5 * ms_pt / pt_per_m) ** 2 / area_m2)


def drawn_block_centre(ax: Axes) -> np.ndarray:
    """Centre of the block's outline as drawn on `ax` (the mean of its envelope's member disks'
    centres equals the clump's centre for the symmetric outlines of impact/block.py)."""
    poly = next(p for p in ax.patches if p.get_gid() == "block")
    v = poly.get_xy()
    v = v[:-1] if np.allclose(v[0], v[-1]) else v
    # centroid of the polygon's area (shoelace)
    x, y = v[:, 0], v[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    a = 0.5 * cross.sum()
    return np.array([((x + np.roll(x, -1)) * cross).sum(), ((y + np.roll(y, -1)) * cross).sum()]) / (6.0 * a)


# --- time histories ---------------------------------------------------------------------------------

ENERGY_TERMS = ("kinetic", "friction", "damping", "bond_breakage", "elastic", "gravity", "side_shear")
IMPACT_WINDOW_MIN_S = 0.02


def history_table(hist: dict) -> pd.DataFrame:
    """The time histories from first contact (`first_contact_s`, the impact force's 1 %-of-peak
    onset, metrics.impact_force): time since contact [s], block velocity, the two penetration
    measures, the downhill face's displacement and the energy split (fractions of the input;
    NaN where a record has no energy sample)."""
    t = np.asarray(hist["t"], float)
    t0 = float(hist["first_contact_s"])
    k0 = max(int(np.searchsorted(t, t0, side="right")) - 1, 0)   # the record at or just before contact
    df = pd.DataFrame({"t_s": t, "t_since_contact_s": t - t0, "block_vx_m_s": hist["bvx"],
                       "block_vy_m_s": hist["bvy"], "block_depth_m": hist["depth"],
                       "downhill_face_m": hist["face_disp"]})
    fp = np.asarray(hist.get("footprint", []), float)
    df["footprint_depth_m"] = fp if len(fp) == len(t) else np.nan
    for key in ENERGY_TERMS:
        v = np.asarray(hist.get(key, []), float).reshape(-1, 2)
        s = pd.Series(v[:, 1], index=v[:, 0]) if len(v) else pd.Series(dtype=float)
        s = s[~s.index.duplicated(keep="last")]
        df[f"energy_{key}"] = s.reindex(t).to_numpy() if len(s) else np.nan
    return df.iloc[k0:].reset_index(drop=True)


def impact_window(hist: dict) -> tuple[float, float]:
    """(start, end) [s since contact] of the zoom on the impact: three times the penetration phase
    (at least IMPACT_WINDOW_MIN_S)."""
    dur = float(hist["penetration_end_s"]) - float(hist["first_contact_s"])
    return 0.0, max(3.0 * dur, IMPACT_WINDOW_MIN_S)


def plot_histories(axes, table: pd.DataFrame, window: tuple[float, float] | None = None) -> None:
    """Block velocity, penetration and downhill face, energy split against the time since first
    contact: one row each; with `axes` of two columns, the left one zooms on `window` [s] (in ms)
    and the right one shows the whole run [s]."""
    axes = np.asarray(axes)
    cols = axes.reshape(len(axes), -1)
    for c in range(cols.shape[1]):
        zoom = cols.shape[1] == 2 and c == 0 and window is not None
        scale, unit = (1e3, "ms") if zoom else (1.0, "s")
        d = table[table.t_since_contact_s <= window[1]] if zoom else table   # the table starts at contact
        t = d.t_since_contact_s.to_numpy() * scale
        ax = cols[0, c]
        ax.plot(t, d.block_vx_m_s, label="v_x")
        ax.plot(t, d.block_vy_m_s, label="v_y")
        ax.set(ylabel="block velocity [m/s]", title="Block velocity" + (" (impact)" if zoom else " (whole run)"))
        ax = cols[1, c]
        ax.plot(t, d.block_depth_m, label="block's deepest point below the original face")
        if d.footprint_depth_m.notna().any():
            ax.plot(t, d.footprint_depth_m, label="footprint depth (uphill_penetration_m's measure)")
        ax.plot(t, d.downhill_face_m, label="downhill face, largest outward displacement")
        ax.set(ylabel="displacement [m]", title="Penetration and bulging")
        ax = cols[2, c]
        for key in ENERGY_TERMS:
            col = d[f"energy_{key}"]
            ok = col.notna().to_numpy()
            if ok.any() and (key != "side_shear" or np.abs(col[ok]).max() > 0):
                ax.plot(t[ok], col[ok], label=key.replace("_", " "))
        ax.set(ylabel="fraction of impact energy [-]", title="Energy split", xlabel=f"time since first contact [{unit}]")
    for r in range(3):
        cols[r, -1].legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
