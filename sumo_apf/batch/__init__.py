"""Many episodes: sweeps over a grid x seeds, their executors (process pool, Dask), the bench."""
