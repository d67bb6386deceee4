"""Write the pictures of a simulated impact, the numbers beside each, and its snapshot (npz).

section_before_after.png + .json : the section before and after on one extent (section_numbers)
time_histories.png + .csv        : the time histories from first contact (history_table)
snapshot.npz, outputs.json       : the states and the measured outputs
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from embank_design.impact.runner import ImpactRun


def write_snapshot(run: ImpactRun, path: Path) -> Path:
    """x0, y0, x1, y1, r, group (int: soil, geogrid, facing, block, wall) of the material disks."""
    b, a = run.before, run.after
    np.savez_compressed(path, x0=b["xy"][:, 0], y0=b["xy"][:, 1], x1=a["xy"][:, 0], y1=a["xy"][:, 1],
                        r=b["r"], group=b["group"], block_x=a["block_xy"][:, 0], block_y=a["block_xy"][:, 1],
                        broken_x=run.broken_bonds_xy[:, 0], broken_y=run.broken_bonds_xy[:, 1])
    return path


def block_clearance_m(after: dict) -> float:
    """Gap [m] between the block and the nearest material or foundation disk at the end (0 when
    touching): a block thrown back that ended the run in flight (ended_by 'clear') shows it."""
    from scipy.spatial import cKDTree  # noqa: PLC0415

    xy, r = after["xy"], after["r"]
    dist, k = cKDTree(xy).query(after["block_xy"], k=min(8, len(xy)))
    gap = dist - r[k] - after["block_r"]
    return float(max(gap.min(), 0.0))


def penetration_note(outputs: dict, hist: dict | None = None) -> str:
    """Why `uphill_penetration_peak_m` can be smaller than `uphill_penetration_m`: the two are
    different measures (impact/metrics.py); with a footprint history, what the residual's own
    measure reached during the penetration phase."""
    peak, res = outputs["uphill_penetration_peak_m"], outputs["uphill_penetration_m"]
    text = (f"uphill_penetration_peak_m {peak:.3f} m is the block's deepest point below the original face line "
            f"up to the end of the penetration phase; uphill_penetration_m {res:.3f} m is the residual footprint, "
            "the largest drop of the fill's own outer surface within one block size of the impact point, "
            "at the end of the run. They are different measures: the fill's surface can stand outside the "
            "face line, and the face keeps moving after the block stops (slumping, the block rolling down it).")
    fp = np.asarray((hist or {}).get("footprint", []), float)
    if len(fp) == len(np.asarray((hist or {}).get("t", []))) and len(fp):
        t = np.asarray(hist["t"])
        sel = t <= float(hist["penetration_end_s"]) + 1e-12
        text += (f" The footprint's own measure reached {fp[sel].max():.3f} m by the end of the penetration phase "
                 f"(t = {float(hist['penetration_end_s']):.3f} s) and {fp.max():.3f} m at its largest "
                 f"(t = {float(t[int(np.argmax(fp))]):.3f} s).")
    return text


def section_numbers(run: ImpactRun, xlim, ylim) -> dict:
    """The numbers the section picture draws (the JSON beside section_before_after.png)."""
    from embank_design.embankment.builder import ROLE_NAMES  # noqa: PLC0415
    from embank_design.plots.impact_snapshots import BROKEN_STYLE, REINFORCEMENT_BREAK_STYLE

    a, out = run.after, run.outputs
    role = run.broken_bonds_role if run.broken_bonds_role is not None else np.zeros(0, int)
    names, counts = np.unique(role, return_counts=True)
    centre = a.get("block_centre")
    if centre is None:
        centre = np.array([run.history["bx"][-1], run.history["by"][-1]])
    return {
        "xlim_m": list(xlim), "ylim_m": list(ylim),
        "time_s": float(a.get("t_s", run.outputs.get("impact_time_s", 0.0))), "ended_by": out.get("ended_by"),
        "block_centre_m": [float(centre[0]), float(centre[1])],
        "block_clearance_m": block_clearance_m(a),
        "broken_bonds": int(len(run.broken_bonds_xy)),
        "broken_bonds_by_role": {ROLE_NAMES[int(k)] if int(k) < len(ROLE_NAMES) else str(int(k)): int(c)
                                 for k, c in zip(names, counts)},
        "broken_bond_style": BROKEN_STYLE, "reinforcement_break_style": REINFORCEMENT_BREAK_STYLE,
        "uphill_penetration_m": out.get("uphill_penetration_m"),
        "uphill_penetration_peak_m": out.get("uphill_penetration_peak_m"),
        "penetration_note": penetration_note(out, run.history),
    }


def after_title(numbers: dict) -> str:
    """The after panel's title: when, why the run ended, and a block in flight said so."""
    t = f"After impact: t = {numbers['time_s']:.2f} s after release, run ended by '{numbers['ended_by']}'"
    if numbers["block_clearance_m"] > 0.05:
        t += f"\nthe block, thrown back, is drawn where it is: in flight, {numbers['block_clearance_m']:.2f} m clear"
    return t


