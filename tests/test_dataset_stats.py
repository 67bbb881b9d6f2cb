"""stats: geometry against closed forms (boxes), the gravity simulation on simple supports, and
compute_stats end to end on a hand-built dataset whose hand box sinks 5 mm into the cube."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest
import trimesh
from PIL import Image

from obman_gen.dataset import stats as S
from test_dataset_synthetic import build_dataset


def open_box(extents, centre=(0, 0, 0)):
    """A box mesh with its +z face removed (a square boundary loop, like the hand's wrist)."""
    box = trimesh.creation.box(extents=extents)
    keep = ~(box.face_normals[:, 2] > 0.9)
    return box.vertices + np.asarray(centre), box.faces[keep]


def test_closing_an_open_mesh_gives_the_box():
    v, f = open_box((0.02, 0.03, 0.04))
    loops = S.boundary_loops(f)
    assert [len(x) for x in loops] == [4]
    cv, cf = S.closed_hand(v, f, loops)
    m = S._manifold(cv, cf)
    assert m is not None and m.volume() == pytest.approx(0.02 * 0.03 * 0.04, rel=1e-5)


def test_signed_distance_of_a_cube():
    box = trimesh.creation.box(extents=(0.04, 0.04, 0.04))
    sdf = S.SignedSurfaceDistance(box.vertices, box.faces)
    rng = np.random.default_rng(0)
    p = rng.uniform(-0.03, 0.03, (2000, 3))
    q = np.abs(p) - 0.02  # closed form of a box's signed distance
    truth = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(1), 0)
    d, _ = sdf.signed(p)
    near = np.abs(truth) < 0.005
    assert (np.sign(d) == np.sign(truth)).all()
    assert np.abs(d - truth)[near].max() < 1e-6


def _geometry(tmp_path, extents=(0.04, 0.04, 0.04)):
    path = tmp_path / "box.ply"
    path.write_bytes(trimesh.creation.box(extents=extents).export(file_type="ply"))
    S.object_geometry.cache_clear()
    return S.object_geometry(str(path))


def test_simulation_supports_and_drops(tmp_path):
    geom = _geometry(tmp_path)
    g = np.array([0.0, -9.81, 0.0])
    xs = np.linspace(-0.03, 0.03, 13)
    plate = np.array([[a, -0.0201, b] for a in xs for b in xs])  # 0.1 mm below the cube
    assert S.simulate_displacement(geom, plate, g) < 1e-3  # rests on it
    assert S.simulate_displacement(geom, np.full((1, 3), 1.0), g) == S.DROP_M  # nothing holds it
    walls = np.array([[s * 0.0201, a, b] for s in (-1, 1) for a in xs for b in xs])
    assert S.simulate_displacement(geom, walls, g) == S.DROP_M  # touching sides, no squeeze: slides out
    squeeze = np.array([[s * 0.0195, a, b] for s in (-1, 1) for a in xs for b in xs])
    assert S.simulate_displacement(geom, squeeze, g) < 0.02  # squeezed 0.5 mm: friction holds it
    # a free fall is a free fall: 1/2 g t^2 before it counts as dropped
    assert S.simulate_displacement(geom, np.full((1, 3), 1.0), g, seconds=0.05) == pytest.approx(
        0.5 * 9.81 * 0.05 ** 2, rel=0.05)


def make_penetrating_dataset(tmp_path):
    """Our layout, with a watertight cube and a closed-but-for-one-face hand box sunk 5 mm into it."""
    build_dataset(tmp_path, ids=(0, 3), exr=True)
    data = tmp_path / "data"
    scale = 0.04
    cube = trimesh.creation.box(extents=(2, 2, 2))
    ply = tmp_path / "cube_watertight.ply"
    ply.write_bytes(trimesh.Trimesh(cube.vertices * scale, cube.faces).export(file_type="ply"))
    hand_v, hand_f = open_box((0.02, 0.02, 0.02))
    manifest = json.loads((data / "dataset.json").read_text())
    manifest["hand"] = {"faces": hand_f.tolist(), "num_verts": len(hand_v)}
    (data / "dataset.json").write_text(json.dumps(manifest))
    for path in sorted((data / "train" / "meta").glob("*.pkl")):
        meta = pickle.loads(path.read_bytes())
        A = np.asarray(meta["affine_transform"], float)
        R, t = A[:3, :3] / scale, A[:3, 3]
        centre_local = np.array([scale + 0.01 - 0.005, 0, 0])  # hand box 5 mm into the +x face
        meta["verts_3d"] = ((hand_v + centre_local) @ R.T + t).astype(np.float32)
        meta["obj_watertight_path"] = str(ply)
        meta["class_id"] = "02946921"
        path.write_bytes(pickle.dumps(meta, protocol=2))
    return data


def test_compute_stats_end_to_end(tmp_path):
    data = make_penetrating_dataset(tmp_path)
    out = tmp_path / "stats"
    stats = S.compute_stats(data, out, grasps_dir=tmp_path / "no_grasps", workers=1)
    assert stats["samples"] == 2
    assert stats["max_penetration_mm"]["min"] == pytest.approx(5.0, abs=1e-3)
    assert stats["intersection_cm3"]["median"] == pytest.approx(0.5 * 2 * 2, rel=1e-3)  # 5 mm x 2 cm x 2 cm
    assert stats["class_balance"] == {"can": 2}
    assert "N_p" not in stats and stats["grasp_file_matches"] == 0
    regions = stats["contact_regions"]
    assert regions["samples"] == 2 and sorted(regions["vertex_ids"]) == sorted(
        np.nonzero(open_box((0.02, 0.02, 0.02))[0][:, 0] < 0)[0].tolist())  # the 4 sunk corners
    assert stats["displacement_mm"]["count"] == 2
    for name in ("stats.json", "contact_map.png", "class_balance.png", "grasp_epsilon.png",
                 "max_penetration_mm.png", "intersection_cm3.png", "displacement_mm.png", "z.png"):
        assert (out / name).is_file(), name
    assert Image.open(out / "contact_map.png").size[0] > 100
    assert json.loads((out / "stats.json").read_text())["samples"] == 2


def test_grasp_file_lookup(tmp_path):
    grasps = tmp_path / "grasps"
    grasps.mkdir()
    record = {"G": 0.5, "N_p": 4, "palm_contact": True}
    (grasps / "02946921_cube0001.json").write_text(json.dumps({"grasps": [{"G": 0.1, "N_p": 2,
                                                                             "palm_contact": False}, record]}))
    meta = {"class_id": "02946921", "sample_id": "cube0001", "grasp_quality": 0.5}
    assert S.grasp_record(meta, (grasps,)) == record
    assert S.grasp_record({**meta, "grasp_quality": 0.3}, (grasps,)) is None
