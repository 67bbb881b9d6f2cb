"""Lattice noise at fixed points: the sparse spline product and the summed octaves equal scipy's cubic
B-spline evaluation of each octave's lattice, done independently here."""

import numpy as np
import pytest
from scipy import ndimage

from textures.noise import SPREAD, _basis, octaves


def _direct(points, cell, count, seed):
    """The octaves of textures.noise evaluated one by one with scipy on the lattices it draws."""
    shapes, _ = _basis(points, cell, count)
    lo = points.min(axis=0) - 2 * cell
    rng = np.random.default_rng(seed)
    total = np.zeros(len(points))
    for k, shape in enumerate(shapes):
        lattice = (rng.random(shape, np.float32) * np.float32(2) - np.float32(1)).astype(np.float64)
        coords = ((points - lo) / (cell / 2 ** k)).T
        total += 0.5 ** k * ndimage.map_coordinates(lattice, coords, order=3, mode="nearest", prefilter=False)
    return total / (sum(0.5 ** k for k in range(count)) * SPREAD)


@pytest.mark.parametrize("count", [1, 2, 3])
def test_octaves_are_the_sum_of_the_splines(count):
    points = np.random.default_rng(0).uniform([-0.3, 0.0, -0.1], [0.2, 0.9, 0.15], (3000, 3))
    got = octaves(np.random.default_rng(7), points, 0.1, count)
    want = _direct(points, 0.1, count, 7)
    assert got.dtype == np.float32 and got.shape == (len(points),)
    assert np.abs(got - want).max() < 1e-5 * np.abs(want).max()
    assert 0.3 < want.std() < 1.0  # not all zero / a constant


def test_seeded_and_features_about_a_cell_across():
    base = np.random.default_rng(1).uniform(0.0, 1.0, (20000, 3))
    points = np.concatenate([base, base + [0.005, 0.0, 0.0], base + [0.15, 0.0, 0.0]])
    a, b = octaves(np.random.default_rng(3), points, 0.05, 1), octaves(np.random.default_rng(3), points, 0.05, 1)
    assert np.array_equal(a, b) and not np.array_equal(a, octaves(np.random.default_rng(4), points, 0.05, 1))
    # Values at points a tenth of a cell apart are strongly correlated, three cells apart not.
    here, near, far = a.reshape(3, -1)
    assert np.corrcoef(here, near)[0, 1] > 0.9 and abs(np.corrcoef(here, far)[0, 1]) < 0.1
