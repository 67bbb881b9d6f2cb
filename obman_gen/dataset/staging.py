"""The writer's temporary folders, named after the process that owns them, and removal of stale ones.

A sample is staged in ``<split>/.tmp-<id>-<machine>-<pid>-<start>-<random>`` before it is renamed
into place (see writer.py), where

- ``machine``: 12 hex digits hashing the host name, the kernel boot id and the PID namespace, i.e.
  the set of processes whose pids can be checked from here (another host of a cluster sharing the
  filesystem, a rebooted host or another container has another one);
- ``pid``, ``start``: the owner and its start time (clock ticks since boot, field 22 of
  ``/proc/<pid>/stat``; 0 where there is no /proc), so a reused pid is not taken for the owner.

A folder is stale when its owner is provably dead: same machine, and the pid is gone, is a zombie or
started at another time. Whether the owner of another machine's folder (or of an unparsable name)
lives cannot be checked from here; such a folder is stale only once nothing in it changed for
``max_age`` seconds (a day by default, while a sample is staged in well under a second; generous for
clock skew between hosts). Removal never follows a symlink and only touches ``.tmp-*`` folders
directly inside the split folder, never a published file.
"""
from __future__ import annotations

import functools
import hashlib
import os
import shutil
import socket
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

TMP_PREFIX = ".tmp-"
DEFAULT_MAX_AGE_S = 24 * 3600.0


@dataclass(frozen=True)
class Owner:
    machine: str
    pid: int
    start: int


@functools.lru_cache(maxsize=1)
def machine_id() -> str:
    """Who can check our pids: host name, boot id and PID namespace, hashed to 12 hex digits."""
    parts = [socket.gethostname()]
    try:
        parts.append(Path("/proc/sys/kernel/random/boot_id").read_text().strip())
    except OSError:
        parts.append("")
    try:
        parts.append(os.readlink("/proc/self/ns/pid"))
    except OSError:
        parts.append("")
    return hashlib.sha256("\0".join(parts).encode()).hexdigest()[:12]


def _proc_state(pid: int) -> tuple[str, int] | None:
    """(state letter, start time in clock ticks since boot) of a live or zombie pid; None if no such
    process. Raises OSError when /proc cannot tell (no /proc)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        if not Path("/proc/self/stat").exists():
            raise
        return None
    fields = stat[stat.rindex(")") + 2:].split()  # the command name in parentheses may hold spaces
    return fields[0], int(fields[19])


def process_owner(pid: int | None = None) -> Owner:
    """The owner tag of process ``pid`` (default: this process), which must be running here."""
    pid = os.getpid() if pid is None else pid
    try:
        state = _proc_state(pid)
    except OSError:
        state = None
    return Owner(machine_id(), pid, state[1] if state else 0)


def staging_name(sample_id: int, owner: Owner | None = None) -> str:
    """A fresh temporary folder name for ``sample_id`` owned by ``owner`` (default: this process)."""
    o = owner or process_owner()
    return f"{TMP_PREFIX}{sample_id:08d}-{o.machine}-{o.pid}-{o.start}-{uuid.uuid4().hex[:12]}"


def parse_owner(name: str) -> Owner | None:
    """The owner written into a staging folder name; None for names of another form."""
    parts = name[len(TMP_PREFIX):].split("-")
    if not name.startswith(TMP_PREFIX) or len(parts) != 5:
        return None
    _, machine, pid, start, _ = parts
    if len(machine) != 12 or not pid.isdigit() or not start.isdigit():
        return None
    return Owner(machine, int(pid), int(start))


def owner_alive(owner: Owner) -> bool | None:
    """True or False when provable from here, None when not (another machine, no /proc, no start time)."""
    if owner.machine != machine_id() or owner.start == 0:
        return None
    try:
        state = _proc_state(owner.pid)
    except OSError:
        return None
    return state is not None and state[1] == owner.start and state[0] not in "ZX"


def _last_change(path: Path) -> float:
    """Newest modification time of a folder and its entries (symlinks not followed)."""
    newest = path.lstat().st_mtime
    for entry in os.scandir(path):
        try:
            newest = max(newest, entry.stat(follow_symlinks=False).st_mtime)
        except FileNotFoundError:
            pass
    return newest


def is_stale(path: Path, max_age: float = DEFAULT_MAX_AGE_S, now: float | None = None) -> bool:
    owner = parse_owner(path.name)
    alive = owner_alive(owner) if owner else None
    if alive is not None:
        return not alive
    try:
        return (time.time() if now is None else now) - _last_change(path) > max_age
    except FileNotFoundError:  # removed meanwhile, by its owner or another cleaner
        return False


def remove_stale_tmp_dirs(split_dir, max_age: float = DEFAULT_MAX_AGE_S) -> int:
    """Delete the staging folders of ``split_dir`` whose owner is dead (see the module docstring);
    returns how many were removed. Safe while other processes, here or elsewhere, write there."""
    removed = 0
    try:
        entries = list(os.scandir(split_dir))
    except FileNotFoundError:
        return 0
    for entry in entries:
        if not entry.name.startswith(TMP_PREFIX) or not entry.is_dir(follow_symlinks=False):
            continue
        path = Path(entry.path)
        if is_stale(path, max_age):
            shutil.rmtree(path, ignore_errors=True)
            removed += not path.exists()
    return removed
