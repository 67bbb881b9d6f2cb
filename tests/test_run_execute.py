"""render_dataset's bookkeeping without rendering: the first error of a run is the one reported."""

from __future__ import annotations

import errno
import os

import pytest

from obman_gen.errors import ObmanError
from obman_gen.recipe import load_recipe
from obman_gen.run import execute
from obman_gen.run.stages import Products
from obman_gen.run.store import meta_path


def test_the_first_error_is_reported_with_what_was_published(monkeypatch, tmp_path):
    """A sample is published, then the disk fills: the run stops on the sample's error (not on the
    manifest write that fails next) and says one sample was published."""
    recipe = load_recipe("smoke", {"dataset.train": 8, "dataset.val": 0, "dataset.test": 0})
    products = Products(objects=tmp_path / "objects", grasps=tmp_path / "grasps")
    disk = {"full": False}
    real_fsync = os.fsync

    def fsync(fd):  # every atomic write (dataset.json) fails once the disk is full
        if disk["full"]:
            raise OSError(errno.ENOSPC, "No space left on device")
        real_fsync(fd)

    def run_chunk(recipe, products, out, chunk):
        split, index = chunk[0]
        if index == 0:  # the first chunk publishes its first sample, then the disk is full
            path = meta_path(tmp_path, split, index)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(b"meta")
            disk["full"] = True
        raise ObmanError(f"{out}: No space left on device while writing sample {split}/{index + 1}; free space "
                         "or fix permissions and rerun (nothing half-written was published)")

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(Products, "content", lambda self: {"objects": "o", "grasps": "g"})  # no catalog on disk
    monkeypatch.setattr(execute, "run_chunk", run_chunk)
    with pytest.raises(ObmanError) as info:
        execute.render_dataset(recipe, tmp_path, ["train"], progress=False, products=products)
    message = str(info.value)
    assert message.startswith(f"{tmp_path}: No space left on device while writing sample train/1;"), message
    assert "this run published 1 samples before stopping" in message and "dataset.json" not in message
    assert "\n" not in message
    assert (tmp_path / "dataset.json").is_file()  # the one written before the run, left whole
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
