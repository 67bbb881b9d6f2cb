"""Running a recipe: stage products, shards, resumable publishing, Dask execution, progress."""
