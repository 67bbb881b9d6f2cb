"""Surface sampling and point-to-triangle-mesh distances (exact, accelerated by surface samples)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree
from trimesh.triangles import closest_point


def face_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = vertices[faces]
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def sample_surface(vertices: np.ndarray, faces: np.ndarray, count: int,
                   rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """count points uniformly distributed over the surface area, and the face each lies on."""
    areas = face_areas(vertices, faces)
    cdf = np.cumsum(areas)
    face_index = np.minimum(np.searchsorted(cdf, rng.random(count) * cdf[-1]), len(faces) - 1)
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    tri = vertices[faces[face_index]]
    points = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
    return points, face_index


def face_neighbours(faces: np.ndarray) -> np.ndarray:
    """(F, 3) index of a face sharing each edge of each face (-1 on open edges)."""
    a = faces.ravel()
    b = np.roll(faces, -1, axis=1).ravel()                 # edge k of face f: (f[k], f[k+1])
    key = np.minimum(a, b) * (int(faces.max()) + 1) + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    same = key[order][1:] == key[order][:-1]
    face_of = order // 3
    out = np.full(len(key), -1)
    out[order[:-1][same]] = face_of[1:][same]
    out[order[1:][same]] = face_of[:-1][same]
    return out.reshape(-1, 3)


class SurfaceDistance:
    """Unsigned distance from query points to a triangle mesh.

    Surface samples (plus every face centroid, so that small faces are represented) in a k-d tree
    give the distance to the nearest sample, an upper bound; `exact` refines it to the true
    point-to-triangle distance over the faces of the K nearest samples and the faces sharing an
    edge with the nearest one. That is exact whenever the nearest face is among them: the rule
    with dense sampling, including where the nearest face happens to hold no sample nearby
    (slivers, tiny faces at hole rims).
    """

    K = 3

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, samples: np.ndarray,
                 sample_faces: np.ndarray):
        self.triangles = vertices[faces]
        self.samples = np.concatenate([samples, self.triangles.mean(axis=1)])
        self.sample_faces = np.concatenate([sample_faces, np.arange(len(faces))])
        self.tree = cKDTree(self.samples)
        self.neighbours = face_neighbours(faces)

    def nearest(self, points: np.ndarray, upper: float = np.inf) -> tuple[np.ndarray, np.ndarray]:
        """Distance to the nearest sample (inf beyond `upper`) and the K nearest sample indices."""
        d, idx = self.tree.query(points, k=self.K, distance_upper_bound=upper)
        return d[:, 0], idx

    def exact(self, points: np.ndarray, neighbours: np.ndarray | None = None,
              chunk: int = 200_000) -> np.ndarray:
        """Exact distances; `neighbours` are K nearest sample indices from `nearest` (else queried)."""
        return self.closest(points, neighbours, chunk)[0]

    def closest(self, points: np.ndarray, neighbours: np.ndarray | None = None,
                chunk: int = 200_000) -> tuple[np.ndarray, np.ndarray]:
        """Exact distances and the closest surface points."""
        out = np.empty(len(points))
        nearest = np.empty((len(points), 3))
        n_samples = len(self.samples)
        for start in range(0, len(points), chunk):
            p = points[start:start + chunk]
            idx = self.tree.query(p, k=self.K)[1] if neighbours is None else neighbours[start:start + chunk]
            valid = idx < n_samples                                # beyond the query's upper bound
            faces = np.where(valid, self.sample_faces[np.minimum(idx, n_samples - 1)], -1)
            faces = np.concatenate([faces, self.neighbours[faces[:, 0]]], axis=1)
            faces.sort(axis=1)
            keep = faces >= 0
            keep[:, 1:] &= faces[:, 1:] != faces[:, :-1]           # each candidate face once
            rows, cols = np.nonzero(keep)
            q = p[rows]
            cp = closest_point(self.triangles[faces[rows, cols]], q)
            d = np.full(faces.shape, np.inf)
            d[rows, cols] = np.linalg.norm(cp - q, axis=1)
            best = d.argmin(axis=1)
            out[start:start + chunk] = d[np.arange(len(p)), best]
            pick = np.zeros(faces.shape + (3,))
            pick[rows, cols] = cp
            nearest[start:start + chunk] = pick[np.arange(len(p)), best]
        return out, nearest
