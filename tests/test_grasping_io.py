"""Grasp files: ours, ObMan's released wrapper, mano_grasp's list (ring/pinky swap); all synthetic."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grasping.io import (
    GRASP_FIELDS,
    parse_object_grasps,
    read_mano_grasp_json,
    read_object_grasps,
    write_object_grasps,
)


def record(G, seed=1):
    return {"side": "right", "mano_pose": list(np.linspace(0, 1, 48)), "mano_trans": [0.1, 0.2, 0.3],
            "contacts": [{"part": "palm", "point": [0, 0, 0.02], "normal": [0, 0, -1.0]}], "epsilon": 0.1,
            "volume": 0.01, "N_p": 1, "palm_contact": True, "G": G, "max_penetration_mm": 0.0, "seed": seed}


def test_ours_round_trip_sorted_by_score(tmp_path):
    path = tmp_path / "02876657_abc.json"
    write_object_grasps(path, "02876657", "abc", 1.0, [record(0.5), record(2.0)])
    raw = json.loads(path.read_text())
    assert list(raw) == ["object_cat", "object_id", "object_scale", "grasps"]
    assert [g["G"] for g in raw["grasps"]] == [2.0, 0.5]
    assert all(tuple(g) == GRASP_FIELDS for g in raw["grasps"])
    back = read_object_grasps(path)
    np.testing.assert_allclose(back["grasps"][0]["mano_trans"], [0.1, 0.2, 0.3])
    assert back["grasps"][0]["mano_pose"].shape == (48,)


def test_reads_obman_released_wrapper_with_nested_trans(tmp_path):
    # as obman_render reads them: mano_trans nested [[x, y, z]], quality holds G, pose/dofs from GraspIt
    g = {"pose": [0.0, 0.1, 0.2, 0, 0, 0, 1], "dofs": [0.1] * 20, "mano_pose": [0.01 * i for i in range(48)],
         "mano_trans": [[0.01, 0.02, 0.03]], "quality": 1.7, "epsilon": 0.2, "volume": 0.03}
    path = tmp_path / "meshnet_02876657_abc_scale_125.0.json"
    path.write_text(json.dumps({"object_cat": "02876657", "object_id": "abc", "object_scale": 125.0, "grasps": [g]}))
    data = read_object_grasps(path)
    assert data["object_scale"] == 125.0
    got = data["grasps"][0]
    np.testing.assert_allclose(got["mano_trans"], [0.01, 0.02, 0.03])
    assert got["G"] == 1.7 and got["dofs"] == [0.1] * 20


def test_rejects_a_file_that_is_not_a_grasp_file(tmp_path):
    path = tmp_path / "x.json"
    path.write_text(json.dumps({"grasps": []}))
    with pytest.raises(ValueError, match="object_cat"):
        read_object_grasps(path)


def wrapper(*grasps) -> str:
    return json.dumps({"object_cat": "02876657", "object_id": "abc", "object_scale": 1.0, "grasps": list(grasps)})


@pytest.mark.parametrize("change, words", [
    ({"mano_pose": [0.0] * 45}, "mano_pose must hold 48 numbers, got 45"),
    ({"mano_pose": [float("nan")] * 48}, "mano_pose holds a non-finite number"),
    ({"mano_trans": [0.0, "x", 0.0]}, "mano_trans must hold 3 numbers"),
    ({"mano_trans": [100.0, 0.0, 0.0]}, "not metres?"),
    ({"side": "both"}, "side must be 'right' or 'left'"),
    ({"G": "high"}, "G must hold 1 numbers"),
    ({"mano_trans": None}, "mano_trans must hold 3 numbers"),
])
def test_a_grasp_that_is_not_one_is_refused_naming_file_and_grasp(change, words):
    text = wrapper(record(1.0), {**record(0.5), **change})
    with pytest.raises(ValueError, match=r"^f\.json: grasp 1: ") as info:
        parse_object_grasps(text, "f.json")
    assert words in str(info.value)


JSON = st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=4),
                    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=5),
                    max_leaves=20)


@settings(max_examples=300, deadline=None)
@given(st.one_of(JSON, st.builds(lambda g: json.loads(wrapper(g)), JSON),
                 st.builds(lambda g, k, v: json.loads(wrapper({**record(1.0), k: v})),
                           JSON, st.sampled_from(["mano_pose", "mano_trans", "side", "G", "epsilon"]), JSON)))
def test_any_json_is_a_checked_grasp_file_or_a_value_error(value):
    """Whatever a file holds, the parser returns grasps of the documented shapes or raises ValueError."""
    try:
        data = parse_object_grasps(json.dumps(value), "f.json")
    except ValueError as exc:
        assert str(exc).startswith("f.json: ")
        return
    for g in data["grasps"]:
        assert g["mano_pose"].shape == (48,) and np.isfinite(g["mano_pose"]).all()
        assert g["mano_trans"].shape == (3,) and np.isfinite(g["mano_trans"]).all()


def test_mano_grasp_ring_and_pinky_are_swapped_back(tmp_path):
    # the exporter wrote index, mid, ring, pinky, thumb: ring values land in MANO's pinky slots
    index, middle, ring, pinky, thumb = (np.full(9, v) for v in (1.0, 2.0, 3.0, 4.0, 5.0))
    written = np.concatenate([[0.5, 0.6, 0.7], index, middle, ring, pinky, thumb])
    g = {"body": "mug", "pose": [0, 0, 0, 0, 0, 0, 1], "dofs": [0.0] * 20, "mano_pose": written.tolist(),
         "mano_trans": [0.0, 0.1, 0.2], "quality": 1.0, "epsilon": 0.1, "volume": 0.01,
         "contacts": [{"link": "ring_link2", "pose": [0] * 7}, {"link": "palm", "pose": [0] * 7}],
         "link_in_contact": ["ring_link2", "palm", "pinky_link1"]}
    path = tmp_path / "mug.json"
    path.write_text(json.dumps([g]))
    got = read_mano_grasp_json(path)[0]
    mano_order = np.concatenate([[0.5, 0.6, 0.7], index, middle, pinky, ring, thumb])  # MANO: pinky before ring
    np.testing.assert_array_equal(got["mano_pose"], mano_order)
    assert [c["link"] for c in got["contacts"]] == ["pinky_link2", "palm"]
    assert got["link_in_contact"] == ["pinky_link2", "palm", "ring_link1"]
    unswapped = read_mano_grasp_json(path, swapped_ring_pinky=False)[0]
    np.testing.assert_array_equal(unswapped["mano_pose"], written)
