"""Where the block's momentum and energy go on the 3D segment: the regional budget of an impact.

The question it answers (issue 24): when the segment does not stop the block, which part of the
section took the block's momentum, how fast it passed it on to the ground, and how much
resistance the plane under the impact zone gave against what stopping it in the field needs.

Regions are fixed by each sphere's place before the impact: `above` is the material (fill and
nets) above the plane y_i under the block's lower edge (the runner takes the built geogrid net
highest under it, else the nominal layer interface), `below` is the free material under it; the foundation's fixed spheres are
the ground. Along x nothing else acts on the material and the block: gravity is vertical and the
symmetry plane and the far wall are frictionless (their x reaction is recorded as a check), so

    P0 = P_block + P_above + P_below + J_ground        (x-momentum, exact from the velocities)

gives the impulse the ground has taken, J_ground, with no force sampling. The block touches the
material above y_i (its lower edge lies on or above the interface), so the resistance the plane
y = y_i and the ground under it give the block and the upper layers together is

    R(t) = −d(P_block + P_above)/dt,

smoothed over SMOOTH_S. Kinetic energy per region, the x-momentum of the upper layers in bands
along z (how wide the moving mass is) and the bonds that break (role × region, first time,
count) are sampled alongside. All values are for the model as run (the half model: half the
block and half the section); fractions of P0 and of the input energy are the same for both.
"""

from __future__ import annotations

import math

import numpy as np

from embank_design.dem3d import state as st

SMOOTH_S = 5e-3          # window of the resistance's running mean [s]
Z_BAND_M = 0.5           # width of the bands along z of the upper layers' momentum [m]
FIELD_BULGING_M = 0.17   # MEANO-1's downhill bulging (data/reference: seed 2.2 step 2) [m]
REPORT_TIMES_S = (0.01, 0.02, 0.04, 0.08, 0.16)
ROLE_NAMES = ("soil", "geogrid", "facing", "anchor")


def interface_below(impact_height_m: float, block_size_m: float, layer_m: float) -> float:
    """Height of the nominal layer interface at or under the block's lower edge [m]."""
    lower = impact_height_m - 0.5 * block_size_m
    return layer_m * math.floor(lower / layer_m + 1e-9)


