"""Where the energy goes: dissipation by region of the section and by kind of contact.

The solver's ledger is global (dem/kernels). This diagnostic samples the dissipation *rates*
of the state every record (every RECORD_EVERY steps) and integrates them in time (a Riemann sum
over the records; `check_against` compares the total with the exact global ledger):

- viscous damping at a contact: cn·vn² + ct·vt² (the same forces as kernels/contacts.py);
- frictional slip at a contact that sits on its Coulomb cap: mu·Fn·|v_t|;

each attributed to the region of the contact point and to the kind of contact (fill–fill,
fill–geogrid = the layer interfaces, fill–facing, block–material, other). Regions: `crater`
(within CRATER_SIZES block sizes of the impact point), `upper` (above the impact zone),
`downhill` (the downhill half below it), `base` (the rest). The state terms per region (kinetic
energy) and the geogrid chains' elastic energy are sampled alongside, and the bonds that break
are dated and placed ("what breaks first").
"""

from __future__ import annotations

import math

import numba
import numpy as np

from embank_design.dem import state as st

REGIONS = ("crater", "upper", "downhill", "base")
PAIRS = ("fill-fill", "fill-geogrid", "fill-facing", "block", "other")
CRATER_SIZES = 1.5


@numba.njit(cache=True)
def _pair_kind(gi, gj):
    if gi == st.GROUP_BLOCK or gj == st.GROUP_BLOCK:
        return 3
    if gi == st.GROUP_SOIL and gj == st.GROUP_SOIL:
        return 0
    if (gi == st.GROUP_SOIL and gj == st.GROUP_GEOGRID) or (gj == st.GROUP_SOIL and gi == st.GROUP_GEOGRID):
        return 1
    if (gi == st.GROUP_SOIL and gj == st.GROUP_FACING) or (gj == st.GROUP_SOIL and gi == st.GROUP_FACING):
        return 2
    return 4


@numba.njit(cache=True)
def dissipation_rates(d, nb, mats, bonds, region, out_visc, out_fric):
    """Add the present viscous and frictional dissipation rates [W/m] into out_*[region, pair]."""
    for i in range(d.x.shape[0]):
        for k in range(nb.n[i]):
            j = nb.j[i, k]
            b = nb.bond[i, k]
            if b >= 0 and bonds.broken[b] == 0:
                continue
            dx = d.x[j] - d.x[i]
            dy = d.y[j] - d.y[i]
            rs = d.r[i] + d.r[j]
            dist2 = dx * dx + dy * dy
            if dist2 >= rs * rs:
                continue
            dist = math.sqrt(dist2)
            nx = dx / dist
            ny = dy / dist
            ai = d.mat[i]
            aj = d.mat[j]
            kn = mats.kn[ai, aj]
            ks = mats.ks[ai, aj]
            rvx = d.vx[j] - d.vx[i]
            rvy = d.vy[j] - d.vy[i]
            vn = rvx * nx + rvy * ny
            vt = -rvx * ny + rvy * nx - d.r[i] * d.w[i] - d.r[j] * d.w[j]
            m_eff = 1.0 / (d.inv_m[i] + d.inv_m[j])
            cn = 2.0 * mats.beta_n[ai, aj] * math.sqrt(m_eff * kn) + m_eff * mats.gamma_n[ai, aj]
            ct = 2.0 * mats.beta_t[ai, aj] * math.sqrt(m_eff * ks) + m_eff * mats.gamma_t[ai, aj]
            fn = kn * (rs - dist)
            p_visc = cn * vn * vn + ct * vt * vt
            cap = mats.mu[ai, aj] * fn
            p_fric = cap * abs(vt) if abs(nb.fs[i, k]) >= 0.999 * cap and cap > 0.0 else 0.0
            ri = region[i] if d.r[i] <= d.r[j] else region[j]
            pk = _pair_kind(d.group[i], d.group[j])
            out_visc[ri, pk] += p_visc
            out_fric[ri, pk] += p_fric


def region_of(x: np.ndarray, y: np.ndarray, geometry, impact_height_m: float, block_size_m: float) -> np.ndarray:
    """Region index (REGIONS) of points (x, y) [m] (disks or bonds at their pre-impact places)."""
    r_crater = CRATER_SIZES * block_size_m
    dist = np.hypot(x - geometry.uphill_face_x(impact_height_m), y - impact_height_m)
    mid = 0.5 * (geometry.uphill_face_x(geometry.height_m) + geometry.downhill_face_x(geometry.height_m))
    reg = np.full(len(x), 3, np.int64)
    reg[(x > mid) & (y <= impact_height_m + 0.5 * block_size_m)] = 2
    reg[y > impact_height_m + 0.5 * block_size_m] = 1
    reg[dist < r_crater] = 0
    return reg


