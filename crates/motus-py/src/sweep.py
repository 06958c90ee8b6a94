"""Sweeps from Python: the same runs as `motus sweep`, on this machine or on a Dask cluster.

    import motus.sweep
    table = motus.sweep.run("examples/sweeps/reach_gains.toml")                  # all cores
    from dask.distributed import Client
    table = motus.sweep.run("examples/sweeps/reach_gains.toml", client=Client(...))  # a cluster

Each Dask task runs one run of the design (`motus.sweep_task`) and leaves its record in its
run folder (on a file system the workers share); the records are then collected into
runs.csv and sweep.sqlite, as `motus sweep --collect` does. dask-jobqueue carries the same
client to Slurm or PBS.
"""
import motus as _motus


def run(sweep, client=None, threads=0):
    """Runs the sweep file `sweep`; returns {"runs": [record, ...], "csv": path, "sqlite": path}."""
    if client is None:
        return _motus.sweep_local(str(sweep), threads)
    n = _motus.sweep_size(str(sweep))
    futures = client.map(_motus.sweep_task, [str(sweep)] * n, list(range(n)), pure=False)
    client.gather(futures)
    return _motus.sweep_collect(str(sweep))