def section_area_m2(geometry) -> float:
    h = geometry.height_m
    return 0.5 * h * (geometry.base_width_m + geometry.thickness_at(h))


def section_figure(run: ImpactRun):
    """(figure, numbers): the section before and after on one extent, and the numbers drawn."""
    from embank_design.embankment.builder import ROLE_ANCHOR, ROLE_FACING, ROLE_GEOGRID  # noqa: PLC0415
    from embank_design.plots.impact_snapshots import (BROKEN_STYLE, mark_cover_fraction, plot_after, plot_before,
                                                      section_extent, section_outline)
    from embank_design.plots.style import FULL_WIDTH_IN, apply_style

    import matplotlib.pyplot as plt

    apply_style()
    g = run.case.embankment.geometry
    xlim, ylim = section_extent(g, run.after["block_xy"])
    numbers = section_numbers(run, xlim, ylim)
    fig, axes = plt.subplots(2, 1, figsize=(FULL_WIDTH_IN, FULL_WIDTH_IN * 1.15), sharex=True, sharey=True,
                             layout="constrained")
    plot_before(axes[0], run.before, xlim, ylim)
    path = np.c_[run.history["bx"], run.history["by"]]
    coll = plot_after(axes[1], run.before, run.after, run.broken_bonds_xy, path, xlim, ylim,
                      broken_role=run.broken_bonds_role, reinforcement_roles=(ROLE_GEOGRID, ROLE_FACING, ROLE_ANCHOR),
                      outline=section_outline(g), title=after_title(numbers))
    fig.colorbar(coll, ax=list(axes), label="fill displacement [m]", shrink=0.5, location="right")
    n_light = int(np.sum(~np.isin(run.broken_bonds_role, (ROLE_GEOGRID, ROLE_FACING, ROLE_ANCHOR)))) \
        if run.broken_bonds_role is not None else numbers["broken_bonds"]
    numbers["broken_bond_cover_fraction"] = mark_cover_fraction(axes[1], n_light, BROKEN_STYLE["ms"],
                                                                section_area_m2(g))
    return fig, numbers


def history_figure(run: ImpactRun):
    """(figure, table): the time histories from first contact, the impact zoomed on the left."""
    from embank_design.plots.impact_snapshots import history_table, impact_window, plot_histories
    from embank_design.plots.style import FULL_WIDTH_IN, apply_style

    import matplotlib.pyplot as plt

    apply_style()
    table = history_table(run.history)
    fig, axes = plt.subplots(3, 2, figsize=(FULL_WIDTH_IN * 1.3, FULL_WIDTH_IN * 1.0), layout="constrained")
    plot_histories(axes, table, impact_window(run.history))
    return fig, table


def write_pictures(run: ImpactRun, out_dir: str | Path) -> list[Path]:
    """The pictures of `run` in `out_dir`, each with its numbers beside it (module docstring)."""
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "section_before_after.png", out / "section_before_after.json",
             out / "time_histories.png", out / "time_histories.csv"]
    fig, numbers = section_figure(run)
    fig.savefig(paths[0], dpi=200)
    plt.close(fig)
    paths[1].write_text(json.dumps(numbers, indent=1, default=float) + "\n")
    fig, table = history_figure(run)
    fig.savefig(paths[2], dpi=160)
    plt.close(fig)
    table.to_csv(paths[3], index=False, float_format="%.6g")
    paths.append(write_snapshot(run, out / "snapshot.npz"))
    p = out / "outputs.json"
    p.write_text(json.dumps(run.outputs, indent=1, default=float))
    paths.append(p)
    return paths
