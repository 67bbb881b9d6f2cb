"""The raw, textured object mesh as the renderer shows it: one part per material of the OBJ.

ShapeNet models (and the built-in ones) keep their texture images in ``<model>/images/`` and name
them from the .mtl with ``map_Kd``; a material without an image is drawn in its ``Kd`` colour.
Geometry is kept as written (the watertight mesh is only for grasping and contact labels); the
file is read by the catalog's strict reader (:func:`obman_gen.objects.objfile.read_obj`), except that
a missing material library only means the default grey (a released dataset's objects may lack one).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from obman_gen.objects.objfile import read_obj

DEFAULT_COLOUR = (0.7, 0.7, 0.7)


@dataclass(frozen=True, eq=False)
class ObjectPart:
    verts: np.ndarray  # (V, 3) raw file units
    faces: np.ndarray  # (F, 3)
    uv: np.ndarray | None  # (F, 3, 2) per face corner
    texture: str | tuple  # image path, or an sRGB colour in [0, 1]


def read_mtl(path: Path) -> dict[str, str | tuple]:
    """Material name -> its texture image path (``map_Kd``), else its ``Kd`` colour."""
    materials: dict[str, str | tuple] = {}
    current = None
    for line in path.read_text(errors="replace").splitlines():
        parts = line.split()
        if not parts:
            continue
        tag = parts[0].lower()
        if tag == "newmtl":
            current = " ".join(parts[1:])
            materials[current] = DEFAULT_COLOUR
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
    raw = read_obj(Path(raw_path), max_faces=1 << 40, require_materials=False)  # untextured: default grey
    looks: dict[str, str | tuple] = {}
    for mtl in raw.mtl_paths:
        looks.update(read_mtl(mtl))
    out = []
    for m in np.unique(raw.face_materials):
        select = raw.face_materials == m
        faces, corner_uvs = raw.faces[select], raw.face_uvs[select]
        used, inverse = np.unique(faces, return_inverse=True)
        texture = looks.get(raw.materials[m], DEFAULT_COLOUR) if m >= 0 else DEFAULT_COLOUR
        uv = raw.uvs[corner_uvs] if (corner_uvs >= 0).all() and len(raw.uvs) else None
        if isinstance(texture, str) and uv is None:
            texture = DEFAULT_COLOUR
        out.append(ObjectPart(verts=raw.vertices[used], faces=inverse.reshape(-1, 3), uv=uv, texture=texture))
    return tuple(out)
