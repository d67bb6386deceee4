"""Campaign grid specs (TOML) expanded into impact cases.

A spec has optional `[defaults]` (values for every case), `[limits]`, named `[geometries.NAME]`,
then any number of case blocks: one `[grid]`, `[[subgrid]]` blocks and `[[extra]]` cases. Every
block is expanded the same way: its keys override the defaults, and each key whose value is a list
is an axis of a cartesian product (an `[[extra]]` is simply a block without lists). Cases that
appear in several blocks are kept once (by spec hash, first block wins).

Case keys (engineering units, as in the CSV): exactly two of `energy_kJ` [kJ], `mass_kg` [kg],
`velocity_m_s` [m/s]; `shape`, `density_kg_m3` [kg/m³], `incidence_deg` [deg], `spin_rad_s`
[rad/s], `impact_height_m` [m], `geometry` (a name from `[geometries]`, 'default', or an inline
table), `reinforced`, `resolution`, `materials`, `seed`, `effects` (table name = strength),
`impact_number`, `max_time_s` [s]; and `label`, a free note on the block.

Physically implausible cases are skipped and listed, not run (DESIGN §7): speed outside
`[limits] velocity_m_s` (default [5, 45] m/s), or a block whose centre is lower than its half
size (it would cut the base).
"""

from __future__ import annotations

import itertools
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from embank_design import config, units
from embank_design.campaign.rows import geometry_label, make_case_id

CASE_KEYS = (
    "geometry", "reinforced", "impact_height_m", "shape", "mass_kg", "energy_kJ", "velocity_m_s",
    "density_kg_m3", "incidence_deg", "spin_rad_s", "seed", "effects", "impact_number",
    "resolution", "materials", "max_time_s",
)
TOP_KEYS = ("name", "description", "defaults", "limits", "geometries", "grid", "subgrid", "extra")
DEFAULT_VELOCITY_LIMITS_M_S = (5.0, 45.0)


class GridError(ValueError):
    """A campaign spec that cannot be expanded; the message names the block, key and value."""


@dataclass(frozen=True)
class PlannedCase:
    case_id: str
    case: config.CaseSpec
    source: str  # the block it came from, e.g. 'grid', 'subgrid[2] spherical', 'extra[0] meano'

    @property
    def spec_hash(self) -> str:
        return config.spec_hash(self.case)


@dataclass(frozen=True)
class SkippedCase:
    case_id: str
    source: str
    reason: str


@dataclass(frozen=True)
class Campaign:
    name: str
    description: str
    cases: tuple[PlannedCase, ...]
    skipped: tuple[SkippedCase, ...]
    geometry_names: dict = field(default_factory=dict)  # GeometrySpec -> name

    def geometry_name(self, geometry: config.GeometrySpec) -> str:
        return self.geometry_names.get(geometry) or geometry_label(geometry)


