"""The embankment cross-section drawn to scale: layers, geogrids, facing, block at the impact point,
dimensions, the predicted footprint and bulging, and optionally a simulated deformed state.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import EllipseCollection
from matplotlib.patches import Circle, Polygon, Rectangle

from embank_design.config import GeometrySpec
from embank_design.plots import style

# Group ids of snapshot disks, by name or by integer (order of DESIGN §3: soil / geogrid /
# facing / block / wall-attached).
GROUP_NAMES = ("soil", "geogrid", "facing", "block", "wall")


def _dim(ax: Axes, p0, p1, text: str, offset=(0.0, 0.0), rotation=0.0) -> None:
    ax.annotate("", xy=p1, xytext=p0, arrowprops=dict(arrowstyle="<->", lw=0.7, color="#333333",
                                                      shrinkA=0, shrinkB=0))
    mid = ((p0[0] + p1[0]) / 2 + offset[0], (p0[1] + p1[1]) / 2 + offset[1])
    ax.text(*mid, text, fontsize=7.5, ha="center", va="center", rotation=rotation,
            bbox=dict(fc="white", ec="none", pad=0.6, alpha=0.9))


def _face_normal(angle_deg: float, downhill: bool) -> tuple[float, float]:
    """Unit outward normal of a face inclined `angle_deg` from the horizontal."""
    a = math.radians(angle_deg)
    return (math.sin(a), math.cos(a)) if downhill else (-math.sin(a), math.cos(a))


def plot_section(ax: Axes, g: GeometrySpec, impact_height_m: float | None = None,
                 block_size_m: float | None = None, shape: str = "cubic",
                 penetration_m: float | None = None, bulging_m: float | None = None,
                 bulging_height_m: float | None = None, snapshot: dict | None = None,
                 dimensions: bool = True) -> Axes:
    """Draw the section of `g` to scale (x downhill, origin at the uphill toe) [m].

    impact_height_m : block centre elevation at impact [m]; block drawn just clear of the face
    block_size_m : cube side or sphere diameter [m]
    penetration_m, bulging_m : predicted footprint depth (orthogonal to the uphill face) and
        downhill-face displacement [m], drawn as red outlines (exaggeration: none)
    bulging_height_m : elevation of the largest bulging [m] (default: the impact height)
    snapshot : optional arrays x0, y0, x1, y1, r, group: the disks after the impact, coloured by
        displacement magnitude
    """
    H, B = g.height_m, g.base_width_m
    xu_top, xd_top = g.uphill_face_x(H), g.downhill_face_x(H)
    outline = [(0.0, 0.0), (B, 0.0), (xd_top, H), (xu_top, H)]
    margin = max(0.6, 0.15 * B)
    ax.fill_between([-margin - 1.5, B + margin], -0.25, 0.0, color="#D9D9D9", lw=0, zorder=0)
    ax.axhline(0.0, color="#444444", lw=0.8, zorder=1)
    if snapshot is None:
        ax.add_patch(Polygon(outline, closed=True, fc=style.SOIL_COLOUR, ec="none", zorder=1))
        t = g.layer_thickness_m
        for k in range(1, g.n_layers):
            y = k * t
            x0, x1 = g.uphill_face_x(y), g.downhill_face_x(y)
            ax.plot([x0, x1], [y, y], color=style.LAYER_LINE_COLOUR, lw=0.5, zorder=2)
            inset = 0.04
            ax.plot([x0 + inset, x1 - inset], [y + 0.015, y + 0.015], color=style.GEOGRID_COLOUR,
                    lw=1.3, zorder=3, label="geogrid" if k == 1 else None)
    else:
        _draw_snapshot(ax, snapshot)
    face_label = "wire-mesh facing" if snapshot is None else "faces as built"
    ax.plot([0.0, xu_top], [0.0, H], color=style.FACING_COLOUR, lw=2.0 if snapshot is None else 0.8,
            ls="-" if snapshot is None else "--", zorder=4, label=face_label)
    ax.plot([B, xd_top], [0.0, H], color=style.FACING_COLOUR, lw=2.0 if snapshot is None else 0.8,
            ls="-" if snapshot is None else "--", zorder=4)
    ax.plot([xu_top, xd_top], [H, H], color=style.FACING_COLOUR, lw=0.8, zorder=4)
    ax.text(-0.3, -0.15, "uphill", ha="right", va="top", fontsize=7.5)
    ax.text(B + 0.3, -0.15, "downhill (protected side)", ha="left", va="top", fontsize=7.5)

    if impact_height_m is not None:
        _draw_impact(ax, g, impact_height_m, block_size_m, shape, penetration_m, bulging_m,
                     bulging_height_m)
    if dimensions:
        _draw_dimensions(ax, g, impact_height_m)
    ax.set_aspect("equal")
    ax.set_xlim(-margin - (block_size_m or 1.0) - 0.3, B + margin + 1.2)
    ax.set_ylim(-0.9, H + 0.8)
    ax.set_xlabel("x: horizontal distance from the uphill toe [m]")
    ax.set_ylabel("y: elevation above the base [m]")
    ax.grid(False)
    return ax


def _draw_impact(ax, g, h, size, shape, pen, bulge, bulge_h) -> None:
    size = size or 1.0
    xf = g.uphill_face_x(h)
    xc = xf - size / 2 - 0.05
    if shape == "spherical":
        ax.add_patch(Circle((xc, h), size / 2, fc=style.BLOCK_COLOUR, ec="k", lw=0.6, zorder=5))
    else:
        ax.add_patch(Rectangle((xc - size / 2, h - size / 2), size, size, fc=style.BLOCK_COLOUR,
                               ec="k", lw=0.6, zorder=5))
    ax.annotate("", xy=(xc + size / 2 + 0.02, h), xytext=(xc - size / 2 - 0.9, h),
                arrowprops=dict(arrowstyle="-|>", lw=1.2, color="k"), zorder=6)
    ax.plot([xf], [h], "x", color=style.DESIGN_COLOUR, ms=7, mew=1.5, zorder=7, label="impact point")
    if pen:
        nx, ny = _face_normal(g.uphill_face_deg, downhill=False)
        tx, ty = math.cos(math.radians(g.uphill_face_deg)), math.sin(math.radians(g.uphill_face_deg))
        half = size / 2
        a = (xf - half * tx, h - half * ty)
        b = (xf + half * tx, h + half * ty)
        dent = [a, (a[0] - pen * nx + 0.25 * half * tx, a[1] - pen * ny + 0.25 * half * ty),
                (b[0] - pen * nx - 0.25 * half * tx, b[1] - pen * ny - 0.25 * half * ty), b]
        ax.add_patch(Polygon(dent, closed=True, fc="white", ec=style.DESIGN_COLOUR, lw=1.1, ls="-",
                             hatch="////", zorder=6, label=f"predicted footprint {pen:.2f} m"))
    if bulge:
        hb = bulge_h if bulge_h is not None else h
        nx, ny = _face_normal(g.downhill_face_deg, downhill=True)
        tx, ty = -math.cos(math.radians(g.downhill_face_deg)), math.sin(math.radians(g.downhill_face_deg))
        span = min(1.5 * g.layer_thickness_m + size / 2, g.height_m / 2)
        s = np.linspace(-span, span, 41)
        amp = bulge * np.cos(np.pi * s / (2 * span)) ** 2
        xs = g.downhill_face_x(hb) + s * tx + amp * nx
        ys = hb + s * ty + amp * ny
        keep = (ys >= 0) & (ys <= g.height_m)
        ax.plot(xs[keep], ys[keep], color=style.DESIGN_COLOUR, lw=1.3, ls="--", zorder=6,
                label=f"predicted bulging {bulge:.2f} m")


def _draw_dimensions(ax, g, h) -> None:
    H, B = g.height_m, g.base_width_m
    xd_top = g.downhill_face_x(H)
    xr = B + 0.35
    _dim(ax, (xr, 0.0), (xr, H), f"H = {H:.2f} m", rotation=90)
    _dim(ax, (0.0, -0.55), (B, -0.55), f"base {B:.2f} m")
    _dim(ax, (g.uphill_face_x(H), H + 0.35), (xd_top, H + 0.35), f"crest {g.crest_width_m:.2f} m")
    ax.text(0.45, 0.12, f"{g.uphill_face_deg:.0f}°", fontsize=7.5)
    ax.text(B - 0.75, 0.12, f"{g.downhill_face_deg:.0f}°", fontsize=7.5)
    if h is not None:
        x0, x1 = g.uphill_face_x(h), g.downhill_face_x(h)
        _dim(ax, (x0, h), (x1, h), f"sp = {x1 - x0:.2f} m", offset=(0.0, 0.2))
        xc = B + 1.0  # chain dimension: impact height, then freeboard up to the crest
        _dim(ax, (xc, 0.0), (xc, h), f"h = {h:.2f} m", rotation=90)
        if H > h:
            _dim(ax, (xc, h), (xc, H), f"freeboard provided {H - h:.2f} m", rotation=90)
        ax.plot([x1, xc + 0.1], [h, h], color="#999999", lw=0.5, ls=":")
    ax.plot([xd_top, B + 1.1], [H, H], color="#999999", lw=0.5, ls=":")


def _group_names(group: np.ndarray) -> np.ndarray:
    if group.dtype.kind in "US":
        return group.astype(str)
    idx = np.clip(group.astype(int), 0, len(GROUP_NAMES) - 1)
    return np.asarray(GROUP_NAMES)[idx]


def _draw_snapshot(ax, snap: dict) -> None:
    names = _group_names(np.asarray(snap["group"]))
    d = np.hypot(snap["x1"] - snap["x0"], snap["y1"] - snap["y0"])
    soil = names == "soil"
    if soil.any():
        coll = EllipseCollection(2 * snap["r"][soil], 2 * snap["r"][soil], 0.0, units="xy",
                                 offsets=np.column_stack([snap["x1"][soil], snap["y1"][soil]]),
                                 offset_transform=ax.transData, cmap="YlOrRd", zorder=2)
        coll.set_array(d[soil])
        coll.set_clim(0.0, max(float(np.percentile(d[soil], 99)), 1e-3))
        ax.add_collection(coll)
        cb = ax.figure.colorbar(coll, ax=ax, shrink=0.7, pad=0.01)
        cb.set_label("Residual displacement [m]", fontsize=8)
    for name, c in (("geogrid", style.GEOGRID_COLOUR), ("facing", style.FACING_COLOUR),
                    ("block", style.BLOCK_COLOUR), ("wall", "#999999")):
        sel = names == name
        if sel.any():
            ax.add_collection(EllipseCollection(
                2 * snap["r"][sel], 2 * snap["r"][sel], 0.0, units="xy",
                offsets=np.column_stack([snap["x1"][sel], snap["y1"][sel]]),
                offset_transform=ax.transData, facecolors=c, edgecolors="none", zorder=3))
    ax.plot([], [], "o", color=style.GEOGRID_COLOUR, ms=4, label="geogrid disks (after impact)")
