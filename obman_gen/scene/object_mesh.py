"""The raw, textured object mesh as the renderer shows it: one part per material of the OBJ.

ShapeNet models (and the built-in ones) keep their texture images in ``<model>/images/`` and name
them from the .mtl with ``map_Kd``; a material without an image is drawn in its ``Kd`` colour.
Geometry is kept as written (the watertight mesh is only for grasping and contact labels).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from obman_gen.objects.objfile import MeshFileError


@dataclass(frozen=True, eq=False)
class ObjectPart:
    verts: np.ndarray  # (V, 3) raw file units
    faces: np.ndarray  # (F, 3)
    uv: np.ndarray | None  # (F, 3, 2) per face corner
    texture: str | tuple  # image path, or an sRGB colour in [0, 1]


def _read_mtl(path: Path) -> dict[str, str | tuple]:
    materials: dict[str, str | tuple] = {}
    current = None
    for line in path.read_text(errors="replace").splitlines():
        parts = line.split()
        if not parts:
            continue
        tag = parts[0].lower()
        if tag == "newmtl":
            current = " ".join(parts[1:])
            materials[current] = (0.7, 0.7, 0.7)
        elif current is None:
            continue
        elif tag == "kd" and len(parts) >= 4 and not isinstance(materials[current], str):
            materials[current] = tuple(float(x) for x in parts[1:4])
        elif tag == "map_kd" and len(parts) > 1:
            materials[current] = str((path.parent / parts[-1].replace("\\", "/")).resolve())
    return materials


@lru_cache(maxsize=64)
def load_textured_parts(raw_path: str) -> tuple[ObjectPart, ...]:
    """The parts of an OBJ grouped by material (cached per process: each object is read once)."""
    path = Path(raw_path)
    positions, uvs = [], []
    faces: dict[str, list[tuple]] = {}
    materials: dict[str, str | tuple] = {}
    current = ""
    for line in path.read_text(errors="replace").splitlines():
        parts = line.split()
        if not parts:
            continue
        tag = parts[0]
        if tag == "v":
            positions.append([float(x) for x in parts[1:4]])
        elif tag == "vt":
            uvs.append([float(x) for x in parts[1:3]])
        elif tag == "usemtl":
            current = " ".join(parts[1:])
        elif tag == "mtllib":
            mtl = path.parent / " ".join(parts[1:])
            if mtl.is_file():
                materials.update(_read_mtl(mtl))
        elif tag == "f":
            corners = []
            for token in parts[1:]:
                fields = token.split("/")
                vi = int(fields[0])
                ti = int(fields[1]) if len(fields) > 1 and fields[1] else 0
                corners.append((vi - 1 if vi > 0 else len(positions) + vi,
                                (ti - 1 if ti > 0 else len(uvs) + ti) if ti else -1))
            for k in range(1, len(corners) - 1):
                faces.setdefault(current, []).append((corners[0], corners[k], corners[k + 1]))
    if not faces:
        raise MeshFileError(f"{path}: no faces to render; replace the model's OBJ file")
    verts_all = np.asarray(positions, float)
    uv_all = np.asarray(uvs, float) if uvs else np.zeros((0, 2))
    out = []
    for name, tris in faces.items():
        tri = np.asarray(tris)  # (F, 3, 2): vertex index, uv index
        used, inverse = np.unique(tri[:, :, 0], return_inverse=True)
        texture = materials.get(name, (0.7, 0.7, 0.7))
        has_uv = bool((tri[:, :, 1] >= 0).all()) and len(uv_all)
        uv = uv_all[tri[:, :, 1]] if has_uv else None
        if isinstance(texture, str) and (uv is None or not Path(texture).is_file()):
            texture = (0.7, 0.7, 0.7)
        out.append(ObjectPart(verts=verts_all[used], faces=inverse.reshape(-1, 3), uv=uv, texture=texture))
    return tuple(out)