def load_campaign(path: str | Path, name: str | None = None) -> Campaign:
    """Read and expand a campaign spec file (TOML); the name defaults to the file stem."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            spec = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise GridError(f"campaign spec {path}: {exc}") from None
    return expand(spec, name or spec.get("name") or path.stem)


def _geometry(value, geometries: dict, names: dict, where: str) -> tuple[config.GeometrySpec, str]:
    """(GeometrySpec, canonical name for case ids) of a geometry name or inline table."""
    if isinstance(value, str):
        if value not in geometries:
            raise GridError(f"{where}: geometry={value!r} is not one of {', '.join(geometries)}")
        g = geometries[value]
    elif isinstance(value, dict):
        g = _geometry_from_table(value, where)
    else:
        raise GridError(f"{where}: geometry={value!r} must be a name or a table")
    return g, names.get(g) or geometry_label(g)


def _geometry_from_table(table: dict, where: str) -> config.GeometrySpec:
    t = dict(table)
    try:
        if "crest_width_m" in t:
            if "base_width_m" in t:
                raise GridError(f"{where}: give base_width_m or crest_width_m, not both")
            return config.GeometrySpec.from_crest(**t)
        return config.GeometrySpec(**t)
    except TypeError as exc:
        raise GridError(f"{where}: {exc}") from None
    except config.SpecError as exc:
        raise GridError(f"{where}: {exc}") from None


def _block_kinematics(p: dict, where: str) -> tuple[float, float, float]:
    """(mass [kg], velocity [m/s], energy [kJ]) from exactly two of the three."""
    given = [k for k in ("mass_kg", "velocity_m_s", "energy_kJ") if k in p]
    if len(given) != 2:
        raise GridError(f"{where}: give exactly two of mass_kg, velocity_m_s, energy_kJ "
                        f"(got {', '.join(given) or 'none'})")
    m, v, e = p.get("mass_kg"), p.get("velocity_m_s"), p.get("energy_kJ")
    for k in given:
        if not isinstance(p[k], (int, float)) or isinstance(p[k], bool) or p[k] <= 0:
            raise GridError(f"{where}: {k}={p[k]!r} must be a positive number")
    if e is None:
        e = units.J_to_kJ(units.kinetic_energy_J(m, v))
    elif v is None:
        v = units.velocity_from_energy_m_s(units.kJ_to_J(e), m)
    else:
        m = units.mass_from_energy_kg(units.kJ_to_J(e), v)
    return float(m), float(v), float(e)


def _points(block: dict):
    """Cartesian product of the list-valued keys of a block, in CASE_KEYS order."""
    axes = [k for k in CASE_KEYS if isinstance(block.get(k), list)]
    for combo in itertools.product(*(block[k] for k in axes)):
        yield {**block, **dict(zip(axes, combo))}


def _expand_block(block: dict, where: str, geometries: dict, names: dict,
                  vlim: tuple[float, float]):
    """Yield PlannedCase or SkippedCase for every point of one block."""
    for p in _points(block):
        m, v, e = _block_kinematics(p, where)
        geom, gname = _geometry(p.get("geometry", "default"), geometries, names, where)
        h = p.get("impact_height_m", 3.0)
        shape = p.get("shape", "cubic")
        effects = tuple(sorted((str(n), float(s)) for n, s in dict(p.get("effects", {})).items()))
        reinforced = bool(p.get("reinforced", True))
        seed = int(p.get("seed", 0))
        resolution = p.get("resolution", "campaign")
        impact_number = int(p.get("impact_number", 1))
        cid = make_case_id(shape, m, e, h, gname, reinforced, seed, resolution, effects,
                           impact_number)
        if not vlim[0] <= v <= vlim[1]:
            yield SkippedCase(cid, where, f"velocity {v:.1f} m/s outside [{vlim[0]:g}, "
                                          f"{vlim[1]:g}] m/s (mass {m:g} kg, energy {e:g} kJ)")
            continue
        block_kw = {k: p[k] for k in ("density_kg_m3", "incidence_deg", "spin_rad_s") if k in p}
        try:
            blk = config.BlockSpec(mass_kg=m, velocity_m_s=v, shape=shape, **block_kw)
            case = config.CaseSpec(
                embankment=config.EmbankmentSpec(geometry=geom, reinforced=reinforced,
                                                 resolution=resolution,
                                                 materials=p.get("materials")),
                block=blk, impact_height_m=h, seed=seed, effects=effects,
                impact_number=impact_number, max_time_s=p.get("max_time_s", config.DEFAULT_MAX_TIME_S))
        except config.SpecError as exc:
            raise GridError(f"{where}, case {cid}: {exc}") from None
        if h < 0.5 * blk.size_m:
            yield SkippedCase(cid, where, f"block of size {blk.size_m:.2f} m with its centre at "
                                          f"{h:g} m would cut the base")
            continue
        yield PlannedCase(cid, case, where)


def _velocity_limits(limits: dict) -> tuple[float, float]:
    lim = limits.get("velocity_m_s", DEFAULT_VELOCITY_LIMITS_M_S)
    if not (isinstance(lim, list | tuple) and len(lim) == 2 and 0 <= lim[0] < lim[1]):
        raise GridError(f"limits.velocity_m_s={lim!r} must be [low, high] with 0 <= low < high m/s")
    return float(lim[0]), float(lim[1])


def _blocks(spec: dict):
    """(label, block dict) of every case block in file order: grid, subgrids, extras."""
    if "grid" in spec:
        yield "grid", spec["grid"]
    for kind in ("subgrid", "extra"):
        blocks = spec.get(kind, [])
        if not isinstance(blocks, list):
            raise GridError(f"{kind} must be an array of tables ([[{kind}]])")
        for i, b in enumerate(blocks):
            label = b.get("label", "")
            yield f"{kind}[{i}]" + (f" {label}" if label else ""), b


def expand(spec: dict, name: str = "campaign") -> Campaign:
    """Expand a parsed campaign spec (see module docstring) into planned and skipped cases."""
    unknown = [k for k in spec if k not in TOP_KEYS]
    if unknown:
        raise GridError(f"campaign {name}: unknown top-level key(s) {', '.join(unknown)}; "
                        f"valid: {', '.join(TOP_KEYS)}")
    geometries = {"default": config.GeometrySpec()}
    for gname, table in spec.get("geometries", {}).items():
        geometries[gname] = _geometry_from_table(table, f"geometries.{gname}")
    names: dict = {}  # GeometrySpec -> its first user-given name ('default' if none)
    for gname, g in sorted(geometries.items(), key=lambda kv: kv[0] == "default"):
        names.setdefault(g, gname)
    defaults = dict(spec.get("defaults", {}))
    vlim = _velocity_limits(spec.get("limits", {}))

    planned: dict[str, PlannedCase] = {}
    skipped: dict[str, SkippedCase] = {}
    used_ids: set[str] = set()
    for where, block in _blocks(spec):
        bad = [k for k in block if k not in CASE_KEYS and k != "label"]
        bad += [k for k in defaults if k not in CASE_KEYS]
        if bad:
            raise GridError(f"{where}: unknown key(s) {', '.join(bad)}; valid: {', '.join(CASE_KEYS)}")
        merged = {**defaults, **{k: v for k, v in block.items() if k != "label"}}
        for item in _expand_block(merged, where, geometries, names, vlim):
            if isinstance(item, SkippedCase):
                skipped.setdefault(item.case_id, item)
                continue
            h = item.spec_hash
            if h in planned:
                continue
            if item.case_id in used_ids:  # same readable id, different spec (e.g. density)
                item = PlannedCase(f"{item.case_id}-{h[:6]}", item.case, item.source)
            used_ids.add(item.case_id)
            planned[h] = item
    return Campaign(name, str(spec.get("description", "")), tuple(planned.values()),
                    tuple(skipped.values()), names)

