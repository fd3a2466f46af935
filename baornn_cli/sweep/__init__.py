"""Parameter sweeps: a grid x seeds of recorded runs on a process pool or a Dask cluster."""
