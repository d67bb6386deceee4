"""On-disk cache of built embankments, keyed by a hash of what the construction depends on.

A rebuild with the same key is a load. Files are written atomically (dem.io.save_model), so a
killed process leaves either the old file or none. Location: $EMBANK_CACHE_DIR, else
~/.cache/embank-design/embankments.
"""

from __future__ import annotations

import os
from dataclasses import asdict
from pathlib import Path

from embank_design.config import EmbankmentSpec, spec_hash, to_dict
from embank_design.dem.io import load_model, save_model
from embank_design.dem.kernel_cache import numbers_hash
from embank_design.dem.model import SOLVER_VERSION
from embank_design.embankment.builder import BUILDER_VERSION, Built, build_embankment
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import preset

# What the construction (embankment/builder.py) reads of a MaterialSet: these key the cache.
BUILD_FIELDS = frozenset({
    "soil_density_kg_m3",
    "soil_kn_N_m", "soil_ks_N_m",                   # the fill is built at its own stiffness
    "soil_mu", "soil_rolling_mu",                   # restored after each lift's compaction
    "soil_cohesion_Pa", "bond_strength_scale",      # cohesion bonds before the release
    "soil_geogrid_mu",
    "wall_kn_N_m",                                  # foundation and formwork walls
    "geogrid_density_kg_m3", "geogrid_strength_N_m", "geogrid_rupture_strain",
    "facing_density_kg_m3", "facing_strength_N_m", "facing_rupture_strain",
})
# What the construction does not read (or reads with no effect): an impact sets it itself
# (impact/setup.py, impact/slice.py), or nothing reads it.
IMPACT_FIELDS = frozenset({
    "beta_n",                                       # the build damps at a fixed 0.2
    "block_kn_N_m", "block_mu",                     # no block during construction
    "geogrid_radius_m", "facing_radius_m",          # chain radius comes from the resolution
    "geogrid_shear_strength_N_m", "facing_shear_strength_N_m",  # chains: shear = tensile
    "soil_unit_weight_N_m3", "fill_phi_deg", "fill_cohesion_Pa", "fill_shear_modulus_Pa",
    "slice_kappa", "slice_psi", "slice_alpha_deg",  # the slice model, at impact
})
LABEL_FIELDS = frozenset({"name", "source"})
# Rule for fields not listed yet: slice-model and side-shear parameters act at impact only.
IMPACT_PREFIXES = ("slice_", "side_")


def is_build_field(name: str) -> bool:
    """Whether MaterialSet field `name` keys the build cache. A field in no list and not named
    by IMPACT_PREFIXES counts as a build field: an unclassified field costs a rebuild, never a
    stale build (and tests/unit/test_build_cache.py fails until it is classified)."""
    if name in BUILD_FIELDS:
        return True
    return not (name in IMPACT_FIELDS or name in LABEL_FIELDS or name.startswith(IMPACT_PREFIXES))


def cache_dir() -> Path:
    env = os.environ.get("EMBANK_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "embank-design" / "embankments"


def build_key(spec: EmbankmentSpec, seed: int, mats: MaterialSet) -> str:
    """Hash of what a build depends on: spec, seed, the build fields of `mats`, the resolution
    preset's values, builder and solver versions, kernel sources."""
    m = {k: v for k, v in mats.to_dict().items() if is_build_field(k)}
    res = asdict(preset(spec.resolution))
    return spec_hash({"spec": to_dict(spec), "seed": seed, "materials": m, "resolution": res,
                      "builder": BUILDER_VERSION, "solver": SOLVER_VERSION,
                      "kernels": numbers_hash()})


def get_built(spec: EmbankmentSpec, seed: int, mats: MaterialSet, progress=None) -> Built:
    """The built embankment for (spec, seed, materials): loaded if cached, else built and cached."""
    path = cache_dir() / f"{build_key(spec, seed, mats)}.npz"
    if path.is_file():
        try:
            return _load(path, spec, seed, cached=True)
        except (OSError, KeyError, ValueError):
            path.unlink(missing_ok=True)  # unreadable (older format): rebuild
    built = build_embankment(spec, seed, mats, progress=progress)
    save_model(path, built.model, extra=built.info,
               extra_arrays={"layer": built.layer, "side": built.side, "bond_role": built.bond_role,
                             "bond_layer": built.bond_layer})
    # Go on from the saved file, not from the model in memory: a load resets the contact history
    # and the neighbour list (io.load_model), so a run from the build just made must start from
    # what a later run will load, or the same case gives two results depending on whether its
    # build was cached (seen: the unreinforced Meano escape at 500 kJ, penetration 0.563 m from a
    # fresh build against 0.696 m from the cached one; fixed in session 6).
    return _load(path, spec, seed, cached=False)


def _load(path: Path, spec: EmbankmentSpec, seed: int, cached: bool) -> Built:
    model, info, arr = load_model(path)
    return Built(model, spec, seed, arr["layer"], arr["side"], arr["bond_role"], arr["bond_layer"],
                 dict(info, cached=cached))


