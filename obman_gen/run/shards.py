"""Which sample indices a shard owns.

Shard ``i/n`` (0-based) owns the indices ``j`` of each split with ``j % n == i``: interleaved, so
every shard gets a fair share of every split and a partial run covers the index range evenly.
A sample's seed depends only on (recipe seed, split, index), so shards can run anywhere, in any
order, any number of times.
"""

from __future__ import annotations

from obman_gen.errors import ObmanError


def parse_shard(text: str | None) -> tuple[int, int]:
    """``"3/100"`` -> (3, 100); None -> (0, 1)."""
    if text is None:
        return 0, 1
    try:
        i_text, n_text = text.split("/")
        i, n = int(i_text), int(n_text)
    except ValueError:
        raise ObmanError(f"--shard {text}: give I/N with integers, e.g. --shard 3/100 (0 <= I < N)") from None
    if n < 1 or not 0 <= i < n:
        raise ObmanError(f"--shard {text}: need N >= 1 and 0 <= I < N")
    return i, n


def shard_indices(size: int, shard: int, num_shards: int) -> list[int]:
    return list(range(shard, size, num_shards))


def chunks(items: list, size: int) -> list[list]:
    """Consecutive pieces of ``items`` of at most ``size`` (the unit of work given to a worker)."""
    return [items[k : k + size] for k in range(0, len(items), size)]
