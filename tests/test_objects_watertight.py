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
    # Flat triangles bridged the offset's concave creases by up to half a grid step (1.10 mm here);
    # the edges across them are split onto the offset.
    assert wt.hausdorff_m <= R + 0.35 * WatertightParams().spacing_m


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


# ---------------------------------------------------------------- what the raw mesh encloses
# The solid also holds every point the raw mesh encloses (winding number of its closed parts > 0.5):
# the filled interior of closed parts even with holes, flipped faces or as soups, the wall material
# only of hollow bodies; open sheets enclose nothing.

def loaf(edge=0.004):
    """A bread-loaf-like rounded box, 12 x 7 x 6 cm: one closed, single-sheet surface."""
    from obman_gen.objects.shapes import rounded_box
    p = rounded_box((0.12, 0.07, 0.06), 0.02, "crust", n_flat=10, n_arc=6)
    return trimesh.remesh.subdivide_to_size(p.vertices, p.faces, edge)


def soup_of(v, f, flip_share=0.0, seed=3):
    """Every triangle with its own vertices, a share of them reversed."""
    f = f.copy()
    flip = np.random.default_rng(seed).random(len(f)) < flip_share
    f[flip] = f[flip][:, ::-1]
    return v[f].reshape(-1, 3), np.arange(3 * len(f)).reshape(-1, 3)


def contains(wt, points):
    return trimesh.Trimesh(wt.vertices, wt.faces, process=False).contains(np.atleast_2d(points))


def test_closed_loaf_with_a_hole_is_filled_not_a_shell():
    """The issue's loaf: a hole wider than hole_close used to let the flood fill in (a 36 cm3 shell)."""
    v, f = loaf()
    enclosed = trimesh.Trimesh(v, f).volume
    hole = np.linalg.norm(v[f].mean(axis=1) - [0, -0.035, 0], axis=1) < 0.002     # ~5.5 mm wide
    wt = run(v, f[~hole])
    check_closed(wt)
    area = trimesh.Trimesh(v, f).area
    assert enclosed + 0.9 * area * R < wt.volume_m3 < enclosed + 1.1 * area * R
    assert wt.raw_volume_m3 == pytest.approx(enclosed, rel=0.03)
    assert wt.filled_fraction > 0.99
    assert contains(wt, [0, -0.03, 0]).all()                                     # no dent at the hole
    assert wt.hausdorff_m <= 0.0015


@pytest.mark.parametrize("flip_share", [0.0, 0.08])
def test_loaf_soup_with_flipped_faces_is_filled(flip_share):
    v, f = loaf(edge=0.006)
    enclosed = trimesh.Trimesh(v, f).volume
    wt = run(*soup_of(v, f, flip_share))
    check_closed(wt)
    assert enclosed < wt.volume_m3 < enclosed + 1.1 * trimesh.Trimesh(v, f).area * R
    assert wt.raw_volume_m3 == pytest.approx(enclosed, rel=0.03)
    assert wt.filled_fraction > 0.99


def hollow_box(outer=(0.06, 0.05, 0.04), wall=0.002):
    """A closed box with walls `wall` thick: the outer surface faces out, the inner one faces the cavity."""
    vo, fo = fine_box(outer, edge=0.004)
    vi, fi = fine_box(tuple(e - 2 * wall for e in outer), edge=0.004)
    return np.concatenate([vo, vi]), np.concatenate([fo, fi[:, ::-1] + len(vo)])


def test_box_with_2mm_walls_is_its_walls():
    """Winding number 1 only in the wall material: the cavity stays empty (the old flood fill filled it)."""
    v, f = hollow_box()
    wt = run(v, f)
    check_closed(wt, parts=2)                                  # the outer surface and the cavity's
    a, b, c = 0.06 - 0.004, 0.05 - 0.004, 0.04 - 0.004
    walls = 0.06 * 0.05 * 0.04 - a * b * c
    expected = offset_box_volume(0.06, 0.05, 0.04) - (a - 2 * R) * (b - 2 * R) * (c - 2 * R)
    assert wt.volume_m3 == pytest.approx(expected, rel=0.02)
    assert wt.raw_volume_m3 == pytest.approx(walls, rel=0.1)
    assert wt.filled_fraction > 0.99
    assert not contains(wt, [0, 0, 0]).any()
    assert contains(wt, [0.029, 0, 0]).all()                   # inside the wall


