"""The 3D segment builder (embankment/segment3d.py, DESIGN §5a) on a tiny section: 1.2 m high
(two 0.6 m lifts), 2 m base, 67° faces, a half segment 0.6 m long, spheres of the "tiny"
preset. What is checked is the construction: the section's shape, the nets and their anchors,
the fill kept on its side of every geogrid, the symmetry plane, the packing's numbers and the
at-rest test as measured. The fill (materials3d.Fill3D) is provisional, not calibrated."""

import math

import numpy as np
import pytest

from embank_design.config import EmbankmentSpec, GeometrySpec
from embank_design.dem3d import state as st
from embank_design.embankment.materials3d import Fill3D, preset3d
from embank_design.embankment.segment3d import (DOWNHILL, ROLE_ANCHOR, ROLE_FACING, UPHILL,
                                                _Section, build_segment)

from .conftest import cache_dir_set

RES = preset3d("tiny")
SPEC = EmbankmentSpec(GeometrySpec(1.2, 2.0, 67.0, 67.0, 2), resolution="tiny")
HALF_LENGTH_M = 0.6


@pytest.fixture(scope="module")
def seg(tiny_cache):
    # the session's tiny segment (conftest.py): built once, shared with the impact's tests
    from embank_design.embankment.cache3d import get_segment

    with cache_dir_set(tiny_cache):
        return get_segment(SPEC, 0, Fill3D(), RES, HALF_LENGTH_M)


@pytest.fixture(scope="module")
def seg_u():
    return build_segment(SPEC, 0, Fill3D(), RES, 0.5, reinforced=False)


def _net_ids(segment, kind, layer, side=-1):
    for k, n in enumerate(segment.nets):
        if n["kind"] == kind and n["layer"] == layer and n["side"] == side:
            return np.flatnonzero(segment.net == k).reshape(n["n_v"], n["n_u"])
    return None


def test_the_segment_lies_inside_the_section_and_the_half_space(seg):
    s = seg.model.s
    sec = _Section(SPEC)
    body = np.isin(s.group, (st.GROUP_SOIL, st.GROUP_GEOGRID, st.GROUP_FACING))
    # every sphere of the section within one (largest) fill radius of the trapezoid: the faces
    # bulge at the release, by up to 6 cm measured (the facing is a membrane)
    for side in (UPHILL, DOWNHILL):
        assert sec.dist(s.x[body], s.y[body], side).min() > -RES.r_max_m
    assert s.y[body].min() > -RES.r_max_m
    assert s.y[body].max() < SPEC.geometry.height_m + RES.r_max_m
    # the symmetry plane and the far wall: no fill centre beyond them (overlaps of a contact
    # only); the nets' end rows lie just outside, touching them (segment3d._z_rows: the
    # symmetry condition of a tension-only net), and stay there
    soil = s.group == st.GROUP_SOIL
    assert s.z[soil].min() > 0.0 and s.z[soil].max() < HALF_LENGTH_M
    assert (s.z[soil] - s.r[soil]).min() > -0.01 * RES.r_min_m
    assert (s.z[soil] + s.r[soil]).max() < HALF_LENGTH_M + 0.01 * RES.r_min_m
    rn = seg.info["net_node_radius_m"]
    nets_ = np.isin(s.group, (st.GROUP_GEOGRID, st.GROUP_FACING))
    assert s.z[nets_].min() > -rn * 1.01 and s.z[nets_].max() < HALF_LENGTH_M + rn * 1.01
    assert np.all(s.z[s.inv_m > 0][~nets_[s.inv_m > 0]] > 0.0)
    assert seg.info["lost_spheres"] == 0


def test_every_geogrid_is_present_and_anchored_to_the_facing_on_both_faces(seg):
    b = seg.model.bonds
    anchor = (seg.bond_role == ROLE_ANCHOR) & (b.broken == 0)
    pairs = set(zip(b.i[anchor].tolist(), b.j[anchor].tolist()))
    pairs |= {(j, i) for i, j in pairs}
    for layer in range(-1, SPEC.geometry.n_layers):
        grid = _net_ids(seg, "geogrid", layer)
        assert grid is not None, f"no geogrid on layer {layer}"
        assert np.all(seg.model.s.group[grid] == st.GROUP_GEOGRID)
        for side, end in ((UPHILL, grid[:, 0]), (DOWNHILL, grid[:, -1])):
            # below: the top row of this layer's facing; above: the foot of the next layer's
            for panel_layer, row in ((layer, -1), (layer + 1, 0)):
                panel = _net_ids(seg, "facing", panel_layer, side)
                if panel is None:
                    continue
                face = set(panel[:, row].tolist())
                tied = [any((int(n), f) in pairs for f in face) for n in end]
                # all but a broken one or two (the count is reported in info)
                assert np.mean(tied) > 0.9, (layer, side, panel_layer, np.mean(tied))


