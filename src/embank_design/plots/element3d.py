"""3D element-test chart: triaxial curves, volume change and the Mohr–Coulomb envelope."""

from __future__ import annotations

import pandas as pd
from matplotlib.figure import Figure

from embank_design.plots import style
from embank_design.plots.element import plot_mohr_coulomb


def plot_triaxial3d(curves: pd.DataFrame, peaks: pd.DataFrame, phi_deg: float, c_kPa: float) -> Figure:
    """curves: sigma3_kPa (target), axial_strain, q_kPa, volumetric_strain; peaks: sigma3_kPa
    (measured at the peak), peak_sigma1_kPa."""
    fig = Figure(figsize=(style.FULL_WIDTH_IN, style.FULL_WIDTH_IN * 0.34), layout="constrained")
    axs = [fig.add_subplot(1, 3, k + 1) for k in range(3)]
    for k, (s3, g) in enumerate(curves.groupby("sigma3_target_kPa")):
        axs[0].plot(100 * g.axial_strain, g.q_kPa, color=style.colour(k), label=f"σ3 = {s3:g} kPa")
        axs[1].plot(100 * g.axial_strain, 100 * g.volumetric_strain, color=style.colour(k))
    axs[0].set(xlabel="axial strain [%]", ylabel="deviator q [kPa]", title="Triaxial (3D)")
    axs[0].set_ylim(0, 1.4 * float(curves.q_kPa.max()))
    axs[0].legend(fontsize="x-small", loc="upper left")
    axs[1].set(xlabel="axial strain [%]", ylabel="vol. strain [%] (+ compr.)", title="Volume change")
    plot_mohr_coulomb(axs[2], peaks, phi_deg, c_kPa, target=(35.0, 10.0))
    return fig
