"""What a compression test's stress–strain curve gives, for the 2D biaxial and the 3D triaxial.

A test class with `sigma3_kPa` (the target confinement) and `curve` (columns axial_strain,
sigma1_kPa, sigma3_kPa, q_kPa, in loading order) gets: the peak deviator q = sigma1 − sigma3,
sigma1 at that peak, the servo's rms error on sigma3, and the secant modulus E50 = (q_peak/2)
over the axial strain where q first reaches it (interpolated).
"""

from __future__ import annotations

import numpy as np


class CompressionReadings:
    """Readings of `self.curve` (mixin: the class provides `curve` and `sigma3_kPa`)."""

    @property
    def peak_q_kPa(self) -> float:
        return float(self.curve.q_kPa.max())

    @property
    def peak_sigma1_kPa(self) -> float:
        return float(self.curve.sigma1_kPa[self.curve.q_kPa.idxmax()])

    @property
    def sigma3_rms_error(self) -> float:
        """rms of (measured sigma3 − target)/target over the loading [-]."""
        return float(np.sqrt(np.mean(((self.curve.sigma3_kPa - self.sigma3_kPa) / self.sigma3_kPa) ** 2)))

    @property
    def E50_MPa(self) -> float:
        c = self.curve
        half = 0.5 * self.peak_q_kPa
        k = int(np.argmax(c.q_kPa.values >= half))
        e = float(np.interp(half, c.q_kPa.values[:k + 1], c.axial_strain.values[:k + 1])) if k > 0 \
            else float(c.axial_strain.values[k])
        return half / max(e, 1e-12) / 1e3
