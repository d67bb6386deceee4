"""Measured outputs of an impact (DESIGN §6), from the states before and after and the block's
time history.

Definitions
-----------
uphill_penetration_m : the uphill surface is profiled in strips along the original face (width
    one fill-disk diameter); in each strip its depth is that of the outermost material point,
    measured orthogonally to the original face. The footprint is the largest increase of that
    depth, after minus before, over the strips within one block size of the impact point.
uphill_penetration_peak_m : deepest point of the block below the original face line during the
    penetration phase (until its speed into the face is down to 5 %; not a flight over the crest).
    It is not the footprint's measure at its deepest moment (DESIGN §6 asks for "the same at the
    deepest moment"), and it can be smaller than `uphill_penetration_m` (0.082 < 0.315 m for the
    README's 5 t, 31 m/s impact at campaign resolution; 144 of the 161 default campaign rows):
    - it ends with the penetration phase (8.5 ms there), while the footprint is read at the end
      of the run: a block whose speed into the face is spent keeps its speed along the face,
      rides up it and shears the crest's uphill corner (the footprint's own measure reached
      0.061 m by the end of the penetration phase, 0.49 m at 0.22 s, 0.315 m at the end);
    - it is the block's point against the face *line*, the footprint the fill's own outer
      surface against its state before, in strips within one 3D block size (case.block.size_m,
      1.2 m there, which reaches the crest) of the impact point.
    `simulate --out` draws both against time (time_histories.png, FootprintDepth at every
    record) and prints why they differ. Defining the peak as FootprintDepth's largest value over
    the impact would make it ≥ the residual by construction, but it changes every stored peak
    (campaign rows, calibration's crater check, the gap diagnosis), so it is not done here.
downhill_displacement_m : largest outward displacement, orthogonal to the original downhill face,
    of the downhill facing, averaged over three consecutive facing disks (one disk ≈ 0.04 m can
    be knocked loose without the face moving); `..._height_m` is where it occurs.
crest_settlement_m : 90th percentile of the settlement of the disks that formed the crest.
block_stopped : the block never passed the downhill face nor went over the crest's centre line,
    and the run settled (kinetic energy < 0.5 % of the input with the block in contact): a run
    that reaches its maximum time with the block airborne or moving is not "stopped".
collapsed : the limit state, reached when any of
    - the block was not stopped;
    - the residual section at the impact height, sp − penetration − downhill displacement, is
      under COLLAPSE_RESIDUAL_FRACTION·sp (the layers there are no longer self-supporting);
    - the downhill face moved out more than COLLAPSE_DOWNHILL_FRACTION·sp (sliding of layers);
    - geogrids ruptured in COLLAPSE_RUPTURED_LAYERS layers or more.
"""

from __future__ import annotations

import math

import numpy as np

from embank_design.config import CaseSpec
from embank_design.dem import state as st

COLLAPSE_RESIDUAL_FRACTION = 0.25
COLLAPSE_DOWNHILL_FRACTION = 0.5
COLLAPSE_RUPTURED_LAYERS = 2


def _uphill_frame(case: CaseSpec):
    a = math.radians(case.embankment.geometry.uphill_face_deg)
    return np.array([math.sin(a), -math.cos(a)]), np.array([math.cos(a), math.sin(a)])


def surface_profile(xy: np.ndarray, r: np.ndarray, n_in: np.ndarray, t_up: np.ndarray, s_bins: np.ndarray) -> np.ndarray:
    """Depth (along n_in) of the outermost material in each strip [s_k, s_k+1) along t_up."""
    depth = xy @ n_in - r
    s = xy @ t_up
    k = np.digitize(s, s_bins) - 1
    prof = np.full(len(s_bins) - 1, np.nan)
    ok = (k >= 0) & (k < len(prof))
    for kk in np.unique(k[ok]):
        prof[kk] = depth[ok][k[ok] == kk].min()
    return prof


