"""Stage products: typed, picklable (they go to every worker), recorded as absolute paths, and reusable:
`render --objects DIR --grasps DIR` renders from products built with `objects build --out` / `grasp --out`."""

import json
import pickle
import re
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from obman_gen.run.stages import Products


def test_products_are_absolute_paths_and_survive_pickle(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    p = Products("objects", "grasps", versions={"obman-gen": "x"}, hand_info={"side": "right"})
    assert p.objects == tmp_path / "objects" and p.grasps == tmp_path / "grasps"
    assert p.catalog == tmp_path / "objects" / "catalog.jsonl"
    back = pickle.loads(pickle.dumps(p))
    assert back == p and isinstance(back.objects, Path) and isinstance(back.grasps, Path)
    assert p.record() == {"objects": str(tmp_path / "objects"), "catalog": str(tmp_path / "objects" / "catalog.jsonl"),
                          "grasps": str(tmp_path / "grasps")}


TINY = ["--set", "image.width=48", "--set", "image.height=48", "--set", "render.samples=2", "--set", "dataset.train=2",
        "--set", "dataset.val=0", "--set", "dataset.test=0", "--set", "grasp.candidates=24",
        "--set", "grasp.anneal_steps=20", "--set", 'objects.categories=["can", "bottle"]',
        "--set", "filter.min_hand_pixels=20", "--set", "filter.min_obj_pixels=20"]


def obman_gen(*args: str):
    from click.testing import CliRunner

    from obman_gen.cli import main

    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """An object catalog and its grasps, built apart with `objects build --out` and `grasp --out`."""
    root = tmp_path_factory.mktemp("built")
    objects, grasps = root / "objects", root / "grasps"
    res = obman_gen("objects", "build", "--recipe", "smoke", *TINY, "--out", objects)
    assert res.exit_code == 0, res.output
    res = obman_gen("grasp", "--recipe", "smoke", *TINY, "--objects", objects, "--out", grasps)
    assert res.exit_code == 0, res.output
    return objects, grasps


@pytest.mark.slow
def test_render_uses_products_built_earlier(built, tmp_path):
    objects, grasps = built
    res = obman_gen("render", "--recipe", "smoke", *TINY, "--objects", objects, "--grasps", grasps, "--out", tmp_path)
    assert res.exit_code == 0, res.output
    metas = sorted((tmp_path / "train" / "meta").glob("*.pkl"))
    assert metas, res.output
    for path in metas:
        assert Path(pickle.loads(path.read_bytes())["obj_path"]).is_relative_to(objects)
    recorded = json.loads((tmp_path / "dataset.json").read_text())["products"]
    content = recorded.pop("content")
    assert recorded == {"objects": str(objects), "catalog": str(objects / "catalog.jsonl"), "grasps": str(grasps)}
    assert content == Products(objects, grasps).content()

    # Resuming with a copy of the same grasps is the same dataset; with grasps that differ it is refused.
    copy, other = tmp_path / "grasps-copy", tmp_path / "grasps-other"
    shutil.copytree(grasps, copy)
    shutil.copytree(grasps, other)
    res = obman_gen("render", "--recipe", "smoke", *TINY, "--objects", objects, "--grasps", copy, "--out", tmp_path)
    assert res.exit_code == 0 and "written 0" in res.output, res.output
    changed = edit_first_grasp(other, G=123.0)
    res = obman_gen("render", "--recipe", "smoke", *TINY, "--objects", objects, "--grasps", other, "--out", tmp_path)
    one_line_error(res, str(tmp_path), "other grasps", f"--grasps {copy}", "new --out")
    assert changed.is_file() and len(list((tmp_path / "train" / "meta").glob("*.pkl"))) == len(metas)


def edit_first_grasp(folder: Path, **changes) -> Path:
    """Change the first grasp of the first grasp file in ``folder`` and re-record its hash (a genuine,
    different product, not a corrupt one); returns the file."""
    from obman_gen.verified import seal

    path = sorted(p for p in folder.glob("*.json") if not p.name.endswith(".stats.json")
                  and p.name != "grasp_errors.json")[0]
    data = json.loads(path.read_text())
    data["grasps"][0].update(changes)
    path.write_text(json.dumps(data))
    seal(path)
    return path


def one_line_error(res, *words: str) -> None:
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    for w in words:
        assert w in lines[0], lines[0]


def test_bad_product_folders_give_one_line_errors(built, tmp_path):
    objects, grasps = built
    render = ("render", "--recipe", "smoke", *TINY, "--out", tmp_path / "out")
    (tmp_path / "empty").mkdir()
    one_line_error(obman_gen(*render, "--objects", tmp_path / "empty"), str(tmp_path / "empty"), "no catalog.jsonl",
                   "objects build")
    one_line_error(obman_gen(*render, "--objects", objects, "--grasps", tmp_path / "empty"),
                   str(tmp_path / "empty"), "no grasp file for any object", "obman-gen grasp")
    one_line_error(obman_gen(*render, "--objects", objects, "--grasps", tmp_path / "missing"),
                   str(tmp_path / "missing"), "not a folder")
    one_line_error(obman_gen("grasp", "--recipe", "smoke", "--objects", tmp_path / "empty", "--out", grasps),
                   "no catalog.jsonl")
    rejected = tmp_path / "rejected"
    rejected.mkdir()
    from obman_gen.objects.catalog import load_catalog, write_catalog

    write_catalog(rejected, [replace(e, status="rejected") for e in load_catalog(objects)])
    one_line_error(obman_gen(*render, "--objects", rejected), "no usable object")
    left = tmp_path / "left"
    shutil.copytree(grasps, left)
    path = edit_first_grasp(left, side="left")
    one_line_error(obman_gen(*render, "--objects", objects, "--grasps", left), str(path), "left hand",
                   "hand.side is 'right'")
    from obman_gen.verified import seal

    other = tmp_path / "other_hand"
    shutil.copytree(grasps, other)
    path = edit_first_grasp(other)
    data = json.loads(path.read_text())
    assert data["hand"]["name"] == "anny-hand" and len(data["hand"]["digest"]) == 64  # recorded by the search
    data["hand"] = {"name": "mano", "digest": "0" * 64}
    path.write_text(json.dumps(data))
    seal(path)
    one_line_error(obman_gen(*render, "--objects", objects, "--grasps", other), str(path), "another hand model",
                   "'mano'", "obman-gen grasp")
    nan = tmp_path / "nan"
    shutil.copytree(grasps, nan)
    path = edit_first_grasp(nan, mano_trans=[0.0, float("nan"), 0.0])
    one_line_error(obman_gen(*render, "--objects", objects, "--grasps", nan), f"{path}: grasp 0: mano_trans holds a "
                   "non-finite number", "obman-gen grasp")


def test_grasps_for_a_catalog_built_apart_are_keyed_by_its_content(built, tmp_path):
    from obman_gen.paths import grasps_dir
    from obman_gen.recipe import load_recipe

    objects, _ = built
    recipe = load_recipe("smoke")
    catalog = tmp_path / "catalog.jsonl"
    catalog.write_bytes((objects / "catalog.jsonl").read_bytes())
    assert grasps_dir(recipe, catalog=catalog) == grasps_dir(recipe, catalog=objects / "catalog.jsonl")
    assert grasps_dir(recipe, catalog=catalog) != grasps_dir(recipe)
    catalog.write_text(catalog.read_text().replace('"train"', '"val"', 1))
    assert grasps_dir(recipe, catalog=catalog) != grasps_dir(recipe, catalog=objects / "catalog.jsonl")


@pytest.mark.slow
def test_a_copied_cache_is_used_where_it_is(tmp_path, monkeypatch):
    """The cache copied to a new root (and the old one deleted) renders from the copy without
    rebuilding anything, and the metas name the copy's files."""
    from obman_gen.models import rig_cache

    rig_cache.ensure_rigs(*rig_cache.ANNY_RIGS)  # in the user's cache (exported once per machine)
    old, new = tmp_path / "old", tmp_path / "new"
    shutil.copytree(rig_cache.rig_dir(), old / "rigs" / rig_cache.rig_dir().name)
    monkeypatch.setenv("OBMAN_GEN_CACHE", str(old))
    res = obman_gen("render", "--recipe", "smoke", *TINY, "--out", tmp_path / "first")
    assert res.exit_code == 0, res.output
    shutil.copytree(old, new)
    shutil.rmtree(old)
    monkeypatch.setenv("OBMAN_GEN_CACHE", str(new))
    res = obman_gen("render", "--recipe", "smoke", *TINY, "--out", tmp_path / "second")
    assert res.exit_code == 0, res.output
    assert re.search(r"objects: (\d+) ok.*; \1 from cache", res.output), res.output
    assert re.search(r"grasps: (\d+) objects, .*, \1 cached, 0 failed", res.output), res.output
    assert "corrupt cache product" not in res.output
    metas = sorted((tmp_path / "second" / "train" / "meta").glob("*.pkl"))
    assert metas, res.output
    for path in metas:
        meta = pickle.loads(path.read_bytes())
        for key in ("obj_path", "obj_watertight_path"):
            assert Path(meta[key]).is_relative_to(new) and Path(meta[key]).is_file(), meta[key]
    recorded = json.loads((tmp_path / "second" / "dataset.json").read_text())["products"]
    content = recorded.pop("content")
    assert all(Path(p).is_relative_to(new) for p in recorded.values())
    assert content == json.loads((tmp_path / "first" / "dataset.json").read_text())["products"]["content"]
