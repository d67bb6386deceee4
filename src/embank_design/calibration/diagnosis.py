"""Why a calibration does not reach its target: one Meano (PFC-CAL) impact looked at closely.

`diagnose_case` runs the calibration case of a slice model with the regional energy ledger
(impact/ledger_regions.py) and snapshots at SNAPSHOT_TIMES, and writes to a folder:
`diagnosis_<model>_<parameter>.json` (outputs, where the energy went, what broke first and when)
and `sequence_<model>_<parameter>.png` (the section at each snapshot time, disks coloured by
displacement, bonds broken so far marked). Command: `embank-design calibrate diagnose`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

SNAPSHOT_TIMES = (0.005, 0.02, 0.1, 0.4, 1.0, 3.0)


def diagnose_case(slice_model: str, parameter: float, out_dir: Path, resolution: str = "campaign", seed: int = 0,
                  materials=None, log=print) -> list[Path]:
    from embank_design.calibration.calibrate import calibration_case
    from embank_design.design.basis import write_laws
    from embank_design.embankment.materials import load
    from embank_design.impact.runner import run_impact

    mats = materials or load()
    case = calibration_case(resolution, seed, slice_model, parameter)
    run = run_impact(case, materials=mats, region_ledger=True, snapshot_times=SNAPSHOT_TIMES)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tag = f"{slice_model}_{parameter:g}"
    keep = {k: v for k, v in run.outputs.items() if k != "region_ledger"}
    doc = {"case": {"slice_model": slice_model, "parameter": parameter, "resolution": resolution, "seed": seed},
           "outputs": keep, "region_ledger": run.outputs["region_ledger"], "built": run.built.info,
           "snapshot_times_s": [t for t, _, _ in run.history["snapshots"]]}
    paths = write_laws(json.loads(json.dumps(doc, default=float)), [out / f"diagnosis_{tag}.json"])
    paths.append(plot_sequence(run, out / f"sequence_{tag}.png"))
    log(f"{slice_model} {parameter:g}: footprint {keep['uphill_penetration_m']:.2f} m, bulging "
        f"{keep['downhill_displacement_m']:.2f} m, collapsed {keep['collapsed']}")
    return paths


def plot_sequence(run, path: Path) -> Path:
    """The section at each snapshot time: disks coloured by displacement, broken bonds in red."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    from embank_design.plots.impact_snapshots import plot_particles
    from embank_design.plots.style import FULL_WIDTH_IN, apply_style

    apply_style()
    snaps = run.history["snapshots"]
    g = run.case.embankment.geometry
    n = len(snaps)
    cols = 3
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(FULL_WIDTH_IN * 1.5, FULL_WIDTH_IN * 0.45 * rows), squeeze=False)
    xy0, r = run.before["xy"], run.before["r"]
    bonds = run.built.model.bonds
    norm = Normalize(0.0, 0.5)
    for ax, (t, xy, broken) in zip(axes.flat, snaps):
        u = np.hypot(*(xy - xy0).T)
        plot_particles(ax, xy, r, u, cmap="viridis", norm=norm, edge="none")
        nb = min(len(broken), len(bonds.i))
        bb = np.nonzero(broken[:nb] == 1)[0]
        mid = 0.5 * (xy[bonds.i[bb]] + xy[bonds.j[bb]])
        ax.plot(mid[:, 0], mid[:, 1], "x", color="#d62728", ms=1.5, alpha=0.5)
        ax.set_title(f"t = {t:.3f} s, {len(bb)} bonds broken", fontsize=8)
        ax.set_xlim(-1.5, g.base_width_m + 1.5)
        ax.set_ylim(-0.2, g.height_m + 1.0)
        ax.set_aspect("equal")
        ax.set_xlabel("x downhill [m]", fontsize=7)
        ax.set_ylabel("y [m]", fontsize=7)
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=axes, shrink=0.6,
                 label="displacement [m] (capped at 0.5)")
    fig.suptitle(f"MEANO-1 (PFC-CAL) impact, slice model {run.case.slice_model}, "
                 f"parameter {run.outputs['slice_parameter']:.3g}", fontsize=9)
    fig.savefig(path, dpi=160)
    plt.close(fig)
    return path