class MomentumBudget:
    """Samples a running 3D impact (call `sample` at every record); `summary()` gives the budget.

    model : the dem3d Model, with the block already added
    b : the block's body index
    material : indices of the fill and net spheres (free at the impact)
    y_interface_m : the plane between `above` and `below` [m]
    bond_role : role of each bond (segment3d ROLE_*)
    """

    def __init__(self, model, b: int, material: np.ndarray, y_interface_m: float,
                 bond_role: np.ndarray, half_length_m: float, z0_m: float = 0.0, full: bool = False):
        s = model.s
        self.full = full
        self.b = b
        free = material[s.inv_m[material] > 0.0]
        self.above = free[s.y[free] > y_interface_m]
        self.below = free[s.y[free] <= y_interface_m]
        self.y_interface_m = y_interface_m
        self.m_above_kg = float(s.m[self.above].sum())
        self.m_below_kg = float(s.m[self.below].sum())
        zb = np.abs(s.z[self.above] - z0_m)
        self.n_bands = max(1, int(math.ceil(half_length_m / Z_BAND_M)))
        self.band = np.minimum((zb / Z_BAND_M).astype(np.int64), self.n_bands - 1)
        self.p0 = float(model.bodies.m[b] * model.bodies.vx[b] + self._p(s, free))
        self.t, self.p_block, self.p_above, self.p_below = [], [], [], []
        self.ke_block, self.ke_above, self.ke_below, self.wall_fx = [], [], [], []
        self.bands = []
        self.bond_role = np.asarray(bond_role)
        bonds = model.bonds
        mid_y = 0.5 * (s.y[bonds.i] + s.y[bonds.j])
        self.bond_above = mid_y > y_interface_m
        self._broken = bonds.broken.copy()
        self.breaks = []          # (t, bond index)

    @staticmethod
    def _p(s, idx) -> float:
        return float(np.dot(s.m[idx], s.vx[idx]))

    @staticmethod
    def _ke(s, idx) -> float:
        return float(0.5 * np.sum(s.m[idx] * (s.vx[idx] ** 2 + s.vy[idx] ** 2 + s.vz[idx] ** 2)))

    def sample(self, model, t_s: float) -> None:
        s, B, b = model.s, model.bodies, self.b
        self.t.append(t_s)
        self.p_block.append(float(B.m[b] * B.vx[b]))
        self.p_above.append(self._p(s, self.above))
        self.p_below.append(self._p(s, self.below))
        self.ke_block.append(float(0.5 * B.m[b] * (B.vx[b] ** 2 + B.vy[b] ** 2 + B.vz[b] ** 2)))
        self.ke_above.append(self._ke(s, self.above))
        self.ke_below.append(self._ke(s, self.below))
        w = model.walls
        self.wall_fx.append(float(np.sum(w.fx[w.active == 1])) if len(w.fx) else 0.0)
        self.bands.append(np.bincount(self.band, weights=s.m[self.above] * s.vx[self.above],
                                      minlength=self.n_bands))
        broken = model.bonds.broken
        new = np.flatnonzero((broken != 0) & (self._broken == 0))
        self.breaks += [(t_s, int(k)) for k in new]
        self._broken = broken.copy()

    def histories(self) -> dict:
        """Time histories as arrays (fractions of P0 and, for the resistance, newtons)."""
        t = np.asarray(self.t)
        pb, pa, pl = (np.asarray(v) for v in (self.p_block, self.p_above, self.p_below))
        ground = self.p0 - pb - pa - pl
        return {"t": t, "block": pb / self.p0, "above": pa / self.p0, "below": pl / self.p0,
                "ground": ground / self.p0, "resistance_N": resistance(t, pb + pa),
                "ke_block_J": np.asarray(self.ke_block), "ke_above_J": np.asarray(self.ke_above),
                "ke_below_J": np.asarray(self.ke_below), "wall_fx_N": np.asarray(self.wall_fx),
                "bands": np.asarray(self.bands) / self.p0}

    def summary(self, e_in_J: float) -> dict:
        """The budget's numbers: momentum shares at REPORT_TIMES_S, the upper layers' peak
        momentum, energy and speed, the resistance under the plane (mean per phase and peak),
        the resistance the field's bulging would need, the moving width, what breaks first."""
        h = self.histories()
        t = h["t"]
        if len(t) < 2:
            return {}
        shares = {}
        for tr in REPORT_TIMES_S + (float(t[-1]),):
            k = int(min(np.searchsorted(t, tr), len(t) - 1))
            shares[f"{t[k]:.3f}"] = {name: round(float(h[name][k]), 4)
                                     for name in ("block", "above", "below", "ground")}
        ka = int(np.argmax(h["ke_above_J"]))
        kp = int(np.argmax(h["above"]))
        band = h["bands"][kp]        # bands from the block's centre plane outwards; the width
        # over which 90 % of the upper layers' momentum moves, mirrored to both sides in the half model
        cum = np.cumsum(np.abs(band)) / max(float(np.abs(band).sum()), 1e-300)
        width90 = float((np.searchsorted(cum, 0.9) + 1) * Z_BAND_M)
        r = h["resistance_N"]
        phases = {}
        for name, lo, hi in (("0-20ms", 0.0, 0.02), ("20-60ms", 0.02, 0.06), ("60ms-end", 0.06, 1e9)):
            sel = (t >= lo) & (t < hi)
            if sel.sum() >= 2:
                phases[name] = float(np.trapezoid(r[sel], t[sel]) / (t[sel][-1] - t[sel][0]))
        # the moving upper layers' kinetic energy at its peak, taken out over the field's
        # bulging: the mean resistance that would stop them there
        ke_peak = float(h["ke_above_J"][ka] + h["ke_block_J"][ka])
        first = {}
        for tb, k in self.breaks:
            role = ROLE_NAMES[int(self.bond_role[k])] if k < len(self.bond_role) else "other"
            key = f"{role}@{'above' if k < len(self.bond_above) and self.bond_above[k] else 'below'}"
            rec = first.setdefault(key, {"first_s": tb, "count": 0})
            rec["count"] += 1
        return {
            "y_interface_m": self.y_interface_m,
            "p0_N_s": self.p0,
            "mass_above_kg": self.m_above_kg, "mass_below_kg": self.m_below_kg,
            "momentum_share_at_s": shares,
            "above_peak_share": float(h["above"][kp]), "above_peak_time_s": float(t[kp]),
            "above_peak_speed_m_s": float(h["above"][kp] * self.p0 / self.m_above_kg) if self.m_above_kg > 0 else 0.0,
            "above_moving_width_90_m": width90 * (1.0 if self.full else 2.0),
            "ke_above_peak_fraction": float(h["ke_above_J"][ka] / e_in_J),
            "ke_above_peak_time_s": float(t[ka]),
            "resistance_mean_kN": {k: v / 1e3 for k, v in phases.items()},
            "resistance_peak_kN": float(r.max() / 1e3),
            "resistance_needed_for_field_bulging_kN": ke_peak / FIELD_BULGING_M / 1e3,
            "wall_fx_max_kN": float(np.abs(h["wall_fx_N"]).max() / 1e3),
            "breaks": dict(sorted(first.items(), key=lambda kv: kv[1]["first_s"])),
        }


