"""End-to-end benchmark: samples per hour of `render` with 1 and 2 workers, and the scaling ratio.

    python bench/e2e.py [--samples 16] [--recipe smoke]

Stage products are built first (and cached), so the figures are rendering throughput: worker start
(Blender), scene draws, three passes, keep rules and writing. Each worker renders with one thread;
the ratio is samples/hour with 2 workers over 1 worker, measured in this same process one after the
other. Prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import tempfile
import time

from obman_gen.recipe import load_recipe
from obman_gen.run.execute import render_dataset
from obman_gen.run.stages import build_stages


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--recipe", default="smoke")
    args = ap.parse_args()
    recipe = load_recipe(args.recipe, {"dataset.train": args.samples, "dataset.val": 0, "dataset.test": 0,
                                       "render.threads": 1})
    products = build_stages(recipe, progress=False)
    rates = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as out:
            t = time.perf_counter()
            summary = render_dataset(recipe, out, ["train"], workers=workers, progress=False, products=products)
            seconds = time.perf_counter() - t
        done = summary.written + sum(summary.rejected.values())
        rates[workers] = done / seconds * 3600
        print(f"workers={workers}: {done} samples ({summary.written} written) in {seconds:.1f} s = "
              f"{rates[workers]:.0f} samples/hour at {recipe.image.width}x{recipe.image.height}, "
              f"{recipe.render.samples} spp")
    print(f"scaling ratio workers 2 / workers 1: {rates[2] / rates[1]:.2f}")


if __name__ == "__main__":
    main()
