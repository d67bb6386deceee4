"""Element-test chart: biaxial curves, Mohr–Coulomb envelope, direct shear and chain tension."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from embank_design.plots import style


def plot_mohr_coulomb(ax, peaks: pd.DataFrame, phi_deg: float, c_kPa: float,
                      target: tuple[float, float] | None = None):
    """The peaks' Mohr circles (peaks: sigma3_kPa, peak_sigma1_kPa) and the fitted envelope
    tau = c + sigma·tan(phi); `target` (phi_deg, c_kPa) drawn dotted beside it."""
    smax = 0.0
    for k, row in enumerate(peaks.itertuples()):
        centre, radius = 0.5 * (row.peak_sigma1_kPa + row.sigma3_kPa), 0.5 * (row.peak_sigma1_kPa - row.sigma3_kPa)
        a = np.linspace(0, math.pi, 100)
        ax.plot(centre + radius * np.cos(a), radius * np.sin(a), color=style.colour(k))
        smax = max(smax, row.peak_sigma1_kPa)
    s = np.linspace(0, smax, 10)
    ax.plot(s, c_kPa + s * math.tan(math.radians(phi_deg)), color="k", ls="--",
            label=f"φ = {phi_deg:.1f}°, c = {c_kPa:.1f} kPa")
    if target is not None:
        ax.plot(s, target[1] + s * math.tan(math.radians(target[0])), color=style.BAND_COLOUR, ls=":",
                label=f"target φ = {target[0]:g}°, c = {target[1]:g} kPa")
    ax.set(xlabel="σ [kPa]", ylabel="τ [kPa]", title="Mohr–Coulomb (peaks)", aspect="equal")
    ax.set_ylim(0, 0.8 * smax)
    ax.legend(fontsize="x-small" if target else "small", loc="upper left")
    return ax


def plot_element_tests(biaxial: pd.DataFrame, peaks: pd.DataFrame, phi_deg: float, c_kPa: float,
                       shear: pd.DataFrame, tension: pd.DataFrame, interface: dict | None = None,
                       residual_from_m: float | None = None) -> Figure:
    """biaxial: sigma3_kPa, axial_strain, q_kPa, volumetric_strain; peaks: sigma3_kPa,
    peak_sigma1_kPa; shear: sigma_n_target_kPa, displacement_m, tau_kPa; tension: strain,
    force_kN_m; interface: element_interface.shear_summary (a 6th panel, tau against sigma_n);
    residual_from_m: start of the residual window, shaded [m]."""
    fig = Figure(figsize=(style.FULL_WIDTH_IN, style.FULL_WIDTH_IN * 0.62), layout="constrained")
    axs = [fig.add_subplot(2, 3, k + 1) for k in range(6 if interface else 5)]
    for k, (s3, g) in enumerate(biaxial.groupby("sigma3_kPa")):
        axs[0].plot(100 * g.axial_strain, g.q_kPa, color=style.colour(k), label=f"σ3 = {s3:g} kPa")
        axs[1].plot(100 * g.axial_strain, 100 * g.volumetric_strain, color=style.colour(k))
    axs[0].set(xlabel="axial strain [%]", ylabel="deviator q [kPa]", title="Biaxial (plane strain)")
    axs[0].set_ylim(0, 1.4 * float(biaxial.q_kPa.max()))
    axs[0].legend(fontsize="x-small", loc="upper left")
    axs[1].set(xlabel="axial strain [%]", ylabel="vol. strain [%] (+ compr.)", title="Volume change")
    plot_mohr_coulomb(axs[2], peaks, phi_deg, c_kPa)
    for k, (sn, g) in enumerate(shear.groupby("sigma_n_target_kPa")):
        axs[3].plot(1000 * g.displacement_m, g.tau_kPa / g.sigma_n_kPa, color=style.colour(k), label=f"σn = {sn:g} kPa")
    axs[3].axhline(0.46 * 0.65, color=style.BAND_COLOUR, ls="--", label="target 0.46×0.65")
    if residual_from_m is not None:
        axs[3].axvspan(1000 * residual_from_m, 1000 * shear.displacement_m.max(), color=style.BAND_COLOUR,
                       alpha=0.15, label="residual window")
    axs[3].set(xlabel="shear displacement [mm]", ylabel="τ/σn [-]", title="Fill on geogrid (direct shear)")
    ratio = shear.tau_kPa / shear.sigma_n_kPa.clip(lower=1e-9)
    axs[3].set_ylim(min(0.0, float(ratio.min())), 1.8 * float(ratio.max()))
    axs[3].legend(fontsize="x-small", loc="upper left")
    axs[4].plot(100 * tension.strain, tension.force_kN_m, color=style.colour(0))
    axs[4].axhline(50.0, color=style.BAND_COLOUR, ls="--")
    axs[4].axvline(11.0, color=style.BAND_COLOUR, ls="--")
    axs[4].set(xlabel="strain [%]", ylabel="force [kN/m]", title="Geogrid chain tension")
    if interface:
        ax = axs[5]
        rows = interface["per_normal_stress"].values()
        sn = np.array([r["sigma_n_kPa"] for r in rows])
        line = np.linspace(0.0, 1.1 * sn.max(), 10)
        for k, key, marker in ((0, "peak", "^"), (1, "residual", "o")):
            tau = [r[f"tau_{key}_kPa"] for r in rows]
            a, mu = interface[f"{key}_adhesion_kPa"], interface[f"{key}_friction"]
            ax.plot(sn, tau, marker, color=style.colour(k), label=f"{key}: a = {a:.1f} kPa, tan δ = {mu:.2f}")
            ax.plot(line, a + mu * line, color=style.colour(k), lw=0.8)
        ax.plot(line, 0.46 * 0.65 * line, color=style.BAND_COLOUR, ls="--", label="0.46×0.65")
        ax.set(xlabel="normal stress σn [kPa]", ylabel="shear stress τ [kPa]", title="Interface envelopes")
        ax.set_xlim(0, None)
        ax.set_ylim(0, None)
        ax.legend(fontsize="x-small", loc="upper left")
    return fig
