"""The pictures of a 3D impact (DESIGN §6 "In 3D"), each with the numbers it draws beside it.

section_z0_before_after.png + .json : the section z = 0 (the block's plane, the strip of
    metrics3d.SECTION_STRIP fill radii) before and after: spheres drawn at their size, coloured
    by kind before and by displacement after, the geogrid and facing nodes dark, the block's
    outline and path; bonds broken in the strip as small light marks (fill) and red crosses
    (geogrid, facing, anchors), so that they don't hide the section
downhill_map.png + .csv : the downhill face's outward displacement over (z, height)
crater_map.png + .csv : the uphill surface's depth increase over (z, distance up the face)
time_histories.png + .csv : from first contact: the contact force on the (whole) block, its
    speed, its depth below the original face and the footprint's, the energy split
outputs.json : the measured outputs
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from embank_design.dem3d import state as st
from embank_design.embankment.segment3d import ROLE_ANCHOR, ROLE_FACING, ROLE_GEOGRID
from embank_design.impact import metrics3d as m3
from embank_design.impact.metrics import FORCE_WINDOW_S
from embank_design.impact.runner3d import Impact3D

GROUP_COLOURS = {st.GROUP_SOIL: "#c8b48c", st.GROUP_GEOGRID: "#1f3b73", st.GROUP_FACING: "#333333"}
REINFORCEMENT = (ROLE_GEOGRID, ROLE_FACING, ROLE_ANCHOR)


def _circles(ax, x, y, r, colours):
    from matplotlib.collections import EllipseCollection  # noqa: PLC0415

    coll = EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy", offsets=np.c_[x, y],
                             offset_transform=ax.transData, facecolors=colours, edgecolors="none")
    ax.add_collection(coll)
    return coll


def _block_outline(corners: np.ndarray):
    """The block's outline in (x, y): the convex hull of its corners' projection."""
    from scipy.spatial import ConvexHull  # noqa: PLC0415

    xy = corners[:, :2]
    if len(xy) < 3:
        return xy
    hull = ConvexHull(xy)
    return xy[np.r_[hull.vertices, hull.vertices[0]]]


def section_figure(run: Impact3D):
    """(figure, numbers) of the section z = 0 before and after."""
    import matplotlib.pyplot as plt  # noqa: PLC0415
    from matplotlib import cm, colors  # noqa: PLC0415

    from embank_design.plots.style import FULL_WIDTH_IN, apply_style  # noqa: PLC0415

    apply_style()
    b, a = run.before, run.after
    r_max = float(b["r"][b["group"] == st.GROUP_SOIL].max())
    z_c = run.maps["z_c"]
    sel0 = m3.in_section(b["z"], z_c, r_max)
    sel1 = m3.in_section(a["z"], z_c, r_max)
    g = run.case.embankment.geometry
    hist = run.history
    bx, by = np.asarray(hist["bx"]), np.asarray(hist["by"])
    outline = _block_outline(a["block_corners"])
    xlim = (min(-0.5, float(bx.min()) - run.case.block.size_m), g.base_width_m + 0.5)
    ylim = (-0.3, max(g.height_m, float(by.max()) + run.case.block.size_m) + 0.3)
    fig, axes = plt.subplots(2, 1, figsize=(FULL_WIDTH_IN, FULL_WIDTH_IN * 1.2), sharex=True,
                             sharey=True, layout="constrained")
    col0 = [GROUP_COLOURS.get(int(k), "#999999") for k in b["group"][sel0]]
    _circles(axes[0], b["x"][sel0], b["y"][sel0], b["r"][sel0], col0)
    axes[0].set_title(f"Section z = {z_c:.2f} m before impact (strip |z - z_c| < "
                      f"{m3.SECTION_STRIP * r_max:.2f} m)")
    u = np.sqrt((a["x"] - b["x"]) ** 2 + (a["y"] - b["y"]) ** 2 + (a["z"] - b["z"]) ** 2)
    u_top = max(float(np.percentile(u[sel1], 99)), 1e-3) if sel1.any() else 1.0
    norm = colors.Normalize(0.0, u_top)
    cmap = plt.get_cmap("viridis")
    col1 = [GROUP_COLOURS[int(k)] if int(k) != st.GROUP_SOIL else cmap(norm(v))
            for k, v in zip(a["group"][sel1], u[sel1])]
    _circles(axes[1], a["x"][sel1], a["y"][sel1], a["r"][sel1], col1)
    axes[1].plot(outline[:, 0], outline[:, 1], color="#b22222", lw=1.5, label="block")
    axes[1].plot(bx, by, color="#b22222", lw=0.6, ls=":", label="block centre path")
    xyz = run.broken_bonds_xyz if run.broken_bonds_xyz is not None else np.zeros((0, 3))
    role = run.broken_bonds_role if run.broken_bonds_role is not None else np.zeros(0, int)
    strip = m3.in_section(xyz[:, 2], z_c, r_max) if len(xyz) else np.zeros(0, bool)
    reinf = np.isin(role, REINFORCEMENT)
    if np.any(strip & ~reinf):
        axes[1].plot(xyz[strip & ~reinf, 0], xyz[strip & ~reinf, 1], ".", ms=1.5, color="#ffffff",
                     alpha=0.5, label="fill bond broken")
    if np.any(strip & reinf):
        axes[1].plot(xyz[strip & reinf, 0], xyz[strip & reinf, 1], "x", ms=4, color="#d62728",
                     label="geogrid / facing strand broken")
    out = run.outputs
    axes[1].set_title(f"After: t = {a['t_s']:.2f} s, ended by '{out['ended_by']}'; footprint "
                      f"{out['uphill_penetration_m']:.2f} m, bulging "
                      f"{out['downhill_displacement_m']:.3f} m")
    for ax in axes:
        for x_of in (g.uphill_face_x, g.downhill_face_x):
            ax.plot([x_of(0.0), x_of(g.height_m)], [0.0, g.height_m], color="#888888", lw=0.6,
                    ls="--")
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal")
        ax.set_ylabel("y [m]")
    axes[1].set_xlabel("x [m]")
    axes[1].legend(loc="upper right", fontsize=6)
    fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes[1],
                 label="fill displacement [m]", shrink=0.8)
    numbers = {"z_c_m": z_c, "strip_half_width_m": m3.SECTION_STRIP * r_max,
               "spheres_drawn_before": int(sel0.sum()), "spheres_drawn_after": int(sel1.sum()),
               "broken_bonds_in_strip": int(strip.sum()),
               "broken_reinforcement_in_strip": int(np.sum(strip & reinf)),
               "broken_bonds_total": int(len(xyz)), "block_outline_m": outline.tolist(),
               "displacement_colour_top_m": u_top, "time_s": float(a["t_s"]),
               "uphill_penetration_m": out["uphill_penetration_m"],
               "downhill_displacement_m": out["downhill_displacement_m"]}
    return fig, numbers


def _map_figure(x, y, values, xlabel, ylabel, label, title):
    import matplotlib.pyplot as plt  # noqa: PLC0415

    from embank_design.plots.style import FULL_WIDTH_IN, apply_style  # noqa: PLC0415

    apply_style()
    fig, ax = plt.subplots(figsize=(FULL_WIDTH_IN, FULL_WIDTH_IN * 0.6), layout="constrained")
    dx = float(np.median(np.diff(x))) if len(x) > 1 else m3.MAP_BIN_M
    dy = float(np.median(np.diff(y))) if len(y) > 1 else m3.MAP_BIN_M
    im = ax.imshow(values, origin="lower", aspect="equal", cmap="magma",
                   extent=(x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2))
    fig.colorbar(im, ax=ax, label=label, shrink=0.8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    return fig


def _map_table(x, y, values, xname, yname, vname) -> pd.DataFrame:
    X, Y = np.meshgrid(x, y)
    return pd.DataFrame({xname: X.ravel(), yname: Y.ravel(), vname: values.ravel()})


def history_table(run: Impact3D) -> pd.DataFrame:
    """From first contact: block contact force [kN] (whole block, FORCE_WINDOW_S average), speed
    [m/s], its depth below the original face [m], the footprint depth [m] (pictures only), the
    energy split (fractions of the input)."""
    h = run.history
    t = np.asarray(h["t"])
    m_half = run.case.block.mass_kg * (1.0 if run.maps["full"] else 0.5)
    vx, vy = np.asarray(h["bvx"]), np.asarray(h["bvy"])
    force = np.zeros_like(t)
    if len(t) > 2:
        dt = np.diff(t)
        f = m_half * np.hypot(np.diff(vx) / dt, np.diff(vy) / dt + 9.81)
        n = max(1, int(round(FORCE_WINDOW_S / float(np.median(dt)))))
        fs = np.convolve(f, np.ones(n) / n, mode="same") if len(f) >= n else f
        force[1:] = fs * h["force_scale"] / 1e3
    t0 = float(h["first_contact_s"])
    df = pd.DataFrame({"t_s": t - t0, "force_kN": force, "speed_m_s": np.hypot(vx, vy),
                       "block_depth_m": np.asarray(h["depth"]),
                       "face_disp_m": np.asarray(h["face_disp"])})
    fp = np.asarray(h.get("footprint", []), float)
    if len(fp) == len(t):
        df["footprint_m"] = fp
    for k in ("kinetic", "friction", "damping", "bond_breakage", "elastic", "gravity"):
        pts = np.asarray(h.get(k, []), float).reshape(-1, 2)
        if len(pts):
            df[f"energy_{k}"] = np.interp(t, pts[:, 0], pts[:, 1])
    return df[df["t_s"] >= -0.005].reset_index(drop=True)


def history_figure(run: Impact3D):
    import matplotlib.pyplot as plt  # noqa: PLC0415

    from embank_design.plots.style import FULL_WIDTH_IN, apply_style  # noqa: PLC0415

    apply_style()
    df = history_table(run)
    fig, axes = plt.subplots(2, 2, figsize=(FULL_WIDTH_IN * 1.3, FULL_WIDTH_IN * 0.9),
                             layout="constrained")
    t = df["t_s"]
    axes[0, 0].plot(t, df["force_kN"])
    axes[0, 0].set_ylabel("contact force on block [kN]")
    axes[0, 1].plot(t, df["speed_m_s"])
    axes[0, 1].set_ylabel("block speed [m/s]")
    axes[1, 0].plot(t, df["block_depth_m"], label="block below face line")
    if "footprint_m" in df:
        axes[1, 0].plot(t, df["footprint_m"], label="footprint (z = 0)")
    axes[1, 0].plot(t, df["face_disp_m"], label="downhill face, largest node")
    axes[1, 0].set_ylabel("depth / displacement [m]")
    axes[1, 0].legend(fontsize=6)
    for k in ("kinetic", "friction", "damping", "bond_breakage", "elastic", "gravity"):
        if f"energy_{k}" in df:
            axes[1, 1].plot(t, df[f"energy_{k}"], label=k)
    axes[1, 1].set_ylabel("fraction of input energy")
    axes[1, 1].legend(fontsize=6)
    dur = run.outputs["impact_duration_s"]
    for ax in axes.ravel():
        ax.axvline(dur, color="#888888", lw=0.6, ls=":")
        ax.set_xlabel("time from first contact [s]")
    return fig, df


def write_pictures3d(run: Impact3D, out_dir: str | Path) -> list[Path]:
    """The pictures of `run` in `out_dir` (module docstring); returns the paths written."""
    import matplotlib.pyplot as plt  # noqa: PLC0415

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    fig, numbers = section_figure(run)
    p = out / "section_z0_before_after.png"
    fig.savefig(p, dpi=200)
    plt.close(fig)
    (out / "section_z0_before_after.json").write_text(json.dumps(numbers, indent=1, default=float))
    paths += [p, out / "section_z0_before_after.json"]
    d = run.maps.get("downhill")
    if d is not None:
        fig = _map_figure(d["z_m"], d["height_m"], d["displacement_m"], "z [m]", "height [m]",
                          "outward displacement [m]", "Downhill face: displacement orthogonal "
                          "to the face")
        p = out / "downhill_map.png"
        fig.savefig(p, dpi=160)
        plt.close(fig)
        _map_table(d["z_m"], d["height_m"], d["displacement_m"], "z_m", "height_m",
                   "displacement_m").to_csv(out / "downhill_map.csv", index=False)
        paths += [p, out / "downhill_map.csv"]
    c = run.maps["crater"]
    fig = _map_figure(c["z_m"], c["s_m"], c["depth_m"].T, "z [m]", "distance up the face [m]",
                      "depth increase [m]", "Uphill crater: surface depth increase")
    p = out / "crater_map.png"
    fig.savefig(p, dpi=160)
    plt.close(fig)
    _map_table(c["z_m"], c["s_m"], c["depth_m"].T, "z_m", "s_m", "depth_m").to_csv(
        out / "crater_map.csv", index=False)
    paths += [p, out / "crater_map.csv"]
    fig, table = history_figure(run)
    p = out / "time_histories.png"
    fig.savefig(p, dpi=160)
    plt.close(fig)
    table.to_csv(out / "time_histories.csv", index=False, float_format="%.6g")
    paths += [p, out / "time_histories.csv"]
    p = out / "outputs.json"
    p.write_text(json.dumps(run.outputs, indent=1, default=float))
    paths.append(p)
    return paths
