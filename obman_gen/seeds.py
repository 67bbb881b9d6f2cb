"""Where every random number of the project comes from.

A sample is a function of the recipe and its seed: all draws for sample ``index`` of ``split`` come
from the one Generator that :func:`sample_rng` builds from (recipe seed, split, index), and nothing
else. Stages that are not per sample (procedural objects, grasp search) take a Generator from
:func:`stage_rng`, keyed by the recipe seed, the stage name and the item (an object id, say), so
that any item can be rebuilt alone, anywhere, in any order.

Keys are hashed with SHA-256 into the entropy of a :class:`numpy.random.SeedSequence`: stable across
processes, platforms and Python versions (unlike ``hash()``).
"""

from __future__ import annotations

import hashlib

import numpy as np

from obman_gen.format import SPLITS


def _key_words(*keys: object) -> list[int]:
    digest = hashlib.sha256("\x1f".join(str(k) for k in keys).encode()).digest()
    return [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 32, 4)]


def person_seed(recipe_seed: int, split: str, person: int) -> int:
    """The 63-bit seed of person ``person`` of ``split``'s pool of built-in textures (textures.persons):
    the draws of its skin and garments and its texture's noise. Other splits' persons are other draws."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    words = _key_words("person", int(recipe_seed), split, int(person))
    return (words[0] | (words[1] << 32)) & ((1 << 63) - 1)


def sample_seed(recipe_seed: int, split: str, index: int) -> int:
    """The 63-bit seed of sample ``index`` of ``split``, recorded in its meta as ``seed``."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    if index < 0:
        raise ValueError(f"sample index must be >= 0, got {index}")
    words = _key_words("sample", int(recipe_seed), split, int(index))
    return (words[0] | (words[1] << 32)) & ((1 << 63) - 1)


def sample_rng(recipe_seed: int, split: str, index: int) -> np.random.Generator:
    """The only source of random numbers for sample ``index`` of ``split``."""
    return rng_from_seed(sample_seed(recipe_seed, split, index))


def rng_from_seed(seed: int) -> np.random.Generator:
    """Rebuild a sample's Generator from the ``seed`` stored in its meta."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(int(seed))))


def stage_rng(recipe_seed: int, stage: str, *item: object) -> np.random.Generator:
    """A Generator for one item of a non-sample stage, e.g. ``stage_rng(seed, "grasp", obj_id)``."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(_key_words(stage, int(recipe_seed), *item))))
