"""A 3D impact on the tiny segment (impact/runner3d.py, DESIGN §6 "In 3D"): a 300 kg cube at
8 m/s (9.6 kJ) on the 1.2 m section, half model; the outputs, the half-model's block, the
energy ledger, the pictures and `simulate --model 3d`; the measures of impact/metrics3d.py on
hand-made states."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from embank_design.config import BlockSpec, CaseSpec
from embank_design.dem3d import state as st
from embank_design.impact import metrics3d as m3
from embank_design.impact.runner import ENDED_BY
from embank_design.impact.schema import OUTPUT_KEYS

from .conftest import TINY_HALF_LENGTH_M, TINY_SPEC, cache_dir_set

CASE = CaseSpec(TINY_SPEC, BlockSpec(300.0, 8.0, "cubic", 2650.0), impact_height_m=0.9,
                max_time_s=1.0)


@pytest.fixture(scope="module")
def run(tiny_cache):
    from embank_design.impact.runner3d import run_impact3d

    with cache_dir_set(tiny_cache):
        return run_impact3d(CASE, half_length_m=TINY_HALF_LENGTH_M, pictures=True, budget=True)


def test_every_output_key_and_the_3d_ones(run):
    out = run.outputs
    for k in OUTPUT_KEYS + ("model", "n_particles", "segment_half_length_m",
                            "downhill_displacement_width_m", "downhill_displacement_z_m",
                            "model_hash", "dt_s", "impact_wall_time_s"):
        assert k in out, k
    assert out["model"] == "3d" and out["segment_half_length_m"] == TINY_HALF_LENGTH_M
    assert out["ended_by"] in ENDED_BY
    assert out["n_particles"] == run.segment.model.n_spheres and out["n_steps"] > 0


def test_the_half_block_is_half_the_real_one_and_moves_in_the_plane(run):
    B = run.segment.model.bodies
    assert B.m[0] == pytest.approx(0.5 * CASE.block.mass_kg, rel=1e-12)
    # full size: a 300 kg cube of 2650 kg/m³ has edges (300/2650)^(1/3) = 0.484 m
    assert 2.0 * B.hx[0] == pytest.approx(CASE.block.size_m, rel=1e-12)
    assert np.all(run.history["bz"] == 0.0) and np.all(run.history["bvz"] == 0.0)
    assert B.wx[0] == 0.0 and B.wy[0] == 0.0
    # its rotation stays about z: the quaternion's x and y parts are zero
    assert B.q1[0] == 0.0 and B.q2[0] == 0.0


def test_the_low_energy_impact_is_held_and_measured(run):
    out = run.outputs
    # 9.6 kJ on a 1.2 m section: held, measured with seed 0 (footprint 0.18 m, bulging 0.21 m)
    assert out["block_stopped"] and out["settled"] and not out["collapsed"]
    assert 0.05 < out["uphill_penetration_m"] < 0.5
    assert 0.0 < out["downhill_displacement_m"] < 0.5
    # the face moved over no more than the whole segment, mirrored (the width of the embankment)
    assert 0.0 < out["downhill_displacement_width_m"] <= 2.0 * TINY_HALF_LENGTH_M + 1e-9
    assert 0.0 < out["impact_duration_s"] < out["impact_time_s"]
    assert out["impact_force_kN"] > 0.0


def test_a_held_impact_leaves_the_blocks_momentum_in_the_ground(run):
    # the momentum budget (impact/budget3d.py): the block is stopped and the section at rest,
    # so the ground (the foundation's fixed spheres) holds what the block brought; what still
    # moves is the settled state's residual oscillation (kinetic < 0.5 % of the input); the
    # block ends 'clear', rebounding slowly (measured: ground 1.085, block −0.056, above
    # −0.020, below −0.009 of P0 at 0.8 s)
    b = run.outputs["momentum_budget"]
    end = b["momentum_share_at_s"][max(b["momentum_share_at_s"], key=float)]
    assert 0.9 < end["ground"] < 1.2
    assert abs(end["above"]) < 0.1 and abs(end["below"]) < 0.1
    # the plane is the built geogrid under the block's lower edge (0.9 − 0.242 = 0.658 m): the
    # net on layer 1, compacted a little under its nominal 0.6 m
    assert 0.45 < b["y_interface_m"] <= 0.658
    assert b["mass_above_kg"] > 0.0 and b["mass_below_kg"] > 0.0
    # nothing but the ground takes x-momentum: the walls are frictionless
    assert b["wall_fx_max_kN"] == pytest.approx(0.0, abs=1e-9)


def test_the_ledger_closes(run):
    out = run.outputs
    # DESIGN's energy check: closure within 2 % of the input (0.9 % measured); the ledger's
    # parts and the state's change add up to the input within that closure and the section's
    # own kinetic energy at the release (1e-3 of the input bounds it: the drift test's 0.08 mm)
    assert out["energy_balance_error"] < 0.02
    parts = sum(out[k] for k in ("energy_friction", "energy_damping", "energy_bond_breakage",
                                 "energy_elastic", "energy_kinetic", "energy_gravity"))
    assert parts == pytest.approx(1.0, abs=out["energy_balance_error"] + 1e-3)


def test_the_input_energy_is_the_half_blocks(run):
    # the energy split's first sample is the state at release: kinetic = the half block's
    # ½·(M/2)·v² (the input) plus what the built section still moves with (drift p99 0.08 mm:
    # nothing); an input counted for the whole block would read 0.5 here
    t0, kinetic0 = run.history["kinetic"][0]
    assert t0 == 0.0 and kinetic0 == pytest.approx(1.0, abs=1e-3)


def test_pictures_and_their_numbers(run, tmp_path):
    from embank_design.impact.pictures3d import write_pictures3d

    paths = write_pictures3d(run, tmp_path)
    names = {p.name for p in paths}
    assert {"section_z0_before_after.png", "downhill_map.png", "crater_map.png",
            "time_histories.png", "outputs.json"} <= names
    numbers = json.loads((tmp_path / "section_z0_before_after.json").read_text())
    assert numbers["spheres_drawn_after"] > 50
    assert numbers["broken_bonds_in_strip"] <= numbers["broken_bonds_total"]
    assert numbers["uphill_penetration_m"] == run.outputs["uphill_penetration_m"]
    dmap = np.genfromtxt(tmp_path / "downhill_map.csv", delimiter=",", names=True)
    assert np.nanmax(dmap["displacement_m"]) == pytest.approx(run.outputs["downhill_displacement_m"])


def test_simulate_3d_on_the_command_line_gives_the_same_run(run, tiny_cache, monkeypatch):
    from embank_design.cli import app

    monkeypatch.setenv("EMBANK_CACHE_DIR", str(tiny_cache))
    res = CliRunner().invoke(app, [
        "simulate", "--model", "3d", "--mass", "300", "--velocity", "8", "--impact-height", "0.9",
        "--height", "1.2", "--base-width", "2.0", "--resolution", "tiny", "--half-length", "0.6",
        "--max-time", "1.0", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout[res.stdout.index("{"):])
    # same case, seed and cached segment: the same numbers
    for k in ("uphill_penetration_m", "downhill_displacement_m", "impact_force_kN", "n_steps",
              "model_hash"):
        assert out[k] == run.outputs[k], k


@pytest.mark.parametrize("args, word", [
    (["--model", "4d"], "model"),
    (["--half-length", "2"], "half_length"),
    (["--model", "3d", "--effect", "strain_rate=1"], "effect"),
    (["--model", "3d", "--resolution", "paper"], "resolution"),
])
def test_simulate_3d_bad_input_is_named(args, word):
    from embank_design.cli import app

    res = CliRunner().invoke(app, ["simulate", "--mass", "300", "--velocity", "8", *args])
    assert res.exit_code == 2, res.output
    assert word in res.output


def test_downhill_width_and_peak_on_a_hand_made_map():
    z = np.arange(0.1, 3.0, 0.2)
    u = np.exp(-(z / 1.0) ** 2) * 0.3       # peak 0.3 m at z ≈ 0, a third of it at z = 1.05 m
    dmap = {"height_m": np.array([1.0, 2.0]), "z_m": z,
            "displacement_m": np.vstack([0.5 * u, u])}
    d = m3.downhill_displacement(dmap, full=False)
    assert d["downhill_displacement_m"] == pytest.approx(u[0])
    assert d["downhill_displacement_height_m"] == 2.0 and d["downhill_displacement_z_m"] == z[0]
    # bins with u > u0/3: z = 0.1 … 0.9 (5 bins of 0.2 m), mirrored: 2.0 m
    assert d["downhill_displacement_width_m"] == pytest.approx(2.0)
    assert m3.downhill_displacement(dmap, full=True)["downhill_displacement_width_m"] == \
        pytest.approx(1.0)


def test_torn_width_counts_one_column_of_cross_strands():
    ids = np.arange(20).reshape(5, 4)        # 5 rows along z, 4 nodes along x
    i = np.concatenate([ids[:, :-1].ravel(), ids[:-1, :].ravel()])
    j = np.concatenate([ids[:, 1:].ravel(), ids[1:, :].ravel()])
    broken = np.zeros(len(i), bool)
    # column 1 (between nodes 1 and 2) broken on rows 0-2, column 0 on row 4, one z strand
    for row in (0, 1, 2):
        broken[np.flatnonzero((i == ids[row, 1]) & (j == ids[row, 2]))] = True
    broken[np.flatnonzero((i == ids[4, 0]) & (j == ids[4, 1]))] = True
    broken[np.flatnonzero((i == ids[0, 3]) & (j == ids[1, 3]))] = True
    assert m3.torn_width(ids, i, j, broken, 0.1) == pytest.approx(0.3)


def test_the_section_footprint_reads_a_hole_in_the_face():
    # a flat uphill face of spheres on the 67° plane, over z in [0, 1]; the spheres within
    # 0.3 m of the impact point and z < 0.2 pushed 0.1 m into the section
    a = math.radians(67.0)
    n_in, t_up = np.array([math.sin(a), -math.cos(a)]), np.array([math.cos(a), math.sin(a)])
    s_ = np.arange(1.0, 4.0, 0.05)
    zz = np.arange(0.025, 1.0, 0.05)
    S, Z = np.meshgrid(s_, zz)
    xy = np.outer(S.ravel(), t_up) + 0.05 * n_in
    before = {"x": xy[:, 0], "y": xy[:, 1], "z": Z.ravel(), "r": np.full(S.size, 0.05),
              "group": np.full(S.size, st.GROUP_SOIL)}
    s_imp = np.array([0.9 / math.tan(a), 0.9]) @ t_up
    hit = (np.abs(S.ravel() - s_imp) < 0.3) & (Z.ravel() < 0.2)
    moved = xy + np.outer(hit, 0.1 * n_in)
    fp = m3.SectionFootprint(CASE, before, 0.0, 0.05)
    assert fp(moved[:, 0], moved[:, 1], Z.ravel(), before["r"]) == pytest.approx(0.1)
    # the same hole away from the section (z > 0.2) is not the section's footprint
    far = (np.abs(S.ravel() - s_imp) < 0.3) & (Z.ravel() > 0.5)
    moved2 = xy + np.outer(far, 0.1 * n_in)
    assert fp(moved2[:, 0], moved2[:, 1], Z.ravel(), before["r"]) == pytest.approx(0.0)


def test_levers_act_on_the_built_segment_and_are_in_the_model_hash(tiny_segment):
    from embank_design.embankment.materials3d import Fill3D, preset3d
    from embank_design.embankment.segment3d import ROLE_SOIL
    from embank_design.impact.provenance import model_hash_3d
    from embank_design.impact.runner3d import _material, apply_levers

    m = tiny_segment.model
    _material(m, Fill3D())
    soil = tiny_segment.bond_role == ROLE_SOIL
    kn0 = m.bonds.kn[soil].copy()
    apply_levers(m, tiny_segment, {"interface_mu": 0.6, "cohesion_factor": 3.0, "fill_mu_r": 0.3,
                                   "contact_damping": 0.5})
    ids = m.materials.id
    assert m.mats.mu[ids("fill"), ids("geogrid")] == 0.6
    assert m.mats.mu_r[ids("fill"), ids("fill")] == 0.3
    assert m.mats.beta_n[ids("block"), ids("fill")] == 0.5
    np.testing.assert_allclose(m.bonds.kn[soil], 3.0 * kn0)
    with pytest.raises(ValueError, match="lever 'friction'"):
        apply_levers(m, tiny_segment, {"friction": 1.0})
    res = preset3d("tiny")
    assert model_hash_3d(CASE, Fill3D(), res, 0.6) != \
        model_hash_3d(CASE, Fill3D(), res, 0.6, levers={"interface_mu": 0.6})