def test_no_fill_sphere_passes_a_geogrid_it_was_deposited_above(seg):
    s = seg.model.s
    soil = np.flatnonzero(s.group == st.GROUP_SOIL)

    def four_nearest_y(spheres, grid):
        """Heights of the four net nodes nearest (in plan) to each sphere: the net under a
        sphere lies between them; it drapes into the trimmed layer's hollows (by up to 0.17 m
        measured), so one nearest node alone may be on a hollow's rim."""
        d2 = ((s.x[spheres, None] - s.x[grid][None, :]) ** 2
              + (s.z[spheres, None] - s.z[grid][None, :]) ** 2)
        return s.y[grid][np.argsort(d2, axis=1)[:, :4]]

    for layer in range(-1, SPEC.geometry.n_layers):
        grid = _net_ids(seg, "geogrid", layer).ravel()
        inside = (s.x[soil] > s.x[grid].min()) & (s.x[soil] < s.x[grid].max())
        above = soil[inside & (seg.layer[soil] > layer)]
        below = soil[inside & (seg.layer[soil] == layer)]
        if len(above):      # deposited above the net: its centre above all four nodes' lowest
            assert np.all(s.y[above] > four_nearest_y(above, grid).min(axis=1)), layer
        if len(below):      # the layer the net was laid on stays under it
            assert np.all(s.y[below] < four_nearest_y(below, grid).max(axis=1)), layer


def test_porosity_and_unit_weight_are_reported_and_plausible(seg):
    info = seg.info
    # a compacted polydisperse packing (element3d: 0.33-0.45 in a small box); the whole window
    # of a 0.6 m segment holds the loose zones at the end walls, the core (2 r_max off them)
    # does not: measured 0.45 and 0.37
    assert 0.33 < info["porosity_core"] < 0.42
    assert info["porosity_core"] < info["porosity"] < 0.48
    fill = Fill3D()
    assert info["unit_weight_kN_m3"] == pytest.approx(
        fill.density_kg_m3 * (1 - info["porosity"]) * 9.81e-3, rel=1e-12)
    assert 15.0 < info["unit_weight_kN_m3"] < 21.0
    # every lift was plate-compacted to near 100 kPa (the servo's tolerance is 5 %)
    assert max(info["plate_stress_kPa"]) > 90.0
    by_group = info["n_particles_by_group"]
    assert sum(by_group.values()) == info["n_particles"] == seg.model.n_spheres
    assert by_group["soil"] > 200 and by_group["geogrid"] > 0 and by_group["facing"] > 0
    for key in ("dt_s", "steps", "build_wall_time_s", "unbalanced_force_ratio"):
        assert info[key] > 0 and math.isfinite(info[key]), key


def test_the_section_stands_at_rest(seg):
    info = seg.info
    # DESIGN §5a: no bond broken and drift below 1 mm over 1 s with no local damping.
    # Measured (seed 0): all free spheres p99 0.08 mm, largest 0.46 mm; the fill p99 3 µm.
    # Before the nets' end rows sat outside the end walls the facing folded up along z at the
    # release and the nets' nodes drifted p99 23-29 mm
    assert info["at_rest_bonds_broken"] == 0
    assert info["drift_p99_m"] < 1e-3
    assert info["drift_fill_p99_m"] < 1e-3
    # what the construction broke is reported (measured: 6 geogrid strands of 606, draped
    # into the trimmed layer's hollows under the next lift's 100 kPa plate)
    assert info["bonds_broken_after_bonding"] == 0
    assert info["bonds_broken_in_construction"] < 0.02 * info["n_bonds"]


