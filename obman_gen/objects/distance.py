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


class SurfaceDistance:
    """Unsigned distance from query points to a triangle mesh.

    Surface samples in a k-d tree give an upper bound quickly; `exact` refines it to the true
    point-to-triangle distance over the faces of the k nearest samples (exact whenever the nearest
    face holds one of those samples, which dense sampling makes the rule).
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, samples: np.ndarray,
                 sample_faces: np.ndarray):
        self.triangles = vertices[faces]
        self.samples = samples
        self.sample_faces = sample_faces
        self.tree = cKDTree(samples)

    def approximate(self, points: np.ndarray, upper: float = np.inf) -> np.ndarray:
        """Distance to the nearest surface sample (>= the true distance); inf beyond `upper`."""
        d, _ = self.tree.query(points, k=1, distance_upper_bound=upper)
        return d

    def exact(self, points: np.ndarray, k: int = 4, chunk: int = 200_000) -> np.ndarray:
        out = np.empty(len(points))
        for start in range(0, len(points), chunk):
            p = points[start:start + chunk]
            _, idx = self.tree.query(p, k=k)
            idx = np.atleast_2d(idx.T).T if k == 1 else idx
            faces = self.sample_faces[idx]                          # (n, k)
            tri = self.triangles[faces.ravel()]
            q = np.repeat(p, faces.shape[1], axis=0)
            cp = closest_point(tri, q)
            d = np.linalg.norm(cp - q, axis=1).reshape(faces.shape)
            out[start:start + chunk] = d.min(axis=1)
        return out
