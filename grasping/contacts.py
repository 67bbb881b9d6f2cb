"""Hand-object contacts: part-object pairs closer than a threshold, object-side point and inward normal.

A part clear of the object touches it when FCL's distance is below the threshold; the point is FCL's
nearest point on the object and the normal the inward normal of that object triangle. A part that
overlaps the object (FCL collide; its distance would read 0 with wrong points) touches it at every
skin vertex it owns whose signed distance is below the threshold (when its hull overlaps with no vertex
that close: at its vertices within the threshold of the nearest one), projected onto the surface. Contacts of one
part closer than ``merge_m`` are merged (mean point, mean normal), as GraspIt does.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from .hand import RigidHand
from .objects import GraspObject

SKIP_BEYOND_M = 0.005  # parts whose bounding sphere is farther than this from the object are not queried


@dataclass(frozen=True)
class Contact:
    part: int
    point: np.ndarray   # (3,) on the object surface, object frame
    normal: np.ndarray  # (3,) unit, inward (the direction the hand pushes)


def _merge(part: int, points: np.ndarray, normals: np.ndarray, merge_m: float) -> list[Contact]:
    out = []
    left = np.ones(len(points), bool)
    while left.any():
        i = int(np.flatnonzero(left)[0])
        near = left & (np.linalg.norm(points - points[i], axis=1) < merge_m)
        n = normals[near].mean(axis=0)
        if np.linalg.norm(n) > 1e-6:  # opposite normals (both sides of a thin wall) cancel: no contact
            out.append(Contact(part, points[near].mean(axis=0), n / np.linalg.norm(n)))
        left &= ~near
    return out


def find_contacts(hand: RigidHand, obj: GraspObject, transforms: np.ndarray, contact_m: float,
                  merge_m: float) -> list[Contact]:
    """Contacts of the hand posed by ``transforms`` (its FCL parts must already be set to them)."""
    contacts: list[Contact] = []
    centres = np.einsum("jab,jb->ja", transforms[:, :3, :3], hand.part_centres) + transforms[:, :3, 3]
    clearance = obj.signed_distance(centres) - hand.part_radii
    for j in range(16):
        if clearance[j] > SKIP_BEYOND_M:
            continue
        part = hand.fcl_objects[j]
        if fcl.collide(part, obj.fcl_object, fcl.CollisionRequest(), fcl.CollisionResult()):
            verts = hand.rest_verts[hand.part_vertex_ids[j]] @ transforms[j, :3, :3].T + transforms[j, :3, 3]
            sd = obj.signed_distance(verts)
            inside = sd < max(contact_m, sd.min() + contact_m)  # the hull may overlap with no vertex inside
            surf, normal = obj.surface_point(verts[inside])
            contacts += _merge(j, surf, -normal, merge_m)
            continue
        res = fcl.DistanceResult()
        d = fcl.distance(part, obj.fcl_object, fcl.DistanceRequest(enable_nearest_points=True), res)
        if d < contact_m:
            point = np.array(res.nearest_points[1], float)
            normal = obj.face_normals[res.b2]
            if not np.linalg.norm(normal) > 0.5:  # degenerate triangle: the nearest sample's normal
                normal = obj.surface_point(point[None])[1][0]
            contacts.append(Contact(j, point, -normal))
    return contacts
