"""What a raw triangle mesh encloses: generalized winding numbers over its repaired closed parts.

The raw files are soups (parts that do not share vertices, duplicate faces, 8% flipped faces, small
holes, open sheets). `EnclosingSurface(vertices, faces)` repairs what the winding number needs, in
the same frame and units, deterministically:

  - vertices at equal positions are welded and faces using the same three vertices are kept once;
  - every orientable patch (faces connected through edges shared by exactly two faces) is oriented
    consistently, each patch keeping the orientation most of its area already had (so a hollow
    body's inner wall still faces its cavity, and a model flipped as a whole stays flipped: the
    absolute value of the winding number is used);
  - a part (faces connected through any shared edge) is *closed* when each loop of its boundary
    edges spans at most `max_hole_ratio` of the part's bounding-box diagonal: a scan with a missing
    patch or a bottle with an open mouth is closed, a bowl or a cup with a zero-thickness wall and
    a label band are open. `holes` are the boundary loops of the closed parts, and `caps` patches
    each with a fan of triangles from the loop's centre (the watertight solid's cap over a hole is
    measured against it).

The raw mesh *encloses* a point when |winding number| of its closed parts there exceeds 0.5:
the filled interior of closed parts whatever their holes, only the wall material of a double-walled
(hollow) body, and nothing for open sheets (a bowl's cavity is not enclosed, though the generalized
winding number of the bare sheet exceeds 0.5 near its bottom). `winding(points, closed_only=False)`
counts every face instead: it is used where the sheets of a part do enclose a region (an enclosed
cavity of the grid, see watertight.py). `enclosed_samples()` are the ones of `volume_samples` points
spread evenly (R2 sequence) over the closed parts' bounding box that the mesh encloses: the raw
volume and the catalog's shell check come from them.
"""

from __future__ import annotations

from dataclasses import dataclass

import igl
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from obman_gen.objects.distance import face_areas


@dataclass(frozen=True)
class Hole:
    """A boundary loop of a closed part: the centre of its vertices and their largest distance to it."""
    centre: np.ndarray
    radius: float


def unique_rows(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows of a (N, k) array in lexicographic order without repeats: (index of the first of each in
    a, index of each row's unique row, counts). Like np.unique(axis=0), several times faster (rows
    of small non-negative integers are packed into one int64 key and sorted once)."""
    a = np.asarray(a)
    bits = int(a.max()).bit_length() if a.dtype.kind in "iu" and len(a) and a.min() >= 0 else 64
    if bits * a.shape[1] <= 63:
        key = np.zeros(len(a), dtype=np.int64)
        for col in a.T.astype(np.int64):
            key = (key << bits) | col
        order = np.argsort(key, kind="stable")
        s = key[order]
        new = np.ones(len(a), dtype=bool)
        new[1:] = s[1:] != s[:-1]
    else:
        order = np.lexsort(a.T[::-1])
        s = a[order]
        new = np.ones(len(a), dtype=bool)
        new[1:] = (s[1:] != s[:-1]).any(axis=1)
    group = np.cumsum(new) - 1
    inverse = np.empty(len(a), dtype=np.int64)
    inverse[order] = group
    return order[new], inverse, np.bincount(group)


def weld(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices at equal positions merged (-0.0 = 0.0); faces with a repeated vertex or the same
    three vertices as an earlier face dropped. Returns (vertices, faces)."""
    vertices = np.asarray(vertices, np.float64) + 0.0
    first, inverse, _ = unique_rows(vertices)
    f = inverse[faces]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])]
    kept = unique_rows(np.sort(f, axis=1))[0]
    return vertices[first], f[np.sort(kept)]


def _same_orientation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether each row of b is a cyclic rotation of the same row of a (same vertex set assumed)."""
    return (a == b).all(1) | (a == np.roll(b, 1, axis=1)).all(1) | (a == np.roll(b, 2, axis=1)).all(1)


def orient_patches(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Faces re-oriented consistently per orientable patch, each patch by its area majority."""
    if not len(faces):
        return faces
    oriented, patch = igl.bfs_orient(np.ascontiguousarray(faces, dtype=np.int64))
    area = face_areas(vertices, faces)
    kept = np.where(_same_orientation(faces, oriented), area, -area)
    flip = np.bincount(patch, weights=kept) < 0
    out = np.asarray(oriented).copy()
    out[flip[patch]] = out[flip[patch]][:, ::-1]
    return out


