"""The UV layout of a body mesh in an FBX file (SURREAL's basicModel_*_lbs_10_207_0_v1.0.2.fbx), as the npz
that ``textures.uv_path`` reads. Blender's importer runs in a spawned child, so the caller never imports bpy.

The importer keeps the file's vertex order (SURREAL and ObMan set SMPL's vertices on this mesh by index),
and the npz holds each triangle's vertices (``f``) beside its texture corners (``ft``), so the reader
matches the triangles to the body model's faces whatever their order.
"""

from __future__ import annotations

import multiprocessing
import os
import traceback
from pathlib import Path

import numpy as np

from obman_gen.errors import ObmanError


def _extract(fbx_path: str) -> dict[str, np.ndarray]:
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)  # the importer is chatty on stdout
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.fbx(filepath=fbx_path)
    meshes = [o for o in bpy.data.objects if o.type == "MESH"]
    if not meshes:
        raise ValueError("the file holds no mesh")
    mesh = max(meshes, key=lambda o: len(o.data.vertices)).data
    if not mesh.uv_layers:
        raise ValueError(f"mesh {mesh.name!r} has no UV map")
    uv = mesh.uv_layers.active.data
    vt = np.empty((len(uv), 2))
    uv.foreach_get("uv", vt.ravel())
    loop_verts = np.empty(len(mesh.loops), np.int64)
    mesh.loops.foreach_get("vertex_index", loop_verts)
    f, ft = [], []
    for poly in mesh.polygons:
        loops = list(range(poly.loop_start, poly.loop_start + poly.loop_total))
        for k in range(1, len(loops) - 1):  # fan-triangulate polygons
            tri = [loops[0], loops[k], loops[k + 1]]
            ft.append(tri)
            f.append(loop_verts[tri])
    return {"vt": vt, "ft": np.asarray(ft, np.int64), "f": np.asarray(f, np.int64),
            "num_verts": np.int64(len(mesh.vertices))}


def _child(conn, fbx_path: str) -> None:
    try:
        conn.send(("ok", _extract(fbx_path)))
    except Exception:
        conn.send(("error", traceback.format_exc().strip().splitlines()[-1]))


def export_uv_layout(fbx_path: str | Path, out: str | Path) -> dict[str, int]:
    """Write the npz layout of the largest mesh in ``fbx_path`` to ``out``; returns its sizes."""
    fbx_path = Path(fbx_path)
    if not fbx_path.is_file():
        raise ObmanError(f"{fbx_path}: no such FBX file")
    ctx = multiprocessing.get_context("spawn")
    conn, child_conn = ctx.Pipe()
    proc = ctx.Process(target=_child, args=(child_conn, str(fbx_path)), daemon=True)
    proc.start()
    child_conn.close()
    try:
        status, value = conn.recv()
    except EOFError:
        raise ObmanError(f"{fbx_path}: Blender's FBX importer exited without an answer") from None
    finally:
        proc.join()
    if status != "ok":
        raise ObmanError(f"{fbx_path}: cannot read the FBX file's UV layout ({value})")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp.npz")
    np.savez(tmp, **value)
    tmp.replace(out)
    return {"vertices": int(value["num_verts"]), "triangles": len(value["ft"]), "uvs": len(value["vt"])}
