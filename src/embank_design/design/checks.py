"""The sizing checks of DESIGN §8 (steps 2–5) for one candidate geometry. Pure Python.

Defaults and why:
- penetration: upper 95% prediction bound ≤ 0.5 · sp. Half the thickness leaves the other half
  of the section intact to carry the downhill push (the seed's Meano test: 0.6 m footprint in
  about 1.2 m of thickness, with a 0.17 m bulge, i.e. right at this limit and serviceable).
- downhill displacement, serviceability: mean prediction ≤ 0.30 m. About half a 0.6 m layer:
  the bulged layer can be re-faced and re-compacted locally (repairable), as in the Meano tests
  where 0.17 m left the structure in service.
- downhill displacement, ultimate: upper 95% bound ≤ 0.50 m, below one layer thickness: beyond
  it the displaced layer has slid out by most of its height and the section above is no longer
  supported (the seed's "no longer self-supporting" limit state).
- critical energy: E_d ≤ E_crit / gamma_R (gamma_R in `factors.PartialFactors`). The check also
  carries E_crit's lower 95% bound: when E_d exceeds it the check passes but needs attention
  (the section may reach its limit state below E_d).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

PENETRATION_FRACTION = 0.5     # allowed uphill penetration / sp [-]
LIMIT_DOWNHILL_SLS_M = 0.30    # serviceability limit of downhill displacement [m]
LIMIT_DOWNHILL_ULS_M = 0.50    # ultimate limit of downhill displacement [m]

CHECK_NAMES = ("height", "uphill_penetration", "downhill_displacement_serviceability",
               "downhill_displacement_ultimate", "critical_energy")


@dataclass(frozen=True)
class Check:
    """One check: demand `value` against `limit` (same unit); utilisation = value / limit."""

    name: str
    value: float
    limit: float
    unit: str
    utilisation: float
    passed: bool
    rule: str
    extra: dict = field(default_factory=dict)   # check-specific fields (E_crit's lower bound)

    def as_dict(self) -> dict:
        d = asdict(self)
        d.update(d.pop("extra"))
        return d


def check(name: str, value: float, limit: float, unit: str, rule: str) -> Check:
    util = value / limit if limit > 0 else float("inf")
    return Check(name, value, limit, unit, util, util <= 1.0 + 1e-9, rule)


def run_checks(*, height_required_m: float, height_m: float, penetration_upper_m: float,
               thickness_m: float, downhill_mean_m: float, downhill_upper_m: float,
               design_energy_kJ: float, critical_energy_kJ: float, gamma_R: float,
               critical_energy_lower_kJ: float | None = None,
               penetration_fraction: float = PENETRATION_FRACTION,
               limit_sls_m: float = LIMIT_DOWNHILL_SLS_M,
               limit_uls_m: float = LIMIT_DOWNHILL_ULS_M) -> list[Check]:
    """All five checks, in the order of CHECK_NAMES."""
    crit = check("critical_energy", design_energy_kJ, critical_energy_kJ / gamma_R, "kJ",
                 f"design energy <= E_crit / gamma_R (gamma_R = {gamma_R:g})")
    if critical_energy_lower_kJ is not None:
        crit = Check(*list(asdict(crit).values())[:7], extra={
            "lower_95_kJ": critical_energy_lower_kJ,
            "attention": design_energy_kJ > critical_energy_lower_kJ * (1 + 1e-9)})
    return [
        check("height", height_required_m, height_m, "m", "impact height + freeboard <= height"),
        check("uphill_penetration", penetration_upper_m, penetration_fraction * thickness_m, "m",
              f"penetration (upper 95% bound) <= {penetration_fraction:g} x thickness at impact"),
        check("downhill_displacement_serviceability", downhill_mean_m, limit_sls_m, "m",
              "downhill displacement (mean) <= serviceability limit"),
        check("downhill_displacement_ultimate", downhill_upper_m, limit_uls_m, "m",
              "downhill displacement (upper 95% bound) <= ultimate limit"),
        crit,
    ]
