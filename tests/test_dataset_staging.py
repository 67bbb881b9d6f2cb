"""Staging folders of the writer: those of dead processes are removed, live ones and published samples kept."""
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from helpers.render_results import synthetic_result

from obman_gen.dataset.staging import (
    Owner,
    machine_id,
    owner_alive,
    parse_owner,
    process_owner,
    remove_stale_tmp_dirs,
    staging_name,
)
from obman_gen.dataset.writer import sample_paths, write_sample

ROOT = Path(__file__).resolve().parent.parent
DAY = 24 * 3600

# A writer that stops forever after publishing its first file, as if killed in the middle of a sample.
BLOCKED_WRITER = """
import sys, time
import numpy as np
from helpers.render_results import synthetic_result
from obman_gen.dataset import writer
real_replace = writer.os.replace
def replace_then_hang(src, dst):
    real_replace(src, dst)
    print('staged', flush=True)
    time.sleep(600)
writer.os.replace = replace_then_hang
writer.write_sample(sys.argv[1], int(sys.argv[2]), synthetic_result(np.random.default_rng(5)), {})
"""


def start_blocked_writer(split: Path, sample_id: int) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "tests")]))
    return subprocess.Popen([sys.executable, "-c", BLOCKED_WRITER, str(split), str(sample_id)], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def staging_dirs(split: Path) -> dict[int, Path]:
    """Staging folders by the sample id in their name."""
    return {int(p.name.split("-")[1]): p for p in split.glob(".tmp-*")}


def published_bytes(split: Path) -> dict:
    return {str(p.relative_to(split)): p.read_bytes() for p in split.rglob("*")
            if p.is_file() and not p.relative_to(split).parts[0].startswith(".")}


def age(path: Path, seconds: float) -> None:
    """Set back the modification times of a folder and its entries."""
    t = time.time() - seconds
    for p in [*path.iterdir(), path]:
        os.utime(p, (t, t), follow_symlinks=False)


def test_dead_writer_removed_live_writers_and_published_samples_kept(tmp_path):
    split = tmp_path / "train"
    write_sample(split, 1, synthetic_result(np.random.default_rng(0)), {"side": "right"})
    writers = {sid: start_blocked_writer(split, sid) for sid in (2, 3)}
    try:
        for p in writers.values():
            assert p.stdout.readline().strip() == "staged", p.stderr.read()
        (split / staging_name(4)).mkdir()  # this process, in the middle of a sample
        before = published_bytes(split)
        writers[2].kill()
        writers[2].wait()
        assert sorted(staging_dirs(split)) == [2, 3, 4]

        assert remove_stale_tmp_dirs(split) == 1
        assert sorted(staging_dirs(split)) == [3, 4]  # the live writer's and ours are kept
        assert published_bytes(split) == before
        assert not sample_paths(split, 2)["meta"].exists()  # the killed sample was never published

        writers[3].kill()
        writers[3].wait()
        assert remove_stale_tmp_dirs(split) == 1 and sorted(staging_dirs(split)) == [4]
        assert published_bytes(split) == before
    finally:
        for p in writers.values():
            p.kill()
            p.wait()


def test_owner_tags_tell_reused_pids_and_zombies_from_the_owner():
    me = process_owner()
    assert me.pid == os.getpid() and me.start > 0
    assert parse_owner(staging_name(12, me)) == me
    assert owner_alive(me) is True
    assert owner_alive(Owner(me.machine, me.pid, me.start + 1)) is False  # same pid, another process
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    tag = process_owner(child.pid)
    deadline = time.time() + 30
    while owner_alive(tag) and time.time() < deadline:  # exited but not yet reaped: a zombie
        time.sleep(0.02)
    assert Path(f"/proc/{child.pid}").exists() and owner_alive(tag) is False
    child.wait()
    assert owner_alive(tag) is False
    assert owner_alive(Owner("0123456789ab", me.pid, me.start)) is None  # another machine: cannot tell


def test_folders_that_cannot_be_checked_go_by_age(tmp_path):
    me = process_owner()
    other_host = tmp_path / staging_name(5, Owner("0123456789ab", 77, 1234))
    legacy = tmp_path / ".tmp-00000006-3f2a9c"  # the name form of earlier versions
    for d in (other_host, legacy):
        d.mkdir()
        (d / "rgb.jpg").write_bytes(b"x")
    assert remove_stale_tmp_dirs(tmp_path) == 0
    age(other_host, 2 * DAY)
    age(legacy, 0.5 * DAY)
    assert remove_stale_tmp_dirs(tmp_path) == 1 and not other_host.exists() and legacy.exists()
    assert remove_stale_tmp_dirs(tmp_path, max_age=3600) == 1 and not legacy.exists()
    assert me.machine == machine_id() != "0123456789ab"


def test_only_staging_folders_are_touched_and_links_not_followed(tmp_path):
    split = tmp_path / "val"
    write_sample(split, 9, synthetic_result(np.random.default_rng(3)), {"side": "left"})
    before = published_bytes(split)
    (split / ".tmp-link").symlink_to(split / "meta", target_is_directory=True)
    (split / ".tmp-file").write_bytes(b"not a folder")
    dead = split / staging_name(10, Owner(machine_id(), 2 ** 22 + 1, 1))  # above any pid_max: no such process
    dead.mkdir()
    (dead / "meta.pkl").symlink_to(sample_paths(split, 9)["meta"])
    age(split / "meta", 10 * DAY)
    for link in (split / ".tmp-link", split / ".tmp-file"):
        os.utime(link, (0, 0), follow_symlinks=False)
    assert remove_stale_tmp_dirs(split) == 1 and not dead.exists()
    assert (split / ".tmp-link").is_symlink() and (split / ".tmp-file").exists()
    assert published_bytes(split) == before


def test_a_render_run_removes_dead_staging_folders_first(tmp_path, monkeypatch):
    from obman_gen.recipe import load_recipe
    from obman_gen.run.execute import render_dataset
    from obman_gen.run.stages import Products

    dead = tmp_path / "train" / staging_name(0, Owner(machine_id(), 2 ** 22 + 1, 1))
    live = tmp_path / "train" / staging_name(1)
    for d in (dead, live):
        d.mkdir(parents=True)
    recipe = load_recipe("smoke", {"dataset.train": 0, "dataset.val": 0, "dataset.test": 0})
    monkeypatch.setattr(Products, "content", lambda self: {"objects": "o", "grasps": "g"})  # no catalog on disk
    summary = render_dataset(recipe, tmp_path, ["train"], progress=False,
                             products=Products(tmp_path / "unused", tmp_path / "unused"))
    assert not dead.exists() and live.exists()
    assert summary.stale_removed == 1 and "removed 1 staging folders of dead runs" in summary.line()
