"""Named contact materials and the pair tables the kernels read.

A material gives per-disk stiffnesses; the pair value is the two in series (PFC convention,
k = k1·k2/(k1 + k2)), friction is the smaller of the two, damping the larger. Any pair can be
overridden (e.g. the soil–geogrid interface friction 0.46 × 0.65 of the seed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from embank_design.config import check_range
from embank_design.dem.state import Materials


@dataclass(frozen=True)
class Material:
    """Contact properties of one kind of disk or wall.

    kn_N_m, ks_N_m : normal and shear stiffness of the disk [N/m per m of thickness], > 0
    mu : friction coefficient [-], [0, 10]
    beta_n, beta_t : viscous damping ratios (fraction of critical) [-], [0, 1)
    gamma_n, gamma_t : damping rates, force = m_eff·gamma·v (LAMMPS form) [1/s], >= 0
    mu_r : rolling resistance coefficient (kernels/rolling.py) [-], [0, 1]
    """

    name: str
    kn_N_m: float
    ks_N_m: float
    mu: float = 0.5
    beta_n: float = 0.0
    beta_t: float = 0.0
    gamma_n: float = 0.0
    gamma_t: float = 0.0
    mu_r: float = 0.0

    def __post_init__(self) -> None:
        check_range(f"{self.name}.kn_N_m", self.kn_N_m, 0.0, 1e14, "N/m", low_open=True)
        check_range(f"{self.name}.ks_N_m", self.ks_N_m, 0.0, 1e14, "N/m", low_open=True)
        check_range(f"{self.name}.mu", self.mu, 0.0, 10.0)
        check_range(f"{self.name}.beta_n", self.beta_n, 0.0, 1.0, high_open=True)
        check_range(f"{self.name}.beta_t", self.beta_t, 0.0, 1.0, high_open=True)
        check_range(f"{self.name}.gamma_n", self.gamma_n, 0.0, 1e9, "1/s")
        check_range(f"{self.name}.gamma_t", self.gamma_t, 0.0, 1e9, "1/s")
        check_range(f"{self.name}.mu_r", self.mu_r, 0.0, 1.0)

    def pair_values(self) -> dict[str, float]:
        """This material's value of each pair-table field (MaterialTable combines two)."""
        return {"kn": self.kn_N_m, "ks": self.ks_N_m, "mu": self.mu, "beta_n": self.beta_n,
                "beta_t": self.beta_t, "gamma_n": self.gamma_n, "gamma_t": self.gamma_t,
                "mu_r": self.mu_r}


class MaterialTable:
    """Materials by name with pair overrides; `arrays()` gives the kernels' pair tables.

    Dimension-free (the 3D solver's table is one, dem3d/materials.py): `pair_type` is the
    NamedTuple of pair tables, each material's `pair_values()` gives its value of every field;
    the fields in `series` combine as springs in series, those in `smaller` take the smaller of
    the two, the others the larger."""

    def __init__(self, pair_type=Materials, series=("kn", "ks"), smaller=("mu", "mu_r")) -> None:
        self.pair_type = pair_type
        self.series = tuple(series)
        self.smaller = tuple(smaller)
        self.materials: list = []
        self.overrides: dict[tuple[int, int], dict[str, float]] = {}

    def add(self, material) -> int:
        for k, m in enumerate(self.materials):
            if m.name == material.name:
                self.materials[k] = material
                return k
        self.materials.append(material)
        return len(self.materials) - 1

    def id(self, name: str | int) -> int:
        if isinstance(name, (int, np.integer)):
            if not 0 <= name < len(self.materials):
                raise KeyError(f"material id {name} out of range 0..{len(self.materials) - 1}")
            return int(name)
        for k, m in enumerate(self.materials):
            if m.name == name:
                return k
        raise KeyError(f"unknown material {name!r}; known: {[m.name for m in self.materials]}")

    def set_pair(self, a: str | int, b: str | int, **values: float) -> None:
        """Override pair values (fields of `pair_type`) for the pair a–b."""
        ia, ib = self.id(a), self.id(b)
        fields = self.pair_type._fields
        bad = set(values) - set(fields)
        if bad:
            raise ValueError(f"unknown pair field(s) {sorted(bad)}; valid: {fields}")
        for key in ((ia, ib), (ib, ia)):
            self.overrides.setdefault(key, {}).update(values)

    def arrays(self):
        n = len(self.materials)
        fields = self.pair_type._fields
        t = {f: np.zeros((n, n)) for f in fields}
        for a, ma in enumerate(self.materials):
            va = ma.pair_values()
            for b, mb in enumerate(self.materials):
                vb = mb.pair_values()
                for f in fields:
                    if f in self.series:
                        t[f][a, b] = va[f] * vb[f] / (va[f] + vb[f])
                    elif f in self.smaller:
                        t[f][a, b] = min(va[f], vb[f])
                    else:
                        t[f][a, b] = max(va[f], vb[f])
        for (a, b), vals in self.overrides.items():
            for f, v in vals.items():
                t[f][a, b] = v
        return self.pair_type(**t)
