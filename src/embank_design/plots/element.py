"""Element-test chart: biaxial curves, Mohr–Coulomb envelope, direct shear and chain tension."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from embank_design.plots import style


def plot_element_tests(biaxial: pd.DataFrame, peaks: pd.DataFrame, phi_deg: float, c_kPa: float,
                       shear: pd.DataFrame, tension: pd.DataFrame) -> Figure:
    """biaxial: sigma3_kPa, axial_strain, q_kPa, volumetric_strain; peaks: sigma3_kPa,
    peak_sigma1_kPa; shear: sigma_n_target_kPa, displacement_m, tau_kPa; tension: strain,
    force_kN_m."""
    fig = Figure(figsize=(style.FULL_WIDTH_IN, style.FULL_WIDTH_IN * 0.62), layout="constrained")
    axs = [fig.add_subplot(2, 3, k + 1) for k in range(5)]
    for k, (s3, g) in enumerate(biaxial.groupby("sigma3_kPa")):
        axs[0].plot(100 * g.axial_strain, g.q_kPa, color=style.colour(k), label=f"σ3 = {s3:g} kPa")
        axs[1].plot(100 * g.axial_strain, 100 * g.volumetric_strain, color=style.colour(k))
    axs[0].set(xlabel="axial strain [%]", ylabel="deviator q [kPa]", title="Biaxial (plane strain)")
    axs[0].legend()
    axs[1].set(xlabel="axial strain [%]", ylabel="volumetric strain [%] (+ compression)", title="Volume change")
    ax = axs[2]
    smax = 0.0
    for k, row in enumerate(peaks.itertuples()):
        centre, radius = 0.5 * (row.peak_sigma1_kPa + row.sigma3_kPa), 0.5 * (row.peak_sigma1_kPa - row.sigma3_kPa)
        a = np.linspace(0, math.pi, 100)
        ax.plot(centre + radius * np.cos(a), radius * np.sin(a), color=style.colour(k))
        smax = max(smax, row.peak_sigma1_kPa)
    s = np.linspace(0, smax, 10)
    ax.plot(s, c_kPa + s * math.tan(math.radians(phi_deg)), color="k", ls="--",
            label=f"φ = {phi_deg:.1f}°, c = {c_kPa:.1f} kPa")
    ax.set(xlabel="σ [kPa]", ylabel="τ [kPa]", title="Mohr–Coulomb (peaks)", aspect="equal")
    ax.set_ylim(0, None)
    ax.legend()
    for k, (sn, g) in enumerate(shear.groupby("sigma_n_target_kPa")):
        axs[3].plot(1000 * g.displacement_m, g.tau_kPa / g.sigma_n_kPa, color=style.colour(k), label=f"σn = {sn:g} kPa")
    axs[3].axhline(0.46 * 0.65, color=style.BAND_COLOUR, ls="--", label="target 0.46×0.65")
    axs[3].set(xlabel="shear displacement [mm]", ylabel="τ/σn [-]", title="Fill on geogrid (direct shear)")
    axs[3].legend()
    axs[4].plot(100 * tension.strain, tension.force_kN_m, color=style.colour(0))
    axs[4].axhline(50.0, color=style.BAND_COLOUR, ls="--")
    axs[4].axvline(11.0, color=style.BAND_COLOUR, ls="--")
    axs[4].set(xlabel="strain [%]", ylabel="force [kN/m]", title="Geogrid chain tension")
    return fig
