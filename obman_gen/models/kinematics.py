"""Rotations, forward kinematics and linear blend skinning, shared by every hand and body model.

Convention (MANO / SMPL): joint k rotates by ``R_k`` about its rest position ``j_k``, in axes
aligned with the rest pose's world axes; the root rotates about its own rest position and then
translates. World transform of joint k: ``G_k = G_parent [R_k | j_k - j_parent]``,
``G_root = [R_root | j_root + trans]``; skinning transform ``A_k = G_k [I | -j_k]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation


def axis_angle_to_matrix(axis_angle: np.ndarray) -> np.ndarray:
    """(..., 3) axis-angle vectors -> (..., 3, 3) rotation matrices."""
    axis_angle = np.asarray(axis_angle, dtype=np.float64)
    flat = Rotation.from_rotvec(axis_angle.reshape(-1, 3)).as_matrix()
    return flat.reshape(axis_angle.shape[:-1] + (3, 3))


def matrix_to_axis_angle(matrix: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 3) axis-angle vectors (angle in [0, pi])."""
    matrix = np.asarray(matrix, dtype=np.float64)
    flat = Rotation.from_matrix(matrix.reshape(-1, 3, 3)).as_rotvec()
    return flat.reshape(matrix.shape[:-2] + (3,))


def rigid_transform(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations and (..., 3) translations -> (..., 4, 4) homogeneous transforms."""
    rotation = np.asarray(rotation, dtype=np.float64)
    out = np.zeros(rotation.shape[:-2] + (4, 4))
    out[..., :3, :3] = rotation
    out[..., :3, 3] = translation
    out[..., 3, 3] = 1.0
    return out


def apply_transform(transform: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply one (4, 4) transform to (N, 3) points."""
    return points @ transform[:3, :3].T + transform[:3, 3]


def rigid_alignment(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The (4, 4) rigid transform (no scale) best mapping (N, 3) ``source`` onto ``target`` (Kabsch)."""
    source_mean, target_mean = source.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((source - source_mean).T @ (target - target_mean))
    fix = np.diag([1.0, 1.0, np.sign(np.linalg.det(vt.T @ u.T))])
    rotation = vt.T @ fix @ u.T
    return rigid_transform(rotation, target_mean - rotation @ source_mean)


def check_parents(parents: np.ndarray) -> np.ndarray:
    """The parent array as int64, after checking it is a tree in topological order (root first)."""
    parents = np.asarray(parents, dtype=np.int64)
    if parents[0] != -1 or np.any(parents[1:] < 0) or np.any(parents[1:] >= np.arange(1, len(parents))):
        raise ValueError(f"parents must list the root first (-1) and each parent before its children: {parents}")
    return parents


def forward_kinematics(
    rotations: np.ndarray, rest_joints: np.ndarray, parents: np.ndarray, trans: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """World transforms G (J, 4, 4) of the joints and skinning transforms A (J, 4, 4).

    ``rotations`` (J, 3, 3) are the local joint rotations, ``rest_joints`` (J, 3) the rest joint
    positions, ``parents`` (J,) as checked by :func:`check_parents`.
    """
    offsets = rest_joints.copy()
    offsets[1:] -= rest_joints[parents[1:]]
    if trans is not None:
        offsets[0] = offsets[0] + trans
    local = rigid_transform(rotations, offsets)
    world = np.empty_like(local)
    world[0] = local[0]
    for k in range(1, len(parents)):
        world[k] = world[parents[k]] @ local[k]
    skinning = world.copy()
    skinning[:, :3, 3] -= np.einsum("kij,kj->ki", world[:, :3, :3], rest_joints)
    return world, skinning


def linear_blend_skinning(verts: np.ndarray, weights: np.ndarray, skinning: np.ndarray) -> np.ndarray:
    """(V, 3) rest vertices, (V, J) weights, (J, 4, 4) skinning transforms -> (V, 3) posed vertices."""
    blended = np.einsum("vj,jab->vab", weights, skinning[:, :3, :])
    return np.einsum("vab,vb->va", blended[:, :, :3], verts) + blended[:, :, 3]


@dataclass(frozen=True, eq=False)
class SkinnedMesh:
    """A linear-blend-skinned mesh with linear shape space and optional pose correctives.

    ``shape_dirs`` (V, 3, K) and ``joint_shape_dirs`` (J, 3, K) move the vertices and rest joints
    linearly with the shape vector; ``pose_dirs`` (V, 3, 9 (J - 1)), when present, adds SMPL's pose
    correctives driven by ``(R_k - I)`` of the non-root joints.
    """

    template: np.ndarray
    shape_dirs: np.ndarray
    rest_joints: np.ndarray
    joint_shape_dirs: np.ndarray
    parents: np.ndarray
    weights: np.ndarray
    pose_dirs: np.ndarray | None = None

    @property
    def num_shape(self) -> int:
        return self.shape_dirs.shape[-1]

    def shaped(self, shape: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Rest vertices and rest joints for ``shape`` (K,), None meaning zeros; a shorter vector is zero-padded."""
        if shape is None:
            return self.template, self.rest_joints
        shape = np.asarray(shape, dtype=np.float64).ravel()
        if shape.size > self.num_shape:
            raise ValueError(f"shape has {shape.size} values, the model has {self.num_shape}")
        shape = np.pad(shape, (0, self.num_shape - shape.size))
        return self.template + self.shape_dirs @ shape, self.rest_joints + self.joint_shape_dirs @ shape

    def pose(
        self, rotations: np.ndarray, shape: np.ndarray | None = None, trans: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Posed vertices (V, 3) and joint world transforms (J, 4, 4) for (J, 3, 3) local rotations."""
        verts, joints = self.shaped(shape)
        if self.pose_dirs is not None:
            features = (rotations[1:] - np.eye(3)).reshape(-1)
            verts = verts + self.pose_dirs @ features
        trans = None if trans is None else np.asarray(trans, dtype=np.float64)
        world, skinning = forward_kinematics(rotations, joints, self.parents, trans)
        return linear_blend_skinning(verts, self.weights, skinning), world
