"""Bad input: each broken model gets a clear rejected entry, and the batch goes on."""

import dataclasses

import numpy as np
import pytest
from PIL import Image

from obman_gen.objects import build_catalog
from obman_gen.objects import catalog as catalog_module

from test_objects_catalog import CUBE_OBJ, Cfg, write_model

BOTTLE = "02876657"


def flat_obj() -> str:
    return ("mtllib model_normalized.mtl\nv 0 0 0\nv 0.7 0 0\nv 0.7 0.7 0\nv 0 0.7 0\n"
            "usemtl box\nf 1 2 3\nf 1 3 4\n")


def collinear_obj() -> str:
    return "mtllib model_normalized.mtl\nv 0 0 0\nv 0.5 0 0\nv 1 0 0\nusemtl box\nf 1 2 3\nf 3 2 1\n"


def huge_obj(n_faces: int) -> str:
    return CUBE_OBJ + "f 1 2 3\n" * n_faces


# model id -> (how to write it, expected error kind, words the message must contain)
CASES = {
    "empty": (lambda root, m: write_model(root, BOTTLE, m, obj_text=""), "empty", ["empty"]),
    "truncated_vertex": (lambda root, m: write_model(root, BOTTLE, m, obj_text=CUBE_OBJ[:CUBE_OBJ.index("v 0.288675 0.288675 0.288675") + 14]),
                         "truncated", ["line", "truncated"]),
    "truncated_faces": (lambda root, m: write_model(root, BOTTLE, m, obj_text="\n".join(
        l for l in CUBE_OBJ.splitlines() if not l.startswith("v 0.288675 0.288675 0.288675"))), "truncated",
        ["vertex 8", "truncated"]),
    "binary": (lambda root, m: _binary(root, m), "not_mesh", ["binary"]),
    "text": (lambda root, m: write_model(root, BOTTLE, m, obj_text="hello, this is not a mesh\n"), "not_mesh",
             ["not an OBJ mesh"]),
    "nan": (lambda root, m: write_model(root, BOTTLE, m, obj_text=CUBE_OBJ.replace("v -0.288675 -0.288675 0.288675",
                                                                                   "v nan -0.288675 0.288675")),
            "nan", ["NaN", "vertex 5"]),
    "flat": (lambda root, m: write_model(root, BOTTLE, m, obj_text=flat_obj()), "flat", ["flat mesh"]),
    "zero_volume": (lambda root, m: write_model(root, BOTTLE, m, obj_text=collinear_obj()), "degenerate",
                    ["zero area"]),
    "huge": (lambda root, m: write_model(root, BOTTLE, m, obj_text=huge_obj(600_000)), "too_many_faces",
             ["600006 faces", "max_faces"]),
    "no_mtl_file": (lambda root, m: write_model(root, BOTTLE, m, mtl=None), "missing_mtl",
                    ["model_normalized.mtl", "missing"]),
    "no_mtllib": (lambda root, m: write_model(root, BOTTLE, m, obj_text=CUBE_OBJ.replace("mtllib model_normalized.mtl\n", "")),
                  "missing_mtl", ["mtllib"]),
    "no_texture": (lambda root, m: write_model(root, BOTTLE, m, texture=False), "missing_texture",
                   ["texture0.png", "missing"]),
    "no_obj": (lambda root, m: (root / BOTTLE / m / "models").mkdir(parents=True), "missing_file", ["not found"]),
}


def _binary(root, model):
    path = write_model(root, BOTTLE, model)
    img = root / "noise.png"
    Image.fromarray(np.random.default_rng(0).integers(0, 255, (32, 32, 3), dtype=np.uint8)).save(img)
    path.write_bytes(img.read_bytes())
    return path


@pytest.fixture(scope="module")
def bad_catalog(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad_shapenet")
    write_model(root, BOTTLE, "good")
    for model, (make, _, _) in CASES.items():
        make(root, model)
    entries = build_catalog(Cfg(shapenet_root=str(root), categories=("bottle",)), 0, root.parent / "bad_out",
                            progress=False)
    return root, {e.id: e for e in entries}


def test_good_model_survives_the_bad_ones(bad_catalog):
    _, entries = bad_catalog
    assert entries["good"].status == "ok"
    assert len(entries) == len(CASES) + 1


@pytest.mark.parametrize("model", list(CASES))
def test_each_bad_input_is_rejected_clearly(bad_catalog, model):
    root, entries = bad_catalog
    entry = entries[model]
    _, kind, words = CASES[model]
    assert entry.status == "rejected" and entry.watertight_path == ""
    assert entry.error_kind == kind
    assert str(root / BOTTLE / model) in entry.error          # names the file
    for word in words:
        assert word in entry.error
    assert ";" in entry.error                                  # ... and says what to do


def test_unexpected_errors_do_not_crash_the_batch(tmp_path, monkeypatch):
    write_model(tmp_path / "sn", BOTTLE, "a")
    write_model(tmp_path / "sn", BOTTLE, "b")
    real = catalog_module.make_watertight
    calls = []

    def flaky(vertices, faces, rng, params):
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError("boom")
        return real(vertices, faces, rng, params)

    monkeypatch.setattr(catalog_module, "make_watertight", flaky)
    entries = build_catalog(Cfg(shapenet_root=str(tmp_path / "sn"), categories=("bottle",)), 0, tmp_path / "out",
                            progress=False)
    assert [e.status for e in entries] == ["rejected", "ok"]
    assert "RuntimeError: boom" in entries[0].error and entries[0].error_kind == "unexpected"


def test_keyboard_interrupt_stops_the_batch(tmp_path, monkeypatch):
    write_model(tmp_path / "sn", BOTTLE, "a")

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(catalog_module, "make_watertight", interrupted)
    with pytest.raises(KeyboardInterrupt):
        build_catalog(Cfg(shapenet_root=str(tmp_path / "sn"), categories=("bottle",)), 0, tmp_path / "out",
                      progress=False)


def test_hausdorff_bound_rejects(tmp_path):
    write_model(tmp_path / "sn", BOTTLE, "a")
    cfg = dataclasses.replace(Cfg(shapenet_root=str(tmp_path / "sn"), categories=("bottle",)), hausdorff_max_mm=0.3)
    (entry,) = build_catalog(cfg, 0, tmp_path / "out", progress=False)
    assert entry.status == "rejected" and entry.error_kind == "hausdorff"
    assert "hausdorff_max_mm = 0.3" in entry.error and entry.hausdorff_mm > 0.3


def test_missing_category_folder_is_a_clear_error(tmp_path):
    (tmp_path / "sn").mkdir()
    with pytest.raises(Exception, match="no folder for category 'bottle'"):
        build_catalog(Cfg(shapenet_root=str(tmp_path / "sn"), categories=("bottle",)), 0, tmp_path / "out",
                      progress=False)
