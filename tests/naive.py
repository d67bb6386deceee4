"""Brute-force references for the fast paths (O(N²), for tests only)."""

import numpy as np


def pairs_within_gap(x: np.ndarray, y: np.ndarray, r: np.ndarray, gap: float) -> set:
    """All pairs (i, j), i < j, whose surfaces are closer than `gap` [m]."""
    out = set()
    for i in range(len(x)):
        d = np.hypot(x[i + 1:] - x[i], y[i + 1:] - y[i]) - r[i + 1:] - r[i]
        for k in np.nonzero(d < gap)[0]:
            out.add((i, i + 1 + int(k)))
    return out


def disks_near_segment(x: np.ndarray, y: np.ndarray, r: np.ndarray, p0, p1, gap: float) -> set:
    """Disks whose surface is closer than `gap` [m] to the segment p0–p1 (or to its end points)."""
    out = set()
    (x0, y0), (x1, y1) = p0, p1
    ex, ey = x1 - x0, y1 - y0
    L2 = ex * ex + ey * ey
    for i in range(len(x)):
        s = 0.0 if L2 == 0.0 else min(1.0, max(0.0, ((x[i] - x0) * ex + (y[i] - y0) * ey) / L2))
        if np.hypot(x[i] - x0 - s * ex, y[i] - y0 - s * ey) - r[i] < gap:
            out.add(i)
    return out
