"""The site file (TOML): who the report is for and the design block, factors and constraints.

Sections and keys (all optional; the command's options fill or override them):

[project]       name, site, client, designer, document, revision
[design_block]  energy_kJ, mass_kg, velocity_m_s, shape, return_period_years, source,
                passing_height_m (from a trajectory study), freeboard_m
[factors]       survey, block_precision, trajectory, gamma_unit_weight, gamma_R
                (design.factors.PartialFactors)
[embankment]    face_angle_deg, length_m (planned length), corridor_width_m (width of the
                rockfall corridor it must cover), impacts_between_repairs
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

from embank_design.config import SpecError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

KEYS = {
    "project": ("name", "site", "client", "designer", "document", "revision"),
    "design_block": ("energy_kJ", "mass_kg", "velocity_m_s", "shape", "return_period_years",
                     "source", "passing_height_m", "freeboard_m"),
    "factors": ("survey", "block_precision", "trajectory", "gamma_unit_weight", "gamma_R"),
    "embankment": ("face_angle_deg", "length_m", "corridor_width_m", "impacts_between_repairs"),
}


@dataclass(frozen=True)
class Site:
    project: dict = field(default_factory=dict)
    design_block: dict = field(default_factory=dict)
    factors: dict = field(default_factory=dict)
    embankment: dict = field(default_factory=dict)
    path: str | None = None

    def __post_init__(self) -> None:
        for section, allowed in KEYS.items():
            unknown = set(getattr(self, section)) - set(allowed)
            if unknown:
                raise SpecError(f"site [{section}] key {sorted(unknown)[0]!r} is not one of {', '.join(allowed)}")

    def with_overrides(self, section: str, **values) -> "Site":
        """A copy where the non-None `values` replace keys of `section` (command-line options)."""
        merged = dict(getattr(self, section))
        merged.update({k: v for k, v in values.items() if v is not None})
        kw = {s: getattr(self, s) for s in KEYS} | {section: merged}
        return Site(**kw, path=self.path)


def load_site(path: str | Path | None) -> Site:
    """Read a site TOML file; None gives an empty site (the report then uses the options)."""
    if path is None:
        return Site()
    p = Path(path)
    if not p.is_file():
        raise SpecError(f"site={str(p)!r} does not exist (give a TOML file, e.g. data/sites/example.toml)")
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise SpecError(f"site={str(p)!r} is not a readable TOML site file (e.g. data/sites/example.toml): "
                        f"{type(exc).__name__}: {str(exc).splitlines()[0][:120]}") from None
    unknown = set(doc) - set(KEYS)
    if unknown:
        raise SpecError(f"site section [{sorted(unknown)[0]}] is not one of {', '.join(KEYS)}")
    return Site(**{s: dict(doc.get(s, {})) for s in KEYS}, path=str(p))