def test_unreinforced_has_no_geogrid_and_its_panels_are_tied(seg_u):
    s = seg_u.model.s
    assert not np.any(s.group == st.GROUP_GEOGRID)
    b = seg_u.model.bonds
    ties = seg_u.bond_role == ROLE_FACING
    for side in (UPHILL, DOWNHILL):
        lower = _net_ids(seg_u, "facing", 0, side)[:, -1]
        upper = _net_ids(seg_u, "facing", 1, side)[:, 0]
        tied = np.isin(b.i[ties], upper) & np.isin(b.j[ties], lower)
        assert tied.sum() == len(upper)
    info = seg_u.info
    assert info["reinforced"] is False and info["bonds_before_release"] is True
    # it stands (DESIGN §5a) with its cohesion bonded before the release (measured, seed 0:
    # drift p99 0.64 mm, largest 1.7 mm, 1 bond broken in the release, none at rest; without
    # it the faces folded out 0.2-0.3 m and the drift was p99 3.8 mm)
    assert info["at_rest_bonds_broken"] == 0
    assert info["drift_p99_m"] < 1e-3
    assert info["lost_spheres"] == 0


@pytest.mark.parametrize("kwargs, name", [
    ({"half_length_m": 0.1}, "half_length_m"),
    ({"seed": -1}, "seed"),
    ({"spec": EmbankmentSpec(GeometrySpec(1.5, 2.5, 67.0, 67.0, 2))}, "layer thickness"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"spec": SPEC, "seed": 0, "fill": Fill3D(), "res": RES, "half_length_m": HALF_LENGTH_M}
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        build_segment(**args)


# ---- the build cache (embankment/cache3d.py), on a small hand-made segment: no build --------

def _small_segment():
    from embank_design.dem3d import nets
    from embank_design.dem3d.materials import Material
    from embank_design.dem3d.model import Model
    from embank_design.embankment.segment3d import Segment

    m = Model()
    m.add_material(Material("fill", 1e6, 5e5, 0.5, 0.2, 0.2))
    m.add_material(Material("wall", 1e6, 5e5, 0.0))
    m.set_pair("fill", "wall", mu=0.0)
    idx = m.add_spheres([0.0, 0.11, 0.3], [0.06, 0.06, 0.2], [0.1, 0.1, 0.1], 0.06, 2000.0, "fill")
    m.add_wall((0, 0, 0), (0, 1, 0), "wall")
    m.add_bonds(nets.net_bonds(idx[:1], idx[1:2], 0.11, 1e5, 0.1, 0.0))
    m.run(200)
    n = m.n_spheres
    return Segment(m, SPEC, 3, 0.6, np.zeros(n, int), np.full(n, -1), np.full(n, -1),
                   np.zeros(1, int), np.zeros(1, int), nets=[{"kind": "geogrid"}],
                   info={"porosity": 0.4, "n_particles": n})


def test_a_cached_segment_is_the_saved_state(tmp_path, monkeypatch):
    from embank_design.embankment import cache3d

    monkeypatch.setenv("EMBANK_CACHE_DIR", str(tmp_path))
    built = []

    def fake_build(*args, **kwargs):
        built.append(args)
        return _small_segment()

    monkeypatch.setattr(cache3d, "build_segment", fake_build)
    first = cache3d.get_segment(SPEC, 3, Fill3D(), RES, 0.6)
    second = cache3d.get_segment(SPEC, 3, Fill3D(), RES, 0.6)
    assert len(built) == 1 and first.info["cached"] is False and second.info["cached"] is True
    ref = _small_segment().model
    for name in ("s", "walls", "bonds"):
        for f, a, b in zip(getattr(ref, name)._fields, getattr(ref, name), getattr(second.model, name)):
            np.testing.assert_array_equal(a, b, err_msg=f"{name}.{f}")
    assert second.model.time_s == ref.time_s and second.nets == [{"kind": "geogrid"}]
    # a run from the fresh build's file and one from the cached file give the same numbers
    first.model.run(300)
    second.model.run(300)
    np.testing.assert_array_equal(first.model.s.y, second.model.s.y)
    # another seed, fill, length or reinforcement is another build
    keys = {cache3d.segment_key(SPEC, 3, Fill3D(), RES, 0.6),
            cache3d.segment_key(SPEC, 4, Fill3D(), RES, 0.6),
            cache3d.segment_key(SPEC, 3, Fill3D(mu=0.4), RES, 0.6),
            cache3d.segment_key(SPEC, 3, Fill3D(), RES, 0.8),
            cache3d.segment_key(SPEC, 3, Fill3D(), RES, 0.6, reinforced=False),
            cache3d.segment_key(SPEC, 3, Fill3D(), preset3d("campaign"), 0.6)}
    assert len(keys) == 6