class FootprintDepth:
    """The footprint's depth of `uphill_penetration_m` for any state of the material: the
    largest increase, over the strips within one block size of the impact point, of the
    outermost material's depth below the original face, against the state `before`."""

    def __init__(self, case: CaseSpec, before: dict, strip_m: float):
        self.n_in, self.t_up = _uphill_frame(case)
        h = case.impact_height_m
        s_imp = np.array([h / math.tan(math.radians(case.embankment.geometry.uphill_face_deg)), h]) @ self.t_up
        half = case.block.size_m
        self.bins = np.arange(s_imp - half, s_imp + half + strip_m, strip_m)
        self.p0 = surface_profile(before["xy"], before["r"], self.n_in, self.t_up, self.bins)

    def __call__(self, xy: np.ndarray, r: np.ndarray) -> float:
        inc = surface_profile(xy, r, self.n_in, self.t_up, self.bins) - self.p0
        inc = inc[np.isfinite(inc)]
        return float(max(inc.max(), 0.0)) if len(inc) else 0.0


def uphill_penetration(case: CaseSpec, before: dict, after: dict, strip_m: float) -> float:
    # the outer surface only: the material's outermost point in each strip (the block is excluded)
    return FootprintDepth(case, before, strip_m)(after["xy"], after["r"])


def block_depth(case: CaseSpec, member_xy: np.ndarray, member_r: float) -> float:
    """Deepest point of the block below the original uphill face [m]."""
    n_in, _ = _uphill_frame(case)
    return float(np.max(member_xy @ n_in + member_r))


def downhill_displacement(case: CaseSpec, xy0: np.ndarray, xy1: np.ndarray, y0: np.ndarray) -> tuple[float, float]:
    """(largest outward displacement [m], height where it occurs [m]) of the downhill facing."""
    a = math.radians(case.embankment.geometry.downhill_face_deg)
    n_out = np.array([math.sin(a), math.cos(a)])
    if len(y0) < 3:
        return 0.0, 0.0
    order = np.argsort(y0)
    u = ((xy1 - xy0) @ n_out)[order]
    smooth = np.convolve(u, np.ones(3) / 3.0, mode="valid")
    k = int(np.argmax(smooth))
    return float(max(smooth[k], 0.0)), float(y0[order][k + 1])


def crest_settlement(y0: np.ndarray, y1: np.ndarray) -> float:
    if len(y0) == 0:
        return 0.0
    return float(max(np.percentile(y0 - y1, 90), 0.0))


FORCE_WINDOW_S = 0.005   # moving-average window of the block's contact force [s]


def impact_force(t: np.ndarray, vx: np.ndarray, vy: np.ndarray, v_in: np.ndarray, mass_kg: float,
                 g: float) -> tuple[float, float, float]:
    """(peak contact force on the block [N/m], impact duration [s], end of the penetration phase
    [s]) from its velocity history (DESIGN §6).

    F = M·|dv/dt − g|, smoothed by a FORCE_WINDOW_S moving average; first contact is the first
    record where the smoothed force exceeds 1 % of its peak; the duration runs from first
    contact until the block's speed into the face `v_in` has fallen to 5 % of its value at
    first contact (not the first force spike). If it never does, the duration runs to the end."""
    if len(t) < 3:
        return 0.0, 0.0, float(t[-1]) if len(t) else 0.0
    dt = np.diff(t)
    ax = np.diff(vx) / dt
    ay = np.diff(vy) / dt + g
    f = mass_kg * np.hypot(ax, ay)
    n_win = max(1, int(round(FORCE_WINDOW_S / float(np.median(dt)))))
    fs = np.convolve(f, np.ones(n_win) / n_win, mode="same") if len(f) >= n_win else f
    peak = float(fs.max())
    tm = 0.5 * (t[1:] + t[:-1])
    first = int(np.argmax(fs > 0.01 * peak)) if peak > 0 else 0
    t0 = float(tm[first])
    k0 = int(np.searchsorted(t, t0))
    v0 = float(v_in[min(k0, len(v_in) - 1)])
    later = np.nonzero((t > t0) & (v_in <= 0.05 * v0))[0] if v0 > 0 else np.zeros(0, int)
    t_end = float(t[later[0]]) if len(later) else float(t[-1])
    return peak, t_end - t0, t_end


def is_collapsed(stopped: bool, sp: float, penetration: float, downhill: float, ruptured_layers: int) -> bool:
    return (not stopped
            or sp - penetration - downhill < COLLAPSE_RESIDUAL_FRACTION * sp
            or downhill > COLLAPSE_DOWNHILL_FRACTION * sp
            or ruptured_layers >= COLLAPSE_RUPTURED_LAYERS)


MATERIAL_GROUPS = (st.GROUP_SOIL, st.GROUP_GEOGRID, st.GROUP_FACING)
