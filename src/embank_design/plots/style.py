"""The one chart style: fonts, colours, sizes and saving rules shared by every figure.

Sized for print: a full-width chart is 170 mm wide (A4 with 20 mm margins), fonts 9–10 pt at
that size, so the charts stay legible when a report is printed.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (backend first; rc_context only)
from matplotlib.figure import Figure  # noqa: E402

MM = 1.0 / 25.4  # inch per millimetre
FULL_WIDTH_IN = 170 * MM
HALF_WIDTH_IN = 82 * MM
PNG_DPI = 180

# Colour-blind-safe cycle (Okabe & Ito 2008), fixed so a shape or mass keeps its colour everywhere.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
SHAPE_MARKERS = {"cubic": "s", "spherical": "o"}
DESIGN_COLOUR = "#C0002A"  # "this design" marks in report charts
BAND_COLOUR = "#BBBBBB"

# Section drawing colours
SOIL_COLOUR = "#E8D9B5"
LAYER_LINE_COLOUR = "#A08C60"
GEOGRID_COLOUR = "#2E7D32"
FACING_COLOUR = "#555555"
BLOCK_COLOUR = "#7A7A7A"

RC = {
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "axes.grid": True,
    "grid.color": "#DDDDDD",
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.linewidth": 0.8,
    "lines.linewidth": 1.4,
    "lines.markersize": 5,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.04,
    "svg.fonttype": "none",  # text stays text in SVG
    "svg.hashsalt": "embank-design",  # stable SVG ids, so regenerated charts diff cleanly
}


def apply_style() -> None:
    """Make the house style the matplotlib default (charts are drawn in several steps, and
    legends or colorbars added after the figure is created must pick it up too)."""
    matplotlib.rcParams.update(RC)


apply_style()


def new_figure(width_in: float = FULL_WIDTH_IN, aspect: float = 0.55,
               ncols: int = 1) -> tuple[Figure, list]:
    """A figure in the house style with `ncols` axes side by side; returns (fig, [axes])."""
    fig = Figure(figsize=(width_in, width_in * aspect), layout="constrained")
    axes = [fig.add_subplot(1, ncols, i + 1) for i in range(ncols)]
    for ax in axes:
        ax.set_axisbelow(True)
    return fig, axes


def colour(i: int) -> str:
    return PALETTE[i % len(PALETTE)]


def style_context():
    """Context manager for drawing and saving in the house style."""
    return plt.rc_context(RC)


def legend_outside(ax, fontsize: float = 6.5) -> None:
    """The axes' legend below the plot, off the data."""
    handles, labels = ax.get_legend_handles_labels()
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    if handles:
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2,
                  fontsize=fontsize, frameon=False)