class RegionLedger:
    """Samples a running impact; `summary(e_in)` gives fractions of the input energy."""

    def __init__(self, model, region: np.ndarray, geogrid_bonds: np.ndarray):
        self.region = np.asarray(region, np.int64)
        self.visc = np.zeros((len(REGIONS), len(PAIRS)))
        self.fric = np.zeros((len(REGIONS), len(PAIRS)))
        self.ke = []                 # (t, KE per region)
        self.grid_elastic = []       # (t, elastic energy in geogrid chain bonds)
        self.breaks = []             # (t, bond index) of every newly broken bond
        self.geogrid_bonds = geogrid_bonds
        self._broken = model.bonds.broken.copy()
        self._t = None
        self.phase_split = {}

    def sample(self, model, t: float) -> None:
        n = len(self.region)
        d = model.disks
        region = np.r_[self.region, np.full(model.n_disks - n, 0, np.int64)]   # block members: crater
        rv = np.zeros_like(self.visc)
        rf = np.zeros_like(self.fric)
        model._prepare()
        dissipation_rates(d, model.nb, model.mats, model.bonds, region, rv, rf)
        if self._t is not None:
            dt = t - self._t
            self.visc += rv * dt
            self.fric += rf * dt
        self._t = t
        free = (d.clump[:n] < 0) & (d.inv_m[:n] > 0)
        ke = 0.5 * d.m[:n] * (d.vx[:n] ** 2 + d.vy[:n] ** 2)
        self.ke.append((t, [float(ke[free & (self.region == k)].sum()) for k in range(len(REGIONS))]))
        b = model.bonds
        g = self.geogrid_bonds
        area = 2.0 * b.rad[g]
        ok = b.broken[g] == 0
        e = np.sum((0.5 * b.fn[g] ** 2 / np.maximum(b.kn[g] * area, 1e-300))[ok])
        self.grid_elastic.append((t, float(e)))
        new = np.nonzero((b.broken == 1) & (self._broken == 0))[0]
        self.breaks += [(t, int(k)) for k in new]
        self._broken = b.broken.copy()

    def mark_phase(self, name: str) -> None:
        self.phase_split[name] = {"viscous": self.visc.copy(), "friction": self.fric.copy()}

    def summary(self, e_in: float, bond_role: np.ndarray, bond_xy_region: np.ndarray, role_names) -> dict:
        """Fractions of the input energy by region × pair kind, KE peaks by region, geogrid elastic
        peak, and the first bonds to break by role and region with their times."""
        out = {"regions": list(REGIONS), "pairs": list(PAIRS),
               "viscous": (self.visc / e_in).round(4).tolist(), "friction": (self.fric / e_in).round(4).tolist(),
               "viscous_total": float(self.visc.sum() / e_in), "friction_total": float(self.fric.sum() / e_in)}
        # shares of the sampled dissipation (the sampling misses the fastest transients, so its
        # totals fall short of the exact global ledger; the shares are what it is for)
        both = self.visc + self.fric
        tot = max(float(both.sum()), 1e-300)
        out["share_by_region"] = dict(zip(REGIONS, (both.sum(axis=1) / tot).round(3).tolist()))
        out["share_by_pair"] = dict(zip(PAIRS, (both.sum(axis=0) / tot).round(3).tolist()))
        for name, ph in self.phase_split.items():
            out[f"{name}_viscous_total"] = float(ph["viscous"].sum() / e_in)
            out[f"{name}_friction_total"] = float(ph["friction"].sum() / e_in)
        if self.ke:
            kes = np.array([k for _, k in self.ke])
            out["ke_peak_by_region"] = dict(zip(REGIONS, (kes.max(axis=0) / e_in).round(4).tolist()))
            out["ke_peak_time_s"] = dict(zip(REGIONS, [float(self.ke[int(i)][0]) for i in kes.argmax(axis=0)]))
        if self.grid_elastic:
            out["geogrid_elastic_peak"] = float(max(e for _, e in self.grid_elastic) / e_in)
        first = {}
        for t, k in self.breaks:
            key = f"{role_names[int(bond_role[k])] if k < len(bond_role) else 'other'}@{REGIONS[int(bond_xy_region[k])]}"
            rec = first.setdefault(key, {"first_s": t, "count": 0, "by_10ms": 0})
            rec["count"] += 1
            rec["by_10ms"] += int(t <= 0.01)
        out["breaks"] = dict(sorted(first.items(), key=lambda kv: kv[1]["first_s"]))
        return out
