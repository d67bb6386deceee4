"""Column names of one impact result (DESIGN §6) and of a campaign row (inputs + outputs).

Pure Python; `design`, `plots`, `report` and `gap` read result tables through these names.
"""

# Inputs of a case, as they appear in a campaign row (engineering units where the name says so).
INPUT_COLUMNS = (
    "case_id",                # human-readable id within a campaign
    "spec_hash",              # config.spec_hash(CaseSpec)
    "model_hash",             # impact.provenance.model_hash of the case (materials, solver...)
    "energy_kJ",              # block kinetic energy at impact [kJ]
    "mass_kg",                # block mass [kg]
    "velocity_m_s",           # block speed [m/s]
    "shape",                  # cubic | spherical
    "block_size_m",           # cube side or sphere diameter [m]
    "impact_height_m",        # block centre elevation above the base [m]
    "thickness_at_impact_m",  # sp [m]
    "sp_over_h",              # sp/h [-]
    "height_m", "base_width_m", "crest_width_m", "uphill_face_deg", "downhill_face_deg",
    "n_layers",
    "reinforced",             # bool
    "resolution",             # tiny | campaign | paper
    "seed",
    "effects",                # "name=strength;name=strength" or ""
    "impact_number",
    "slice_model",            # B | C (DESIGN §2)
    "slice_parameter",        # kappa (B) or psi (C) the run used [-]
)

# Measured outputs of every run (DESIGN §6), SI.
OUTPUT_KEYS = (
    "uphill_penetration_m",
    "uphill_penetration_peak_m",
    "downhill_displacement_m",
    "downhill_displacement_height_m",
    "crest_settlement_m",
    "broken_bonds_geogrid",
    "broken_bonds_facing",
    "ruptured_layers",
    "block_stopped",
    "settled",
    "ended_by",               # rest | escape | rupture | max_time (impact/runner.py)
    "collapsed",
    "max_impact_force_N_per_m",
    "impact_force_kN",
    "impact_duration_s",
    "energy_friction",
    "energy_damping",
    "energy_bond_breakage",
    "energy_elastic",
    "energy_kinetic",
    "energy_side_shear",
    "energy_balance_error",
    "slice_width_m",
    "porosity",
    "unit_weight_kN_m3",
    "prep_broken_bonds",
    "n_disks",
    "n_steps",
    "wall_time_s",
    "solver_version",
    "spec_hash",
)

CAMPAIGN_COLUMNS = INPUT_COLUMNS + tuple(k for k in OUTPUT_KEYS if k not in INPUT_COLUMNS)
