"""ShapeNetCore.v2 synset ids of the ObMan categories, and the built-in primitives."""

from obman_gen.errors import ObmanError

CATEGORY_SYNSETS = {
    "bottle": "02876657",
    "bowl": "02880940",
    "can": "02946921",
    "jar": "03593526",
    "knife": "03624134",
    "cellphone": "02992529",
    "camera": "02942699",
    "remote": "04074963",
    "mug": "03797390",
}
# Primitives are not ShapeNet classes: their folder (and class_id) is their name.
PRIMITIVES = ("sphere", "cube")
SYNSET_CATEGORIES = {synset: name for name, synset in CATEGORY_SYNSETS.items()}


def class_folder(category: str) -> str:
    """Folder name under a ShapeNet-layout root: the synset id, or the primitive's own name."""
    if category in CATEGORY_SYNSETS:
        return CATEGORY_SYNSETS[category]
    if category in PRIMITIVES:
        return category
    raise ObmanError(f"unknown object category {category!r}; known: "
                     f"{', '.join(list(CATEGORY_SYNSETS) + list(PRIMITIVES))}")
