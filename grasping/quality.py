"""GraspIt's L1 grasp wrench space: epsilon and volume quality, and ObMan's score G.

A contact is an object-side point and the unit *inward* normal (the direction the hand pushes).
Each contact's Coulomb cone is linearised by ``n_edges`` edges f = n + mu (cos t tx + sin t ty)
(unit normal force); its wrench is (f, (p - cog) x f / max_radius), max_radius being the largest
distance from the centre of mass to the object surface, which makes the quality invariant to the
object's scale. The L1 GWS is the convex hull of all edge wrenches (qhull, joggled, as GraspIt).
epsilon = distance from the origin to the nearest hull facet; 0 when the origin is outside (no force
closure; GraspIt reports -1) or when the wrenches do not span 6-D (joggling would hide that).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError


@dataclass(frozen=True)
class WrenchQuality:
    epsilon: float
    volume: float
    rank: int
    outside: float = 0.0  # when the origin is outside the hull: its largest facet-plane violation


def tangent_basis(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents (N,3) orthogonal to each unit normal and to each other."""
    n = np.asarray(normals, float)
    helper = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    tx = np.cross(n, helper)
    tx /= np.linalg.norm(tx, axis=1, keepdims=True)
    ty = np.cross(n, tx)
    return tx, ty


def contact_wrenches(points: np.ndarray, normals: np.ndarray, cog: np.ndarray, max_radius: float,
                     mu: float, n_edges: int = 8) -> np.ndarray:
    """(N * n_edges, 6) friction-cone edge wrenches of point contacts with friction."""
    p = np.asarray(points, float).reshape(-1, 3)
    n = np.asarray(normals, float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    tx, ty = tangent_basis(n)
    t = 2.0 * np.pi * np.arange(n_edges) / n_edges
    f = n[:, None, :] + mu * (np.cos(t)[None, :, None] * tx[:, None, :] + np.sin(t)[None, :, None] * ty[:, None, :])
    arm = (p - np.asarray(cog, float))[:, None, :]
    tau = np.cross(np.broadcast_to(arm, f.shape), f) / float(max_radius)
    return np.concatenate([f, tau], axis=2).reshape(-1, 6)


def hull_quality(wrenches: np.ndarray) -> WrenchQuality:
    """epsilon (min facet distance to the origin, 0 if outside or rank < 6) and volume of the hull."""
    w = np.asarray(wrenches, float)
    if len(w) < 7:
        return WrenchQuality(0.0, 0.0, int(np.linalg.matrix_rank(w)) if len(w) else 0, 1.0)
    rank = int(np.linalg.matrix_rank(w, tol=1e-9 * max(1.0, np.abs(w).max())))
    if rank < 6:
        return WrenchQuality(0.0, 0.0, rank, 1.0)
    try:
        hull = ConvexHull(w, qhull_options="QJ")
    except QhullError:
        return WrenchQuality(0.0, 0.0, rank, 1.0)
    offsets = hull.equations[:, -1]  # facet: normal . x + offset <= 0 inside, unit normals
    volume = float(hull.volume)
    if np.any(offsets >= 0.0):
        return WrenchQuality(0.0, volume, rank, float(offsets.max()))
    return WrenchQuality(float(-offsets.max()), volume, rank)


def grasp_wrench_quality(points, normals, cog, max_radius, mu=0.4, n_edges=8) -> WrenchQuality:
    """Quality of point contacts with friction on an object (see the module docstring)."""
    if len(points) == 0:
        return WrenchQuality(0.0, 0.0, 0, 1.0)
    return hull_quality(contact_wrenches(points, normals, cog, max_radius, mu, n_edges))


def grasp_score(epsilon: float, volume: float, n_parts: int, palm_contact: bool, palm_gamma: float = 3.0) -> float:
    """ObMan's G = gamma_palm * sqrt(N_p) * ||(epsilon, volume)||, gamma_palm = palm_gamma if the palm
    touches else 1. N_p counts the hand parts in contact *including the palm*, as mano_grasp did
    (its ``link_in_contact`` lists 'palm' alongside the phalanges)."""
    gamma = palm_gamma if palm_contact else 1.0
    return float(gamma * math.sqrt(n_parts) * math.hypot(epsilon, volume))
