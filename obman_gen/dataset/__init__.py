"""ObMan-format datasets: the writer, and the reader, checks, statistics and previews users run."""

from obman_gen.dataset.reader import ObManDataset

__all__ = ["ObManDataset"]