def test_nested_parts_a_ball_in_a_hollow_box_and_a_box_in_a_box():
    v, f = hollow_box()
    ball = trimesh.creation.icosphere(3, 0.01)
    v2 = np.concatenate([v, ball.vertices])
    f2 = np.concatenate([f, ball.faces + len(v)])
    wt = run(v2, f2)
    check_closed(wt, parts=3)
    assert contains(wt, [[0, 0, 0], [0.029, 0, 0]]).all()
    assert not contains(wt, [0.02, 0, 0]).any()                # the cavity between ball and walls
    # A closed part inside another (both facing out): one filled solid.
    vo, fo = fine_box((0.04, 0.03, 0.02))
    vi, fi = fine_box((0.01, 0.01, 0.01))
    wt = run(np.concatenate([vo, vi]), np.concatenate([fo, fi + len(vo)]))
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(offset_box_volume(0.04, 0.03, 0.02), rel=0.01)


@pytest.mark.parametrize("soup", [False, True])
def test_torus_matches_the_offset_torus(soup):
    major, minor = 0.03, 0.008
    t = trimesh.creation.torus(major, minor, major_sections=96, minor_sections=32)
    v, f = soup_of(t.vertices, t.faces, 0.08) if soup else (t.vertices, t.faces)
    wt = run(v, f)
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(2 * math.pi ** 2 * major * (minor + R) ** 2, rel=0.02)
    assert not contains(wt, [0, 0, 0]).any()                   # the hole stays open
    assert wt.filled_fraction > 0.99


def test_zero_thickness_bowl_stays_a_shell():
    """An open sheet encloses nothing, though its bare winding number exceeds 0.5 near the bottom."""
    sphere = trimesh.creation.icosphere(4, 0.05)
    keep = sphere.triangles_center[:, 2] < 0
    bowl = trimesh.Trimesh(sphere.vertices, sphere.faces[keep])
    wt = run(bowl.vertices, bowl.faces)
    check_closed(wt)
    assert wt.volume_m3 == pytest.approx(2 * R * bowl.area, rel=0.05)
    assert not contains(wt, [0, 0, -0.04]).any()
    assert wt.raw_volume_m3 == 0.0 and wt.filled_fraction == 1.0
    assert wt.capped_hole_m == 0.0                             # an open sheet's rim is no hole to cap


def scan_ball(hole_mm, radius=0.04, noise=0.00015, seed=0):
    """A noisy scan of a ball (an orange, 8 cm): faces whose centres lie within hole_mm / 2 of the
    top axis are missing, where the scanner saw nothing; vertices jitter 0.15 mm along the radius."""
    s = trimesh.creation.icosphere(5, radius)
    v = s.vertices * (1 + np.random.default_rng(seed).normal(0, noise / radius, (len(s.vertices), 1)))
    c = v[s.faces].mean(axis=1)
    return v, s.faces[(np.linalg.norm(c[:, :2], axis=1) > hole_mm / 2e3) | (c[:, 2] < 0)]


def distance_to_disc(points, z, radius):
    """Distance from points to the horizontal disc of that radius centred on the z axis at height z."""
    rho = np.linalg.norm(points[:, :2], axis=1)
    return np.hypot(np.maximum(rho - radius, 0.0), points[:, 2] - z)


def test_scan_with_an_8mm_hole_is_filled_and_its_cap_measured_against_the_hole():
    """Was rejected: the cap's centre lies ~5 mm from the nearest raw surface (more than hausdorff_max_mm)."""
    v, f = scan_ball(8)
    raw = trimesh.Trimesh(v, f, process=False)
    rim = np.unique(raw.edges_sorted[trimesh.grouping.group_rows(raw.edges_sorted, require_count=1)])
    rim_radius, rim_z = np.linalg.norm(v[rim, :2], axis=1).max(), v[rim, 2].mean()
    assert rim_radius > 0.004
    wt = run(v, f)
    check_closed(wt)
    assert wt.capped_hole_m == pytest.approx(2 * rim_radius, rel=0.1)
    ball = 4 / 3 * math.pi * 0.04 ** 3
    assert wt.raw_volume_m3 == pytest.approx(ball, rel=0.02) and wt.filled_fraction > 0.99
    assert wt.volume_m3 == pytest.approx(4 / 3 * math.pi * (0.04 + R) ** 3, rel=0.02)
    assert contains(wt, [[0, 0, rim_z - 0.001], [0, 0, 0]]).all()                  # no dent under the hole
    pts = trimesh.sample.sample_surface(trimesh.Trimesh(wt.vertices, wt.faces), 20000, seed=1)[0]
    to_raw = trimesh.proximity.closest_point(raw, pts)[1]
    assert to_raw.max() > 0.002                                 # the cap, far from every raw face
    to_hole = np.minimum(to_raw, distance_to_disc(pts, rim_z, rim_radius))
    assert wt.hausdorff_m == pytest.approx(to_hole.max(), abs=2e-4)
    assert wt.hausdorff_m <= 0.0012
