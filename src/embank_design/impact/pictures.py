"""Write the pictures of a simulated impact and its snapshot (npz) to a folder."""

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


def write_pictures(run: ImpactRun, out_dir: str | Path) -> list[Path]:
    from embank_design.plots.impact_snapshots import plot_after, plot_before, plot_histories
    from embank_design.plots.style import FULL_WIDTH_IN, apply_style

    import matplotlib.pyplot as plt

    apply_style()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    g = run.case.embankment.geometry
    xlim = (-1.5, g.base_width_m + 1.5)
    ylim = (-0.2, g.height_m + 0.8)
    paths = []
    fig, axes = plt.subplots(2, 1, figsize=(FULL_WIDTH_IN, FULL_WIDTH_IN * 1.1), layout="constrained")
    plot_before(axes[0], run.before, xlim, ylim)
    path = np.c_[run.history["bx"], run.history["by"]]
    plot_after(axes[1], run.before, run.after, run.broken_bonds_xy, path, xlim, ylim)
    p = out / "section_before_after.png"
    fig.savefig(p, dpi=200)
    plt.close(fig)
    paths.append(p)
    fig, axes = plt.subplots(3, 1, figsize=(FULL_WIDTH_IN, FULL_WIDTH_IN * 1.2), sharex=True, layout="constrained")
    plot_histories(axes, run.history)
    p = out / "time_histories.png"
    fig.savefig(p, dpi=160)
    plt.close(fig)
    paths.append(p)
    paths.append(write_snapshot(run, out / "snapshot.npz"))
    p = out / "outputs.json"
    p.write_text(json.dumps(run.outputs, indent=1, default=float))
    paths.append(p)
    return paths
