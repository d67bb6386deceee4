"""The design block(s) a section is sized for (DESIGN §8, issue 25 item 1). Pure Python.

With a mass or a velocity given there is one design block. With neither, the section must hold
every block of the design basis that can carry the design energy at a speed the campaign
covered, and every block shape the basis can size: the envelope. The shipped laws do not say
that the heaviest block governs (at 3000 kJ the 5 t cubic block needs a wider section than the
20 t one), so none is assumed; the block that governs is the one with the highest utilisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from embank_design.config import BlockSpec, SpecError, check_range
from embank_design.design.factors import PartialFactors, design_block

MASS_VELOCITY_REL_TOL = 0.05      # ½ m v² may differ from the energy by 5% (rounded inputs)
SHAPES = ("cubic", "spherical")


@dataclass(frozen=True)
class DesignBlock:
    """One block the section is checked for: characteristic and design values (SI, energies kJ)."""

    shape: str
    family: str
    fam_entry: dict
    crit: dict
    mass_kg: float            # characteristic mass m_k [kg]
    velocity_m_s: float       # characteristic speed v_k [m/s]
    design_mass_kg: float     # m_d [kg]
    design_velocity_m_s: float  # v_d [m/s]
    design_energy_kJ: float   # E_d [kJ]
    size_m: float             # cube side / sphere diameter at the density [m]

    def label(self) -> str:
        return f"{self.mass_kg / 1e3:.3g} t {self.shape} at {self.velocity_m_s:.1f} m/s"

    def as_dict(self) -> dict:
        return {"shape": self.shape, "mass_kg": self.mass_kg, "velocity_m_s": self.velocity_m_s,
                "design_mass_kg": self.design_mass_kg, "design_velocity_m_s": self.design_velocity_m_s,
                "block_size_m": self.size_m, "label": self.label()}


def _make(shape: str, fam: tuple, m: float, v: float, f: PartialFactors, density: float) -> DesignBlock:
    name, entry, crit = fam
    m_d, v_d, e_d = design_block(m, v, f)
    size = BlockSpec(mass_kg=m, velocity_m_s=min(v, 80.0), shape=shape, density_kg_m3=density).size_m
    return DesignBlock(shape, name, entry, crit, m, v, m_d, v_d, e_d * 1e-3, size)


def sizable(entry: dict) -> bool:
    """A family's laws can size a section when the campaign ran more than one sp/h for it."""
    lo, hi = entry["ranges"].get("sp_over_h", [None, None])
    return lo is not None and hi is not None and hi > lo * (1 + 1e-6)


def given_block(energy_J: float, m: float | None, v: float | None) -> tuple[float, float, str]:
    """Mass and speed when at least one is given, and where they came from."""
    e = energy_J
    if m is not None and v is not None:
        e_mv = 0.5 * m * v**2
        if abs(e_mv - e) > MASS_VELOCITY_REL_TOL * e:
            lo = math.sqrt(2 * e * (1 - MASS_VELOCITY_REL_TOL) / m)
            hi = math.sqrt(2 * e * (1 + MASS_VELOCITY_REL_TOL) / m)
            raise SpecError(f"velocity_m_s={v:g} m/s is inconsistent with mass_kg={m:g} kg and "
                            f"energy_kJ={e * 1e-3:g} kJ: valid range [{lo:.2f}, {hi:.2f}] m/s")
        return m, v, "mass and velocity as given"
    if m is not None:
        v = math.sqrt(2.0 * e / m)
        check_range("velocity_m_s (from energy and mass)", v, 0.0, 80.0, "m/s", low_open=True)
        return m, v, "mass as given; velocity from the energy"
    m = 2.0 * e / v**2
    check_range("mass_kg (from energy and velocity)", m, 50.0, 1.0e5, "kg")
    return m, v, "velocity as given; mass from the energy"


def design_blocks(inp, families: dict) -> tuple[list[DesignBlock], list[str]]:
    """The blocks to check and the sentences saying why.

    `families` maps a shape to (family name, pooled entry, critical-energy entry) for the shapes
    the basis holds; `inp` is a `sizing.SizingInput` (shape None = every shape the basis can size).
    """
    f, e, dens = inp.factors, inp.energy_J, inp.block_density_kg_m3
    if inp.shape is not None:
        shapes = [inp.shape]
    else:
        shapes = [s for s in SHAPES if s in families and sizable(families[s][1])]
        shapes = shapes or [s for s in SHAPES if s in families][:1]
    notes = []
    if inp.shape is None:
        left = [s for s in SHAPES if s in families and s not in shapes]
        for s in left:
            lo = families[s][1]["ranges"]["sp_over_h"][0]
            notes.append(f"{s} blocks are left out of the envelope: the design basis ran them on one section "
                         f"only (sp/h {lo:.2f}), too few to size with; check them with --shape {s}")
    if inp.mass_kg is not None or inp.velocity_m_s is not None:
        m, v, how = given_block(e, inp.mass_kg, inp.velocity_m_s)
        return [_make(s, families[s], m, v, f, dens) for s in shapes], [how] + notes
    blocks, out_of_range = [], []
    for s in shapes:
        entry = families[s][1]
        v_lo, v_hi = entry["ranges"].get("velocity_m_s", [None, None])
        for m_basis in sorted(entry["masses_kg"]):
            m = m_basis / f.mass_factor
            v = math.sqrt(2.0 * e / m)
            b = _make(s, families[s], m, v, f, dens)
            if v_hi is not None and not v_lo * (1 - 1e-6) <= b.design_velocity_m_s <= v_hi * (1 + 1e-6):
                out_of_range.append(b)
            else:
                blocks.append(b)
    if not blocks:   # no basis block reaches this energy at a covered speed: the nearest in speed
        def off(b: DesignBlock) -> float:
            lo, hi = b.fam_entry["ranges"]["velocity_m_s"]
            return max(lo / b.design_velocity_m_s, b.design_velocity_m_s / hi)
        blocks = [min(out_of_range, key=off)]
        out_of_range = [b for b in out_of_range if b is not blocks[0]]
    masses = ", ".join(sorted({f"{b.mass_kg * f.mass_factor / 1e3:g} t" for b in blocks}, key=lambda t: float(t[:-2])))
    notes.insert(0, f"mass not given: the section is sized for every block of the design basis at this energy "
                    f"({masses}; {', '.join(sorted({b.shape for b in blocks}))}), the block that governs is "
                    "named in the output; velocity from the energy")
    for b in out_of_range:
        notes.append(f"the {b.mass_kg * f.mass_factor / 1e3:g} t {b.shape} block would arrive at "
                     f"{b.design_velocity_m_s:.1f} m/s (design), outside the speeds the design basis ran "
                     f"({b.fam_entry['ranges']['velocity_m_s'][0]:.1f}-"
                     f"{b.fam_entry['ranges']['velocity_m_s'][1]:.1f} m/s): not in the envelope; check it "
                     f"with --mass {b.mass_kg:.0f} --shape {b.shape}")
    return blocks, notes
