"""The hand as 16 rigid parts (palm + 15 phalanges) posed by MANO-convention forward kinematics.

Built from any skinned hand given as arrays (no model code imported): each vertex goes to the joint
with its largest skinning weight; each part is the convex hull of its vertices (a closed mesh) in an
FCL BVH. Forward kinematics is MANO's: joint j rotates by R_j (axis-angle, axes in the rest frame)
about its rest position, G_j = G_parent [R_j | J_j - J_parent], G_0 = [R_global | J_0], and a vertex
goes to G_j [I | -J_j] v + trans. So ``mano_pose`` (3 global + 45) and ``mano_trans`` drive a MANO
layer (or the built-in hand's ``forward``) to the same pose.

Finger DOF (see :mod:`grasping.limits`) are angles about axes taken from the rest geometry: the palm
normal n (palmar side), each bone's direction d; flexion is about d x n, abduction about n. The thumb
closes towards n plus the direction from its base to the middle finger's base.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import fcl
import numpy as np
import trimesh

from .limits import CHAINS, CLOSE_SPEED, DOF_KINDS, limits_table
from .rotations import matrix_to_axis_angle

MANO_PARENTS = (-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14)
CHAIN_JOINTS = ((1, 2, 3), (4, 5, 6), (7, 8, 9), (10, 11, 12), (13, 14, 15))  # CHAINS order
PART_NAMES = ("palm",) + tuple(f"{c}{i}" for c in CHAINS for i in (1, 2, 3))
TIP_ORDER = ("thumb", "index", "middle", "ring", "pinky")  # order of ``tip_ids`` (ObMan keypoints)
_PROXIMAL = [c[0] for c in CHAIN_JOINTS]
_MIDDLE = [c[1] for c in CHAIN_JOINTS]
_DISTAL = [c[2] for c in CHAIN_JOINTS]
_PARENT_OF = np.array([max(p, 0) for p in MANO_PARENTS])


def _cross_matrices(axes: np.ndarray) -> np.ndarray:
    x, y, z = axes[:, 0], axes[:, 1], axes[:, 2]
    o = np.zeros_like(x)
    return np.stack([o, -z, y, z, o, -x, -y, x, o], axis=1).reshape(-1, 3, 3)


def fcl_mesh(vertices: np.ndarray, faces: np.ndarray) -> fcl.BVHModel:
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(faces))
    model.addSubModel(np.ascontiguousarray(vertices, dtype=np.float64), np.ascontiguousarray(faces, dtype=np.int32))
    model.endModel()
    return model


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


@dataclass
class RigidHand:
    rest_verts: np.ndarray          # (V, 3)
    faces: np.ndarray               # (F, 3)
    joint_weights: np.ndarray       # (V, 16)
    rest_joints: np.ndarray         # (16, 3)
    side: str
    part_meshes: list               # 16 trimesh.Trimesh hulls, rest coordinates
    part_vertex_ids: list           # 16 index arrays: the skin vertices each part owns
    flex_axes: np.ndarray           # (16, 3) unit, rest frame (row 0 unused)
    abd_axes: np.ndarray            # (5, 3) abduction axis of each chain's proximal joint
    spread_sign: np.ndarray         # (5,) sign of the abduction that moves a finger away from the middle one
    palm_normal: np.ndarray         # (3,) palmar, unit
    finger_dir: np.ndarray          # (3,) wrist -> middle-finger base, orthogonal to palm_normal
    palm_point: np.ndarray          # (3,) centre of the palm's palmar surface
    lever: np.ndarray               # (16,) farthest downstream vertex from each joint, m
    limits: np.ndarray              # (20, 2) rad
    self_pairs: list                # part pairs checked for finger-finger collision
    fcl_objects: list = field(default_factory=list)

    @classmethod
    def from_skinning(cls, rest_verts, faces, joint_weights, rest_joints, tip_ids, side="right",
                      parents=MANO_PARENTS, limits=None) -> RigidHand:
        """Split a skinned hand (16 MANO-order joints) into rigid parts.

        ``tip_ids``: one fingertip vertex per finger in ObMan keypoint order (thumb, index, middle,
        ring, pinky); they give the direction of the distal bones. ``parents`` must be MANO's tree.
        """
        rest_verts = np.asarray(rest_verts, float)
        joint_weights = np.asarray(joint_weights, float)
        rest_joints = np.asarray(rest_joints, float)
        if tuple(int(p) for p in parents) != MANO_PARENTS:
            raise ValueError(f"hand joints must follow MANO's tree {MANO_PARENTS}, got {tuple(parents)}")
        if side not in ("right", "left"):
            raise ValueError(f"side must be 'right' or 'left', got {side!r}")
        owner = joint_weights.argmax(axis=1)
        part_meshes = []
        for j in range(16):
            pts = rest_verts[owner == j]
            if len(pts) < 4:
                raise ValueError(f"hand part {PART_NAMES[j]} owns {len(pts)} vertices; need >= 4 for a closed part")
            part_meshes.append(trimesh.convex.convex_hull(pts))

        J = rest_joints
        sign = 1.0 if side == "right" else -1.0
        n = _unit(sign * np.cross(J[1] - J[0], J[7] - J[0]))
        finger = J[4] - J[0]
        finger_dir = _unit(finger - np.dot(finger, n) * n)
        tips = dict(zip(TIP_ORDER, np.asarray(tip_ids, int)))
        flex_axes = np.zeros((16, 3))
        abd_axes = np.zeros((5, 3))
        spread_sign = np.zeros(5)
        for c, (name, chain) in enumerate(zip(CHAINS, CHAIN_JOINTS)):
            ends = [J[chain[1]], J[chain[2]], rest_verts[tips[name]]]
            if name == "thumb":
                towards = J[4] - J[chain[1]]
                closing = _unit(n + _unit(towards - np.dot(towards, n) * n))
            else:
                closing = n
            for k, j in enumerate(chain):
                d = _unit(ends[k] - J[j])
                flex_axes[j] = _unit(np.cross(d, closing))
            d0 = _unit(ends[0] - J[chain[0]])
            abd = closing - np.dot(closing, d0) * d0
            abd_axes[c] = _unit(abd)
            away = J[chain[0]] - J[4]
            spread_sign[c] = (
                np.sign(np.dot(np.cross(abd_axes[c], d0), away)) if name not in ("middle", "thumb") else 0.0
            )

        palm_pts = rest_verts[owner == 0]
        centre = J[[0, 1, 4, 7, 10]].mean(axis=0)
        palm_point = centre + n * float(np.max((palm_pts - centre) @ n))
        children = {j: [k for k in range(16) if MANO_PARENTS[k] == j] for j in range(16)}

        def downstream(j):
            out = [j]
            for k in children[j]:
                out += downstream(k)
            return out

        lever = np.array([np.linalg.norm(rest_verts[np.isin(owner, downstream(j))] - J[j], axis=1).max()
                          for j in range(16)])
        hand = cls(rest_verts, np.asarray(faces, int), joint_weights, rest_joints, side, part_meshes,
                   [np.flatnonzero(owner == j) for j in range(16)], flex_axes,
                   abd_axes, spread_sign, n, finger_dir, palm_point, lever,
                   limits_table() if limits is None else np.asarray(limits, float), [])
        dof_axes = np.stack([ax for c, ch in enumerate(CHAIN_JOINTS)
                             for ax in (abd_axes[c], flex_axes[ch[0]], flex_axes[ch[1]], flex_axes[ch[2]])])
        hand._K = _cross_matrices(dof_axes)
        hand._K2 = hand._K @ hand._K
        hand.part_centres = np.array([0.5 * (m.bounds[0] + m.bounds[1]) for m in part_meshes])
        hand.part_radii = np.array(
            [np.linalg.norm(m.vertices - c, axis=1).max() for m, c in zip(part_meshes, hand.part_centres)]
        )
        hand._bone_offsets = np.array([J[j] - J[max(p, 0)] for j, p in enumerate(MANO_PARENTS)])
        hand.fcl_objects = [fcl.CollisionObject(fcl_mesh(m.vertices, m.faces), fcl.Transform()) for m in part_meshes]
        hand.self_pairs = hand._free_pairs_at_rest()
        return hand

    # ---- kinematics -------------------------------------------------------------------------
    def joint_rotations(self, q: np.ndarray) -> np.ndarray:
        """(16, 3, 3) local joint rotations of the 20 DOF ``q`` (row 0, the wrist, is identity)."""
        q = np.asarray(q, float)
        # Rodrigues for all 20 DOF at once: R = I + sin(t) K + (1 - cos(t)) K^2
        R20 = np.eye(3) + np.sin(q)[:, None, None] * self._K + (1.0 - np.cos(q))[:, None, None] * self._K2
        R20 = R20.reshape(5, 4, 3, 3)
        R = np.empty((16, 3, 3))
        R[0] = np.eye(3)
        R[_PROXIMAL] = R20[:, 0] @ R20[:, 1]
        R[_MIDDLE] = R20[:, 2]
        R[_DISTAL] = R20[:, 3]
        return R

    def forward(self, global_R: np.ndarray, trans: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(16, 4, 4) transforms taking rest coordinates of each part to the posed world frame."""
        return self.translate(self.frames(global_R, q), trans)

    @staticmethod
    def translate(frames: np.ndarray, trans: np.ndarray) -> np.ndarray:
        """:meth:`forward` (bit for bit) from its ``frames``: a pose moved along costs no kinematics."""
        T = frames.copy()
        T[:, :3, 3] += np.asarray(trans, float)
        return T

    def frames(self, global_R: np.ndarray, q: np.ndarray) -> np.ndarray:
        """:meth:`forward`'s transforms before the translation is added (see :meth:`translate`)."""
        R = self.joint_rotations(q)
        J = self.rest_joints
        rot = np.empty((16, 3, 3))
        pos = np.empty((16, 3))  # G_j's translation: the posed joint position minus trans
        rot[0] = global_R
        pos[0] = J[0]
        for level in (_PROXIMAL, _MIDDLE, _DISTAL):  # the five chains at once, one level at a time
            parent = _PARENT_OF[level]
            rot[level] = rot[parent] @ R[level]
            pos[level] = np.einsum("jab,jb->ja", rot[parent], self._bone_offsets[level]) + pos[parent]
        T = np.zeros((16, 4, 4))
        T[:, :3, :3] = rot
        T[:, :3, 3] = pos - np.einsum("jab,jb->ja", rot, J)
        T[:, 3, 3] = 1.0
        return T

    def chain_forward(self, c: int, global_R: np.ndarray, trans: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(3, 4, 4) transforms of chain ``c``'s three parts only (same values as :meth:`forward`)."""
        qc = np.asarray(q, float)[4 * c: 4 * c + 4]
        K, K2 = self._K[4 * c: 4 * c + 4], self._K2[4 * c: 4 * c + 4]
        Rd = np.eye(3) + np.sin(qc)[:, None, None] * K + (1.0 - np.cos(qc))[:, None, None] * K2
        local = (Rd[0] @ Rd[1], Rd[2], Rd[3])
        rot, pos = np.asarray(global_R, float), self.rest_joints[0]
        out = np.zeros((3, 4, 4))
        out[:, 3, 3] = 1.0
        for k, j in enumerate(CHAIN_JOINTS[c]):
            pos = rot @ self._bone_offsets[j] + pos
            rot = rot @ local[k]
            out[k, :3, :3] = rot
            out[k, :3, 3] = pos - rot @ self.rest_joints[j] + trans
        return out

    def mano_pose(self, global_R: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(48,) MANO pose: global axis-angle then 15 joint axis-angles in MANO joint order."""
        R = self.joint_rotations(q)
        R[0] = global_R
        return matrix_to_axis_angle(R).reshape(48)

    def skin(self, transforms: np.ndarray) -> np.ndarray:
        """(V, 3) linear-blend-skinned vertices for part transforms from :meth:`forward`."""
        blended = (self.joint_weights @ transforms[:, :3, :].reshape(16, 12)).reshape(-1, 3, 4)
        return np.einsum("vab,vb->va", blended[:, :, :3], self.rest_verts) + blended[:, :, 3]

    def set_part_transforms(self, transforms: np.ndarray, parts=range(16)) -> None:
        for j in parts:
            self.fcl_objects[j].setTransform(fcl.Transform(transforms[j, :3, :3], transforms[j, :3, 3]))

    def dofs_from_pose45(self, pose45: np.ndarray) -> np.ndarray:
        """Nearest 20 DOF of a MANO finger pose: each joint's axis-angle projected on its DOF axes."""
        aa = np.asarray(pose45, float).reshape(15, 3)
        q = np.zeros((5, 4))
        for c, chain in enumerate(CHAIN_JOINTS):
            q[c, 0] = aa[chain[0] - 1] @ self.abd_axes[c]
            q[c, 1:] = [aa[j - 1] @ self.flex_axes[j] for j in chain]
        return np.clip(q.reshape(20), self.limits[:, 0], self.limits[:, 1])

    def distal_flexion_deg(self, q: np.ndarray) -> np.ndarray:
        """(5,) rotation angle of each chain's distal joint, degrees (ObMan's hyper-flexion filter)."""
        return np.degrees(np.abs(np.asarray(q, float).reshape(5, 4)[:, 3]))

    def close_speeds(self) -> np.ndarray:
        """(4,) closing speed of each DOF of a chain (abduction does not close)."""
        return np.array([0.0] + [CLOSE_SPEED[k] for k in DOF_KINDS[1:]])

    def _free_pairs_at_rest(self) -> list:
        """Pairs checked for finger-finger collision during closing: the palm vs the outer links, the
        thumb vs every finger, each finger vs its neighbours; minus pairs already touching at rest
        (they overlap by construction near joints)."""
        eye = np.broadcast_to(np.eye(4), (16, 4, 4))
        self.set_part_transforms(eye)
        chain_of = {j: c for c, ch in enumerate(CHAIN_JOINTS) for j in ch}
        side_by_side = {(0, 1), (1, 3), (3, 2)}  # index-middle, middle-ring, ring-pinky (CHAINS indices)
        thumb = CHAINS.index("thumb")
        pairs = []
        for a in range(16):
            for b in range(a + 1, 16):
                if a == 0 and b in [ch[0] for ch in CHAIN_JOINTS]:
                    continue
                if a != 0:
                    ca, cb = chain_of[a], chain_of[b]
                    if ca == cb or not (thumb in (ca, cb) or (ca, cb) in side_by_side or (cb, ca) in side_by_side):
                        continue
                if fcl.collide(self.fcl_objects[a], self.fcl_objects[b], fcl.CollisionRequest(), fcl.CollisionResult()):
                    continue
                pairs.append((a, b))
        return pairs