def resistance(t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """−dp/dt [N] of a sampled momentum p(t), as a running mean over SMOOTH_S (central
    differences on the records, then a moving average of the window's length)."""
    if len(t) < 3:
        return np.zeros_like(p)
    dp = -np.gradient(p, t)
    dt = float(np.median(np.diff(t)))
    k = max(1, int(round(SMOOTH_S / max(dt, 1e-12))))
    if k == 1:
        return dp
    kernel = np.ones(k) / k
    return np.convolve(dp, kernel, mode="same")


def budget_picture(hist: dict, summary: dict, path) -> str:
    """Momentum shares, the resistance under the plane and the kinetic energy by region, against
    time from release, with the budget's numbers beside them."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    t_ms = 1e3 * hist["t"]
    fig, ax = plt.subplots(3, 1, figsize=(8.0, 9.5), sharex=True)
    for name, c in (("block", "C3"), ("above", "C0"), ("below", "C2"), ("ground", "k")):
        ax[0].plot(t_ms, hist[name], color=c, label=name)
    ax[0].set_ylabel("x-momentum / P0 [-]")
    ax[0].set_title(f"Momentum budget (interface y = {summary['y_interface_m']:.2f} m)")
    ax[0].legend(loc="center right")
    ax[1].plot(t_ms, hist["resistance_N"] / 1e3, color="C1", label="−d(P_block + P_above)/dt")
    need = summary["resistance_needed_for_field_bulging_kN"]
    ax[1].axhline(need, color="C3", ls="--", label=f"needed for {FIELD_BULGING_M} m bulging: {need:.0f} kN")
    ax[1].set_ylabel("resistance under the plane [kN]")
    ax[1].legend(loc="upper right")
    for name, c in (("ke_block_J", "C3"), ("ke_above_J", "C0"), ("ke_below_J", "C2")):
        ax[2].plot(t_ms, hist[name] / 1e3, color=c, label=name.replace("_J", "").replace("ke_", "KE "))
    ax[2].set_ylabel("kinetic energy [kJ] (model as run)")
    ax[2].set_xlabel("time from release [ms]")
    ax[2].legend(loc="upper right")
    means = ", ".join(f"{k}: {v:.0f}" for k, v in summary["resistance_mean_kN"].items())
    fig.text(0.02, 0.005, f"upper layers: peak {summary['above_peak_share']:.2f} P0 at "
             f"{1e3 * summary['above_peak_time_s']:.0f} ms ({summary['above_peak_speed_m_s']:.1f} m/s), "
             f"moving width (90 %) {summary['above_moving_width_90_m']:.1f} m; mean resistance [kN] {means}",
             fontsize=7.5)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return str(path)
