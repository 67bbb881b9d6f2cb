"""Watertighting of each ShapeNet defect, on meshes built here (not by the generator).

The watertight solid is the set of points within `offset` r of the raw surface, plus what it
encloses; so expected volumes come from Steiner's formula for the points within r of a convex body
(for an a x b x c box: abc + 2(ab + bc + ca) r + pi (a + b + c) r^2 + 4/3 pi r^3), or are bracketed
by volume + (0.9 .. 1.1) area r for non-convex ones.
"""

import math

import manifold3d
import numpy as np
import pytest
import trimesh

from obman_gen.objects.watertight import WatertightError, WatertightParams, make_watertight

R = WatertightParams().offset_m


def offset_box_volume(a, b, c, r=R):
    return a * b * c + 2 * (a * b + b * c + c * a) * r + math.pi * (a + b + c) * r ** 2 + 4 / 3 * math.pi * r ** 3


def fine_box(extents, edge=0.002, centre=(0, 0, 0)):
    box = trimesh.creation.box(extents)
    v, f = trimesh.remesh.subdivide_to_size(box.vertices, box.faces, edge)
    return v + np.asarray(centre), f


def check_closed(wt, parts=1):
    mesh = trimesh.Trimesh(wt.vertices, wt.faces, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    solid = manifold3d.Manifold(manifold3d.Mesh(vert_properties=wt.vertices.astype(np.float32),
                                                tri_verts=wt.faces.astype(np.uint32)))
    assert solid.status() == manifold3d.Error.NoError
    assert len(mesh.split(only_watertight=False)) == parts == wt.parts
    assert mesh.volume == pytest.approx(wt.volume_m3, rel=1e-6)
    return mesh


def run(v, f, seed=0):
    return make_watertight(v, f, np.random.default_rng(seed))


def test_clean_box_matches_the_offset_solid():
    wt = run(*fine_box((0.04, 0.03, 0.02)))
    mesh = check_closed(wt)
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.04, 0.03, 0.02), rel=0.01)
    assert np.allclose(wt.com, 0, atol=1e-4)
    assert np.allclose(mesh.bounds, [[-0.02 - R, -0.015 - R, -0.01 - R], [0.02 + R, 0.015 + R, 0.01 + R]], atol=1.5e-4)
    assert R - 1e-9 <= wt.hausdorff_m <= 0.001
    corner = math.sqrt(0.02 ** 2 + 0.015 ** 2 + 0.01 ** 2) + R
    assert wt.max_radius_m == pytest.approx(corner, abs=3e-4)


def test_separate_disjoint_parts_stay_separate():
    v1, f1 = fine_box((0.02, 0.02, 0.02), centre=(-0.02, 0, 0))
    v2, f2 = fine_box((0.02, 0.02, 0.02), centre=(0.02, 0, 0))
    wt = run(np.concatenate([v1, v2]), np.concatenate([f1, f2 + len(v1)]))
    check_closed(wt, parts=2)
    assert wt.volume_m3 == pytest.approx(2 * offset_box_volume(0.02, 0.02, 0.02), rel=0.01)


def test_interpenetrating_parts_become_one_solid():
    v1, f1 = fine_box((0.04, 0.02, 0.02))
    v2, f2 = fine_box((0.02, 0.04, 0.02), centre=(0.005, 0, 0))
    wt = run(np.concatenate([v1, v2]), np.concatenate([f1, f2 + len(v1)]))
    check_closed(wt)
    union = (manifold3d.Manifold.cube((0.04, 0.02, 0.02), True)
             + manifold3d.Manifold.cube((0.02, 0.04, 0.02), True).translate((0.005, 0, 0)))
    area = union.surface_area()
    assert union.volume() + 0.9 * area * R < wt.volume_m3 < union.volume() + 1.1 * area * R
    # Flat triangles bridge the offset's sharp concave creases: up to about half a grid step more.
    assert wt.hausdorff_m <= R + 0.6 * WatertightParams().spacing_m


def test_small_holes_are_closed():
    v, f = fine_box((0.04, 0.03, 0.02))
    rng = np.random.default_rng(1)
    keep = np.setdiff1d(np.arange(len(f)), rng.choice(len(f), 6, replace=False))
    holed = trimesh.Trimesh(v, f[keep])
    assert not holed.is_watertight
    wt = run(v, f[keep])
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.04, 0.03, 0.02), rel=0.01)


