"""Smooth 3-D value noise at a fixed point set (numpy, scipy): a random lattice smoothed by a cubic B-spline.

The spline weights of a point set on a lattice of a given spacing depend on the points alone, so they
are built once per (point set, spacing, origin) as a sparse matrix (64 taps per point) and every draw
is one product of it with a fresh random lattice: the values of ``scipy.ndimage.map_coordinates(lattice,
..., order=3, prefilter=False, mode="nearest")``, in float32, without recomputing the weights per draw.
Octaves (lattices of spacing cell, cell / 2, ...) are summed on the finest lattice: a cubic B-spline on
a lattice is exactly the B-spline of its subdivided lattice at half the spacing, so a sum of octaves
costs one product, not one per octave.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

SPREAD = 0.24  # noise = spline / SPREAD: std ~0.78, the spread the prefiltered interpolation divided by 0.6 had
_MAX_BASES = 48
_BASES: dict = {}


def _spline_weights(t: np.ndarray) -> np.ndarray:
    """(..., 4) cubic B-spline weights of the lattice nodes floor(x) - 1 .. floor(x) + 2, t = x - floor(x)."""
    t2, t3 = t * t, t * t * t
    return np.stack([(1 - t) ** 3, 3 * t3 - 6 * t2 + 4, -3 * t3 + 3 * t2 + 3 * t + 1, t3], axis=-1) / 6.0


def _build(points: np.ndarray, cell: float, lo: np.ndarray, shape: tuple) -> sparse.csr_matrix:
    x = (points - lo) / cell
    base = np.floor(x)
    w = _spline_weights(x - base)  # (V, 3, 4)
    idx = np.clip(base.astype(np.int64)[:, :, None] - 1 + np.arange(4), 0, np.array(shape)[None, :, None] - 1)
    flat = (idx[:, 0, :, None, None] * shape[1] + idx[:, 1, None, :, None]) * shape[2] + idx[:, 2, None, None, :]
    weights = w[:, 0, :, None, None] * w[:, 1, None, :, None] * w[:, 2, None, None, :]
    n = len(points)
    matrix = sparse.csr_matrix((weights.astype(np.float32).ravel(), flat.astype(np.int32).ravel(),
                                np.arange(0, 64 * n + 1, 64)), shape=(n, int(np.prod(shape))))
    return matrix


def _basis(points: np.ndarray, cell: float, count: int) -> tuple[list, sparse.csr_matrix]:
    """(lattice shape of each octave, spline matrix of the finest) for ``count`` octaves from ``cell``,
    once per (points object, cell, count). The lattices share their origin, two coarsest cells below the
    points, so the outermost nodes, which subdivision leaves inexact, never reach a point."""
    key = (id(points), cell, count)
    if key not in _BASES or _BASES[key][0] is not points:
        lo = points.min(axis=0) - 2 * cell
        shapes = [tuple(int(s) for s in np.ceil((points.max(axis=0) - lo) / cell).astype(int) + 3)]
        for _ in range(count - 1):
            shapes.append(tuple(2 * s - 1 for s in shapes[-1]))
        _BASES[key] = (points, shapes, _build(points, cell / 2 ** (count - 1), lo, shapes[-1]))
        while len(_BASES) > _MAX_BASES:
            _BASES.pop(next(iter(_BASES)))
    return _BASES[key][1:]


def _subdivide(lattice: np.ndarray) -> np.ndarray:
    """The control lattice at half the spacing (n -> 2n - 1 nodes per axis) of the same cubic B-spline:
    even nodes (c[i-1] + 6 c[i] + c[i+1]) / 8, odd nodes (c[i] + c[i+1]) / 2 (end nodes keep c)."""
    for axis in range(lattice.ndim):
        c = np.moveaxis(lattice, axis, 0)
        out = np.empty((2 * len(c) - 1,) + c.shape[1:], lattice.dtype)
        out[0], out[-1] = c[0], c[-1]
        out[2:-1:2] = c[1:-1] * np.float32(0.75) + (c[:-2] + c[2:]) * np.float32(0.125)
        out[1::2] = (c[:-1] + c[1:]) * np.float32(0.5)
        lattice = np.moveaxis(out, 0, axis)
    return lattice


def _uniform(rng: np.random.Generator, shape: tuple) -> np.ndarray:
    return rng.random(shape, np.float32) * np.float32(2.0) - np.float32(1.0)


def octaves(rng: np.random.Generator, points: np.ndarray, cell: float, count: int = 3) -> np.ndarray:
    """(N,) float32 smooth noise at (N, 3) points (metres): ``count`` octaves of random lattices of
    spacing cell, cell / 2, ... (weights 1, 1/2, ...; uniform in [-1, 1)) smoothed by a cubic
    B-spline, / 1.75 / SPREAD (std ~0.5 for 3 octaves). Drawn at a mesh's rest vertices and
    interpolated per texel, it is seamless across UV islands."""
    shapes, matrix = _basis(points, cell, count)
    lattice = _uniform(rng, shapes[0])
    for k, shape in enumerate(shapes[1:], 1):
        lattice = _subdivide(lattice) + np.float32(0.5 ** k) * _uniform(rng, shape)
    norm = np.float32(sum(0.5 ** k for k in range(count)) * SPREAD)
    return matrix @ lattice.ravel() / norm


def value_noise(rng: np.random.Generator, points: np.ndarray, cell: float) -> np.ndarray:
    """One octave: (N,) float32 smooth noise (std ~0.78) with features about ``cell`` metres across."""
    return octaves(rng, points, cell, 1)
