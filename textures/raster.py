"""Rasterisation of a mesh's UV triangles into a texture grid (numpy, pillow).

A :class:`UVRaster` knows, for every texel of a ``size`` x ``size`` atlas, which face covers its
centre and where (barycentric coordinates), so any per-vertex or per-face-corner quantity of the
mesh can be interpolated per texel: a texture is then painted from smooth fields on the surface
(a garment edge is a level set of an interpolated field, anti-aliased over one texel, instead of a
union of whole faces). Per-vertex values reach the texels through one sparse matrix per (raster,
faces), built once (:meth:`UVRaster.vertex_weights`). Texels outside every UV island are filled from
the nearest covered texel (edge padding), so bilinear lookups at island borders never bleed the
empty atlas.

Texel (row, col) covers UV ((col + 0.5) / size, 1 - (row + 0.5) / size): image rows run downwards,
V upwards.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from PIL import Image, ImageDraw
from scipy import ndimage, sparse


@dataclass(frozen=True, eq=False)
class UVRaster:
    size: int
    rows: np.ndarray  # (N,) covered texels' rows
    cols: np.ndarray  # (N,) and columns
    face: np.ndarray  # (N,) the face covering each
    bary: np.ndarray  # (N, 3) its barycentric coordinates, sum 1 (may stray a texel's width outside [0, 1] at edges)
    fill: np.ndarray  # (size * size,) per texel of the image, the covered texel it shows (edge padding)
    uv: np.ndarray  # (F, 3, 2) the face-corner UVs

    def vertex_weights(self, faces: np.ndarray, n_verts: int) -> sparse.csr_matrix:
        """(N, n_verts) float32 matrix taking per-vertex values (V, ...) to the covered texels
        (barycentric interpolation over ``faces``, the (F, 3) vertex ids of the rasterised faces)."""
        n = len(self.face)
        return sparse.csr_matrix((self.bary.astype(np.float32).ravel(), np.asarray(faces)[self.face].ravel(),
                                  np.arange(0, 3 * n + 1, 3)), shape=(n, n_verts))

    def image(self, values: np.ndarray) -> np.ndarray:
        """(N, ...) texel values -> (size, size, ...) image, edge-padded outside the islands."""
        values = np.asarray(values)
        return np.take(values, self.fill, axis=0).reshape((self.size, self.size) + values.shape[1:])


def uv_raster(uv: np.ndarray, size: int) -> UVRaster:
    """The raster of face-corner UVs (F, 3, 2) at ``size`` x ``size`` texels, cached by content."""
    uv = np.ascontiguousarray(uv, dtype=np.float64)
    key = hashlib.blake2b(uv.tobytes(), digest_size=16).hexdigest() + f"{uv.shape}{size}"
    return _cached_raster(key, uv.tobytes(), uv.shape, size)


@lru_cache(maxsize=4)
def _cached_raster(key: str, data: bytes, shape: tuple, size: int) -> UVRaster:
    uv = np.frombuffer(data, np.float64).reshape(shape)
    # Face ids drawn by PIL (1-based; 0 is empty), largest faces first so slivers are kept.
    pix = np.stack([uv[..., 0] * size, (1.0 - uv[..., 1]) * size], axis=-1)
    area = np.abs(np.cross(pix[:, 1] - pix[:, 0], pix[:, 2] - pix[:, 0]))
    canvas = Image.new("I", (size, size), 0)
    draw = ImageDraw.Draw(canvas)
    for f in np.argsort(-area, kind="stable"):
        draw.polygon([tuple(p) for p in pix[f].tolist()], fill=int(f) + 1, outline=int(f) + 1)
    ids = np.asarray(canvas, dtype=np.int64)
    rows, cols = np.nonzero(ids)
    face = ids[rows, cols] - 1
    centre = np.stack([cols + 0.5, rows + 0.5], axis=1)
    a, b, c = pix[face, 0], pix[face, 1], pix[face, 2]
    v0, v1, v2 = b - a, c - a, centre - a
    den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
    den = np.where(np.abs(den) > 1e-12, den, 1e-12)
    w1 = (v2[:, 0] * v1[:, 1] - v1[:, 0] * v2[:, 1]) / den
    w2 = (v0[:, 0] * v2[:, 1] - v2[:, 0] * v0[:, 1]) / den
    bary = np.stack([1.0 - w1 - w2, w1, w2], axis=1)
    # Degenerate faces (slivers PIL drew a texel of) would extrapolate wildly: their texel takes the
    # nearest point of the triangle instead (weights clipped to [0, 1], summing to 1).
    wild = (np.abs(bary - 0.5) > 1.0).any(axis=1)
    clipped = np.clip(bary[wild], 0.0, 1.0)
    bary[wild] = clipped / clipped.sum(axis=1, keepdims=True)
    _, (fill_rows, fill_cols) = ndimage.distance_transform_edt(ids == 0, return_indices=True)
    texel = np.zeros((size, size), np.intp)
    texel[rows, cols] = np.arange(len(rows))
    return UVRaster(size=size, rows=rows, cols=cols, face=face, bary=bary, fill=texel[fill_rows, fill_cols].ravel(),
                    uv=uv)
