"""Writes one rendered sample in the layout of FORMAT.md, published atomically (meta last).

All files of a sample are first written into a hidden temporary directory inside the split folder,
then renamed into place one by one, the meta pickle last: a sample exists only once its meta exists,
and an interrupted write leaves at most a hidden `.tmp-*` directory and images without a meta.
"""
from __future__ import annotations

import os
import pickle
import shutil
import uuid
from pathlib import Path

import numpy as np
import OpenEXR
from PIL import Image

from obman_gen.render.keep import object_visibility_ratio
from obman_gen.render.scene import PASSES, RenderResult

JPEG_FOLDERS = {"full": "rgb", "hand": "rgb_hand", "obj": "rgb_obj"}
DEPTH_KEY_PREFIX = {"full": "", "hand": "hand_", "obj": "obj_"}
WRITER_KEYS = tuple(f"{p}depth_{m}" for p in DEPTH_KEY_PREFIX.values() for m in ("min", "max")) + (
    "obj_visibility_ratio",)
TMP_PREFIX = ".tmp-"
META_TYPES = (str, bytes, int, float, bool, type(None), np.generic)


def encode_depth(depth: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Planar depth (H, W) in m (0 = background) to uint8 1..255 over its own [near, far]; 0 stays 0.
    Returns (values, near, far)."""
    foreground = depth > 0
    if not foreground.any():
        return np.zeros(depth.shape, dtype=np.uint8), 0.0, 0.0
    near, far = float(depth[foreground].min()), float(depth[foreground].max())
    scale = 254.0 / (far - near) if far > near else 0.0
    values = np.where(foreground, 1.0 + np.round((depth - near) * scale), 0.0)
    return np.clip(values, 0, 255).astype(np.uint8), near, far


def _check_meta(value, key: str) -> None:
    """Only builtins and numpy inside, so the pickle loads without project classes."""
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, str):
                raise TypeError(f"meta key {k!r} under {key!r} is not a string")
            _check_meta(v, f"{key}.{k}" if key else k)
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _check_meta(v, f"{key}[{i}]")
    elif isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            raise TypeError(f"meta {key!r}: numpy arrays of objects are not allowed")
    elif not isinstance(value, META_TYPES):
        raise TypeError(f"meta {key!r}: {type(value).__name__} is not a builtin or numpy value")


def _bgr_png(path: Path, channels: list[np.ndarray]) -> None:
    """Array channels (B, G, R), as OpenCV wrote the release, saved as an RGB PNG."""
    Image.fromarray(np.stack(channels[::-1], axis=-1)).save(path, compress_level=1)


def _write_exr(path: Path, depths: dict) -> None:
    channels = {name: np.ascontiguousarray(d, dtype=np.float32) for name, d in depths.items()}
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, channels) as exr:
        exr.write(str(path))


def sample_paths(split_dir: Path, sample_id: int) -> dict:
    """Final paths of one sample's files by kind, meta last."""
    name = f"{sample_id:08d}"
    paths = {kind: split_dir / folder / f"{name}.jpg" for kind, folder in JPEG_FOLDERS.items()}
    paths.update(segm=split_dir / "segm" / f"{name}.png", depth=split_dir / "depth" / f"{name}.png",
                 depth_exr=split_dir / "depth_exr" / f"{name}.exr", meta=split_dir / "meta" / f"{name}.pkl")
    return paths


def write_sample(split_dir, sample_id: int, result: RenderResult, meta: dict, jpeg_quality: int = 95) -> Path:
    """Write a sample's images and meta under `split_dir` (e.g. <out>/train). `meta` holds the label
    keys computed elsewhere; the depth ranges and obj_visibility_ratio are added here. Returns the
    meta path."""
    split_dir = Path(split_dir)
    clash = sorted(set(meta) & set(WRITER_KEYS))
    if clash:
        raise ValueError(f"meta keys {clash} are computed by the writer; leave them out")
    meta = dict(meta)
    _check_meta(meta, "")
    depth_png = []
    for name in PASSES:
        values, near, far = encode_depth(result[name].depth)
        depth_png.append(values)
        meta[f"{DEPTH_KEY_PREFIX[name]}depth_min"] = far  # swapped as in the release
        meta[f"{DEPTH_KEY_PREFIX[name]}depth_max"] = near
    meta["obj_visibility_ratio"] = float(object_visibility_ratio(result))

    final = sample_paths(split_dir, sample_id)
    split_dir.mkdir(parents=True, exist_ok=True)
    tmp = split_dir / f"{TMP_PREFIX}{sample_id:08d}-{uuid.uuid4().hex}"
    tmp.mkdir()
    try:
        staged = {kind: tmp / f"{kind}{path.suffix}" for kind, path in final.items()}
        for name in PASSES:
            Image.fromarray(result[name].rgb).save(staged[name], quality=jpeg_quality)
        _bgr_png(staged["segm"], [result[name].segm for name in PASSES])
        _bgr_png(staged["depth"], depth_png)
        _write_exr(staged["depth_exr"], {name: result[name].depth for name in PASSES})
        with open(staged["meta"], "wb") as f:
            pickle.dump(meta, f, protocol=2)
        for kind, path in final.items():  # dict order: meta last
            path.parent.mkdir(exist_ok=True)
            os.replace(staged[kind], path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final["meta"]


def remove_stale_tmp_dirs(split_dir) -> int:
    """Delete temporary directories left by interrupted writes; returns how many were removed.
    Call only when no other process writes into `split_dir`."""
    stale = [p for p in Path(split_dir).glob(TMP_PREFIX + "*") if p.is_dir()]
    for path in stale:
        shutil.rmtree(path, ignore_errors=True)
    return len(stale)
