"""The stage products a render needs, built when missing and cached on disk keyed by their inputs.

Objects live in ``<cache>/objects/<key>/`` and grasps in ``<cache>/grasps/<key>/``, where a key is
a hash of exactly the recipe keys and the source files the stage depends on; so a variant that shares its
objects with an earlier run reuses them, changing a grasp key rebuilds only the grasps, and a change
to the grasp search's code never serves grasps made by the old code.
``<cache>`` is ``$OBMAN_GEN_CACHE`` or ``~/.cache/obman-gen``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.metadata
import multiprocessing
import json
import os
from dataclasses import dataclass
from pathlib import Path

from obman_gen import __version__
from obman_gen.models.rig_cache import cache_root
from obman_gen.recipe import Recipe


@dataclass(frozen=True)
class Products:
    """Where a recipe's stage products are (picklable: handed to every worker)."""
    catalog_path: str
    grasps_dir: str
    versions: dict
    hand_info: dict


_ROOT = Path(__file__).resolve().parents[2]
# The code each stage's products depend on: a change to any of these files gives a new cache folder.
OBJECTS_CODE = ("obman_gen/objects",)
GRASPS_CODE = OBJECTS_CODE + ("grasping", "obman_gen/grasps.py", "obman_gen/reference_grasps.py",
                              "obman_gen/models/hand.py", "obman_gen/models/kinematics.py")


def code_digest(paths: tuple[str, ...]) -> str:
    """SHA-256 over the Python sources under ``paths`` (relative to the project), in sorted order."""
    h = hashlib.sha256()
    for rel in paths:
        target = _ROOT / rel
        for f in sorted(target.rglob("*.py")) if target.is_dir() else [target]:
            h.update(str(f.relative_to(_ROOT)).encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def _key(*parts) -> str:
    text = json.dumps([__version__, *parts], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _objects_inputs(recipe: Recipe) -> dict:
    """The object keys that change the catalog (``show`` only changes what is rendered, ``workers`` speed)."""
    return {k: v for k, v in dataclasses.asdict(recipe.objects).items() if k not in ("show", "workers")}


def objects_dir(recipe: Recipe) -> Path:
    return cache_root() / "objects" / _key(_objects_inputs(recipe), recipe.dataset.seed, code_digest(OBJECTS_CODE))


def grasps_dir(recipe: Recipe) -> Path:
    ref = recipe.grasp.reference_path
    ref_digest = hashlib.sha256(Path(ref).read_bytes()).hexdigest() if ref else ""
    grasp_inputs = {k: v for k, v in dataclasses.asdict(recipe.grasp).items() if k != "workers"}
    return cache_root() / "grasps" / _key(_objects_inputs(recipe), recipe.dataset.seed, grasp_inputs,
                                          dataclasses.asdict(recipe.hand), ref_digest, code_digest(GRASPS_CODE))


def versions() -> dict:
    out = {"obman-gen": __version__}
    for pkg in ("bpy", "numpy", "scipy", "trimesh", "manifold3d", "python-fcl", "anny"):
        try:
            out[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            out[pkg] = None
    return out


def build_objects(recipe: Recipe, out: Path | None = None, progress: bool = True) -> tuple[Path, list[dict]]:
    """The processed object catalog (built where missing); returns its folder and its entries."""
    from obman_gen.objects.catalog import build_catalog

    folder = Path(out) if out is not None else objects_dir(recipe)
    workers = recipe.objects.workers or os.cpu_count() or 1
    entries = build_catalog(recipe.objects, recipe.dataset.seed, folder, progress=progress, workers=workers)
    return folder, [e if isinstance(e, dict) else dataclasses.asdict(e) for e in entries]


def build_grasp_files(recipe: Recipe, catalog_dir: Path, entries: list[dict], out: Path | None = None,
                      progress: bool = True) -> tuple[Path, dict]:
    """Grasp files for every usable object (searched where missing); returns the folder and summary."""
    from obman_gen.grasps import build_grasps
    from obman_gen.models.hand import load_hand

    folder = Path(out) if out is not None else grasps_dir(recipe)
    hand = load_hand(recipe.hand.source, recipe.hand.side, recipe.hand.mano_dir or None)
    if recipe.grasp.source == "reference":
        from obman_gen.reference_grasps import build_reference_grasps

        return folder, build_reference_grasps(entries, hand, recipe.grasp, recipe.dataset.seed, folder,
                                              catalog_dir=catalog_dir, progress=progress)
    workers = recipe.grasp.workers or os.cpu_count() or 1
    summary = build_grasps(entries, hand, recipe.grasp, recipe.dataset.seed, folder, progress=progress, workers=workers,
                           catalog_dir=catalog_dir)
    return folder, summary


def refuse_spawn_reimport() -> None:
    """Stop a spawned worker that is re-importing the caller's script and reached a run: a script without
    ``if __name__ == "__main__":`` would start the whole run again in every worker (and Python's process
    pool then waits for them forever)."""
    # CPython's spawn sets the (private) _inheriting flag while a child imports the parent's main module.
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise SystemExit('obman-gen: call render_dataset / build_stages under `if __name__ == "__main__":` in your '
                         "script; worker processes re-import it")


def build_stages(recipe: Recipe, progress: bool = True) -> Products:
    """Everything a render of ``recipe`` needs before Blender: rigs, objects, grasps."""
    from obman_gen.models.hand import load_hand

    refuse_spawn_reimport()

    hand = load_hand(recipe.hand.source, recipe.hand.side, recipe.hand.mano_dir or None)
    catalog_dir, entries = build_objects(recipe, progress=progress)
    grasps, _ = build_grasp_files(recipe, catalog_dir, entries, progress=progress)
    hand_info = {"model": hand.name, "side": hand.side, "num_verts": int(hand.num_verts),
                 "faces": hand.faces.tolist(), "tip_vertex_ids": hand.tip_vertex_ids.tolist()}
    return Products(catalog_path=str(catalog_dir / "catalog.jsonl"), grasps_dir=str(grasps),
                    versions=versions(), hand_info=hand_info)