def _parts_and_boundary(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Part id of each face (faces joined by any shared edge), the boundary edges (used by one
    face) and the part of each boundary edge."""
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    first, edge_of, counts = unique_rows(edges)
    unique = edges[first]
    n_f = len(faces)
    face_of = np.tile(np.arange(n_f), 3)
    graph = coo_matrix((np.ones(len(face_of)), (face_of, n_f + edge_of)), shape=(n_f + len(unique),) * 2)
    labels = connected_components(graph, directed=False)[1]
    part = np.unique(labels[:n_f], return_inverse=True)[1].reshape(-1)
    once = np.flatnonzero(counts[edge_of] == 1)              # corners of boundary edges
    once = once[np.argsort(edge_of[once], kind="stable")]    # in the order of unique[counts == 1]
    return part, unique[counts == 1], part[face_of[once]]


def _group_diagonal(points: np.ndarray, group: np.ndarray, n: int) -> np.ndarray:
    """Bounding-box diagonal of the points of each group 0..n-1 (0 for an empty group)."""
    order = np.argsort(group, kind="stable")
    g, p = group[order], points[order]
    start = np.flatnonzero(np.r_[True, g[1:] != g[:-1]]) if len(g) else np.zeros(0, int)
    out = np.zeros(n)
    if len(start):
        out[g[start]] = np.linalg.norm(np.maximum.reduceat(p, start) - np.minimum.reduceat(p, start), axis=1)
    return out


def _loops(boundary: np.ndarray, n_vertices: int) -> np.ndarray:
    """Loop id of each boundary edge (edges joined through shared vertices)."""
    graph = coo_matrix((np.ones(len(boundary)), (boundary[:, 0], boundary[:, 1])), shape=(n_vertices,) * 2)
    labels = connected_components(graph, directed=False)[1][boundary[:, 0]]
    return np.unique(labels, return_inverse=True)[1].reshape(-1)


class EnclosingSurface:
    """The repaired surface of a raw mesh and its winding number (see the module doc)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, max_hole_ratio: float = 0.2,
                 volume_samples: int = 4000):
        v, f = weld(vertices, faces)
        f = orient_patches(v, f)
        part, boundary, boundary_part = _parts_and_boundary(f)
        n_parts = int(part.max()) + 1 if len(part) else 0
        part_diag = _group_diagonal(v[f].reshape(-1, 3), np.repeat(part, 3), n_parts)
        closed = np.ones(n_parts, dtype=bool)
        holes = []
        caps = np.zeros((0, 3, 3))
        if len(boundary):
            loop = _loops(boundary, len(v))
            n_loops = int(loop.max()) + 1
            ends = v[boundary].reshape(-1, 3)                   # both ends of each boundary edge
            ends_loop = np.repeat(loop, 2)
            loop_part = np.zeros(n_loops, dtype=np.int64)
            loop_part[loop] = boundary_part
            too_wide = _group_diagonal(ends, ends_loop, n_loops) > max_hole_ratio * part_diag[loop_part]
            closed[loop_part[too_wide]] = False
            centre = np.stack([np.bincount(ends_loop, weights=ends[:, k], minlength=n_loops) for k in range(3)], 1)
            centre /= np.bincount(ends_loop, minlength=n_loops)[:, None]
            radius = np.zeros(n_loops)
            np.maximum.at(radius, ends_loop, np.linalg.norm(ends - centre[ends_loop], axis=1))
            holes = [Hole(centre[i], float(radius[i])) for i in range(n_loops) if closed[loop_part[i]]]
            capped = closed[loop_part[loop]]                      # boundary edges of closed parts' holes
            caps = np.stack([v[boundary[capped, 0]], v[boundary[capped, 1]], centre[loop[capped]]], axis=1)
        self.vertices = v
        self.faces = f
        self.closed_faces = f[closed[part]]
        self.holes = holes
        self.caps = caps               # (n, 3, 3) triangles: each closed part's holes patched by a fan
        self.n_parts, self.n_closed = n_parts, int(closed.sum())
        used = np.unique(self.closed_faces)
        self.closed_bounds = np.array([v[used].min(axis=0), v[used].max(axis=0)]) if len(used) else None
        # Points spread evenly over the closed parts' bounding box (the R2 low-discrepancy sequence:
        # deterministic, no random numbers), to measure what the mesh encloses; their winding numbers
        # ride along with the first query of the closed parts (one tree build fewer).
        self.volume_points = np.zeros((0, 3))
        if self.closed_bounds is not None:
            g = 1.2207440846057596                       # the real root of x^4 = x + 1
            alpha = 1.0 / g ** np.arange(1, 4)
            unit = (0.5 + np.arange(1, volume_samples + 1)[:, None] * alpha) % 1.0
            self.volume_points = self.closed_bounds[0] + unit * (self.closed_bounds[1] - self.closed_bounds[0])
        self._volume_winding: np.ndarray | None = None

    def winding(self, points: np.ndarray, closed_only: bool = True) -> np.ndarray:
        """|generalized winding number| at points (N, 3) of the closed parts (or of every face)."""
        faces = self.closed_faces if closed_only else self.faces
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if not len(faces):
            return np.zeros(len(points))
        ride = closed_only and self._volume_winding is None
        query = np.concatenate([points, self.volume_points]) if ride else points
        if not len(query):
            return np.zeros(0)
        w = np.abs(igl.fast_winding_number(self.vertices, np.ascontiguousarray(faces), query))
        if ride:
            self._volume_winding = w[len(points):]
        return w[:len(points)]

    def encloses(self, points: np.ndarray) -> np.ndarray:
        """Whether the raw mesh encloses each point (|winding number| of its closed parts > 0.5)."""
        return self.winding(points) > 0.5

    def enclosed_samples(self) -> np.ndarray:
        """The volume points (see __init__) that the raw mesh encloses."""
        if not len(self.closed_faces):
            return np.zeros((0, 3))
        if self._volume_winding is None:
            self.winding(np.zeros((0, 3)))
        return self.volume_points[self._volume_winding > 0.5]
