"""The grasp stage gives the same files whether objects are searched in one process or several."""

import json
import sys
from pathlib import Path

from obman_gen.grasps import build_grasps
from obman_gen.models.hand import load_hand
from obman_gen.recipe import load_recipe

sys.path.insert(0, str(Path(__file__).parent))
from scene_fixtures import make_products  # noqa: E402


def test_workers_do_not_change_the_grasps(tmp_path):
    hand = load_hand("anny", "right")
    products = make_products(tmp_path / "p", hand)
    entries = [json.loads(line) for line in Path(products.catalog_path).read_text().splitlines()][:2]
    cfg = load_recipe("smoke", {"grasp.candidates": 4, "grasp.anneal_steps": 2}).grasp
    one = build_grasps(entries, hand, cfg, 5, tmp_path / "one", progress=False, workers=1)
    two = build_grasps(entries, hand, cfg, 5, tmp_path / "two", progress=False, workers=2)
    assert not one["errors"] and not two["errors"]
    for e in entries:
        name = f"{e['class_id']}_{e['id']}.json"
        assert (tmp_path / "one" / name).read_text() == (tmp_path / "two" / name).read_text()
