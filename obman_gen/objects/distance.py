"""Surface sampling and exact point-to-triangle-mesh distances (libigl's AABB tree)."""

from __future__ import annotations

import igl
import numpy as np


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
    """Exact unsigned distance from query points to a triangle mesh: an AABB tree over its faces,
    built once (point-to-triangle distances; nothing depends on surface samples)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        self.vertices = np.ascontiguousarray(vertices, np.float64)
        self.faces = np.ascontiguousarray(faces, np.int64)
        self.tree = igl.AABB()
        self.tree.init(self.vertices, self.faces)

    def closest(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distances and the closest surface points."""
        points = np.ascontiguousarray(points, np.float64).reshape(-1, 3)
        if not len(points):
            return np.zeros(0), np.zeros((0, 3))
        sq, _, cp = self.tree.squared_distance(self.vertices, self.faces, points)
        return np.sqrt(np.maximum(sq, 0.0)), cp

    def exact(self, points: np.ndarray) -> np.ndarray:
        """Distances."""
        return self.closest(points)[0]
