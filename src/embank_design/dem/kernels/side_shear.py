"""Out-of-plane side shear on the disks of a slice (slice model C, DESIGN §2).

Notes
-----
A slice of width b is cut from a longer embankment; the fill beside it resists each disk's
displacement u from its pre-impact position by shear on the two side planes. Per disk a
spring-slider: F = −k·(x − a), |F| ≤ F_max, the anchor a following the disk when the cap is
reached (a plastic slip, dissipated as F_max × slip). Stiffness and cap per disk come from the
side stress tau = psi·min(G·u/l, c + K0·sigma_v·tan phi) on both side planes over the disk's
area A: k = 2·psi·G·A/(l·b), F_max = 2·psi·(c + K0·sigma_v·tan phi)·A/b (set by the caller,
impact/side_shear.py). Disks with k = 0 feel nothing.
"""

import math

import numba

from embank_design.dem.state import E_SIDE_SHEAR


@numba.njit(cache=True)
def side_shear_forces(d, side, ledger):
    """Add the side-shear drag of every disk with k > 0; book plastic slip in the ledger."""
    e_slip = 0.0
    for i in range(side.k.shape[0]):
        k = side.k[i]
        if k <= 0.0:
            continue
        ux = d.x[i] - side.ax[i]
        uy = d.y[i] - side.ay[i]
        fx = -k * ux
        fy = -k * uy
        f = math.sqrt(fx * fx + fy * fy)
        fm = side.fmax[i]
        if f > fm:
            s = fm / f
            e_slip += fm * (1.0 - s) * f / k    # cap force × slip length
            side.ax[i] = d.x[i] - s * ux
            side.ay[i] = d.y[i] - s * uy
            fx *= s
            fy *= s
        d.fx[i] += fx
        d.fy[i] += fy
    ledger[E_SIDE_SHEAR] += e_slip


@numba.njit(cache=True)
def side_shear_elastic_energy(d, side):
    """Elastic energy in the side springs [J/m]."""
    e = 0.0
    for i in range(side.k.shape[0]):
        k = side.k[i]
        if k > 0.0:
            ux = d.x[i] - side.ax[i]
            uy = d.y[i] - side.ay[i]
            e += 0.5 * k * (ux * ux + uy * uy)
    return e
