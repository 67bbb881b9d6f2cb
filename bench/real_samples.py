"""Real pipeline samples for the benchmarks: the obman recipe's SceneSampler (Anny body and hand,
procedural objects with searched grasps, the built-in backgrounds), with a small stage budget.

The stage keys are the tests' (one object per category, 24 grasp candidates, 20 annealing steps), so
the products are built once (a few minutes) and shared with tests/test_recipes_render.py's cache.
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for path in (ROOT, ROOT / "tests"):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))

STAGE_KEYS = {"objects.per_class": 1, "grasp.candidates": 24, "grasp.anneal_steps": 20,
              # the built-in backgrounds instead of the recipe's rendered rooms (a pool of 1000 costs about
              # 85 min to build); a sample's background is one cached image either way
              "background.source": "builtin"}


def obman_recipe(mode: str = "sh", width: int = 256, **overrides):
    """The obman recipe at `width` x `width` in lighting `mode`, with the benchmarks' stage budget."""
    from obman_gen.recipe import load_recipe

    return load_recipe("obman", {**STAGE_KEYS, "image.width": width, "image.height": width,
                                 "lighting.mode": mode, **overrides})


def sampler_for(recipe):
    """A SceneSampler of `recipe` over its stage products (built if missing)."""
    from obman_gen.run.stages import build_stages
    from obman_gen.scene.sample import SceneSampler

    return SceneSampler(recipe, build_stages(recipe, progress=False))


def real_scenes(sampler, n: int, split: str = "train", start: int = 0):
    """The first `n` samples from index `start` that pass the pre-render check:
    [(index, spec, posed, RenderScene)]."""
    out, index = [], start
    while len(out) < n:
        spec, _ = sampler.draw(split, index)
        if spec is not None:
            posed = sampler.pose(spec)
            out.append((index, spec, posed, sampler.render_scene(spec, posed)))
        index += 1
    return out
