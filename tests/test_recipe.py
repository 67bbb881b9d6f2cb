"""Recipes: loading, inheritance, defaults in one place, and one-line errors for each mistake."""

import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import pytest

from obman_gen.errors import RecipeError
from obman_gen.recipe import CATEGORIES, RECIPES_DIR, Recipe, all_keys, keys_markdown, load_recipe, to_toml

ROOT = Path(__file__).resolve().parent.parent


def write(tmp_path: Path, text: str, name: str = "r.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_obman_recipe_carries_obman_settings():
    r = load_recipe(RECIPES_DIR / "obman.toml")
    assert (r.image.width, r.image.height) == (256, 256)
    assert r.camera.focal_px == 480.0
    assert (r.camera.z_min, r.camera.z_max) == (0.5, 0.8)
    assert r.filter.min_hand_pixels == 100 and r.filter.min_obj_pixels == 100
    assert r.filter.min_obj_visibility == 0.4
    assert r.grasp.keep == 2
    assert set(r.objects.categories) == set(CATEGORIES) and len(CATEGORIES) == 9


def test_smoke_extends_obman_and_has_one_object_per_category():
    r = load_recipe("smoke")
    assert r.objects.per_class == 1 and set(r.objects.categories) == set(CATEGORIES)
    assert r.camera.focal_px == 480.0  # inherited
    assert r.image.width < 256 and r.dataset.train <= 10


def test_every_shipped_recipe_loads():
    for p in sorted(RECIPES_DIR.glob("*.toml")):
        assert isinstance(load_recipe(p), Recipe), p


def test_frozen():
    r = load_recipe("smoke")
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.image.width = 3


def test_extends_overrides_only_what_it_sets(tmp_path):
    write(tmp_path, "[image]\nwidth = 64\nheight = 32\n", "base.toml")
    r = load_recipe(write(tmp_path, 'extends = "base.toml"\n[image]\nheight = 48\n'))
    assert (r.image.width, r.image.height) == (64, 48)


def test_extends_cycle_is_an_error(tmp_path):
    write(tmp_path, 'extends = "b.toml"\n', "a.toml")
    write(tmp_path, 'extends = "a.toml"\n', "b.toml")
    with pytest.raises(RecipeError, match="cycle"):
        load_recipe(tmp_path / "a.toml")


@pytest.mark.parametrize("text, pattern", [
    ("[camera]\nz_mxa = 0.7\n", r"unknown key 'camera.z_mxa'; did you mean 'camera.z_max'"),
    ("[camra]\nz_max = 0.7\n", r"unknown section 'camra'; did you mean 'camera'"),
    ("[image]\nwidth = \"wide\"\n", r"key 'image.width': expected an integer"),
    ("[image]\nwidth = 2.5\n", r"key 'image.width': expected an integer"),
    ("[render]\ndenoise = 1\n", r"key 'render.denoise': expected true or false"),
    ("[image]\nwidth = 3\n", r"key 'image.width': 3 is too small; allowed: int, in \[16, 8192\]"),
    ("[filter]\nmin_obj_visibility = 1.5\n", r"too large"),
    ("[lighting]\nmode = \"disco\"\n", r"'disco' is not allowed; allowed: str, one of sh, physical"),
    ("[objects]\ncategories = [\"bottle\", \"chair\"]\n", r"'chair' is not allowed"),
    ("[objects]\nshapenet_root = \"nowhere/ShapeNetCore.v2\"\n", r"does not exist"),
    ("[camera]\nz_min = 0.9\nz_max = 0.6\n", r"z_min.*larger than"),
    ("[hand]\nsource = \"mano\"\n", r"'hand.source' = \"mano\" needs 'hand.mano_dir'"),
    ("[image\nwidth = 3\n", r"not valid TOML"),
])
def test_errors_name_file_key_and_what_is_allowed(tmp_path, text, pattern):
    p = write(tmp_path, text)
    with pytest.raises(RecipeError, match=pattern) as e:
        load_recipe(p)
    assert str(p.resolve()) in str(e.value) or str(p) in str(e.value)
    assert "\n" not in str(e.value)


def test_missing_recipe_file(tmp_path):
    with pytest.raises(RecipeError, match="recipe file not found"):
        load_recipe(tmp_path / "absent.toml")


def test_relative_paths_resolve_against_the_recipe(tmp_path):
    (tmp_path / "mano").mkdir()
    r = load_recipe(write(tmp_path, '[hand]\nsource = "mano"\nmano_dir = "mano"\n'))
    assert Path(r.hand.mano_dir) == (tmp_path / "mano").resolve()


def test_overrides_are_checked_like_files():
    assert load_recipe("smoke", {"image.width": 128}).image.width == 128
    with pytest.raises(RecipeError, match="unknown key 'image.widht'"):
        load_recipe("smoke", {"image.widht": 128})


def test_show_roundtrips(tmp_path):
    r = load_recipe("obman")
    again = load_recipe(write(tmp_path, to_toml(r)))
    assert again.to_dict() == r.to_dict()


def test_every_key_documented_once_and_readme_matches():
    keys = all_keys()
    names = [k.name for k in keys]
    assert len(names) == len(set(names))
    assert all(k.doc.strip() for k in keys)
    readme = (ROOT / "README.md").read_text()
    start, end = "<!-- recipe-keys:start -->", "<!-- recipe-keys:end -->"
    assert start in readme and end in readme, "README lacks the generated recipe reference"
    table = readme.split(start)[1].split(end)[0].strip()
    assert table == keys_markdown().strip(), "README recipe table is stale: paste `obman-gen recipe keys --markdown`"


def test_cli_error_is_one_line_exit_2(tmp_path):
    p = write(tmp_path, "[camera]\nz_mxa = 0.7\n")
    res = subprocess.run([sys.executable, "-m", "obman_gen.cli", "recipe", "show", str(p)],
                         capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and re.search(r"did you mean 'camera.z_max'", lines[0])