def test_internal_faces_are_ignored():
    v1, f1 = fine_box((0.04, 0.03, 0.02))
    v2, f2 = fine_box((0.01, 0.01, 0.01))
    sheet_v = np.array([[-0.015, -0.01, 0], [0.015, -0.01, 0], [0.015, 0.01, 0], [-0.015, 0.01, 0]])
    v = np.concatenate([v1, v2, sheet_v])
    f = np.concatenate([f1, f2 + len(v1), np.array([[0, 1, 2], [0, 2, 3]]) + len(v1) + len(v2)])
    wt = run(v, f)
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.04, 0.03, 0.02), rel=0.01)
    assert wt.hidden_fraction > 0.05
    assert wt.hausdorff_m <= 0.001


def test_duplicate_and_flipped_faces_change_nothing():
    v, f = fine_box((0.04, 0.03, 0.02))
    rng = np.random.default_rng(2)
    flipped = f.copy()
    flip = rng.random(len(f)) < 0.3
    flipped[flip] = flipped[flip][:, ::-1]
    dup = rng.choice(len(f), len(f) // 5, replace=False)
    soup = np.concatenate([flipped, f[dup], f[dup][:, ::-1]])
    assert not trimesh.Trimesh(v, soup, process=False).is_winding_consistent
    wt = run(v, soup)
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.04, 0.03, 0.02), rel=0.01)


def test_unwelded_cracks_are_closed():
    box = trimesh.creation.box((0.04, 0.03, 0.02))
    soup_v = box.vertices[box.faces].reshape(-1, 3)          # every triangle with its own vertices
    soup_f = np.arange(len(soup_v)).reshape(-1, 3)
    wt = run(soup_v, soup_f)
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.04, 0.03, 0.02), rel=0.01)


def test_thin_blade_survives():
    """A 2 mm blade (a knife at ObMan scale) stays one solid, within 1 mm of the raw surface."""
    v, f = fine_box((0.12, 0.03, 0.002), edge=0.003)
    wt = run(v, f)
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.12, 0.03, 0.002), rel=0.02)
    assert wt.hausdorff_m <= 0.001


def test_zero_thickness_sheet_next_to_a_body_is_thickened():
    v1, f1 = fine_box((0.03, 0.03, 0.03))
    a = 0.02
    s_v, s_f = trimesh.remesh.subdivide_to_size(np.array([[0, 0, 0], [a, 0, 0], [a, a, 0], [0, a, 0]]),
                                                np.array([[0, 1, 2], [0, 2, 3]]), 0.002)
    s_v = s_v + [0.03, -a / 2, 0]                           # 1.5 cm from the box, zero thickness
    wt = run(np.concatenate([v1, s_v]), np.concatenate([f1, s_f + len(v1)]))
    check_closed(wt, parts=2)
    sheet_volume = a * a * 2 * R + math.pi * R ** 2 * 4 * a / 2 + 4 / 3 * math.pi * R ** 3
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.03, 0.03, 0.03) + sheet_volume, rel=0.01)
    assert wt.hausdorff_m <= 0.001


def test_thin_walled_open_container_keeps_its_cavity():
    outer = manifold3d.Manifold.cube((0.05, 0.05, 0.06), True)
    cup = outer - manifold3d.Manifold.cube((0.044, 0.044, 0.06), True).translate((0, 0, 0.004))
    m = cup.to_mesh()
    v, f = trimesh.remesh.subdivide_to_size(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts), 0.003)
    wt = run(v, f)
    check_closed(wt)
    assert cup.volume() + 0.9 * cup.surface_area() * R < wt.volume_m3 < cup.volume() + 1.1 * cup.surface_area() * R


def test_flat_mesh_is_rejected():
    v = np.array([[0, 0, 0], [0.05, 0, 0], [0.05, 0.05, 0], [0, 0.05, 0]], float)
    with pytest.raises(WatertightError, match="flat mesh") as info:
        run(v, np.array([[0, 1, 2], [0, 2, 3]]))
    assert info.value.kind == "flat"


def test_degenerate_mesh_is_rejected():
    v = np.array([[0, 0, 0], [0.01, 0, 0], [0.02, 0, 0], [0.0, 0.01, 0.01]], float)
    with pytest.raises(WatertightError, match="zero area"):
        run(v, np.array([[0, 1, 2], [0, 0, 3]]))


def test_oversized_mesh_is_rejected_before_allocating():
    v, f = fine_box((0.04, 0.03, 0.02), edge=0.05)
    with pytest.raises(WatertightError, match="grid nodes"):
        run(v * 100, f)


def test_stray_unreferenced_vertices_are_ignored():
    v, f = fine_box((0.03, 0.03, 0.03))
    wt = run(np.concatenate([v, [[5.0, 5.0, 5.0]]]), f)
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.03, 0.03, 0.03), rel=0.01)
