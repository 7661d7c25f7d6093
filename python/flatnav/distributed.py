"""Campaigns in shards on a Dask cluster (dask.distributed, Debian's python3-distributed).

Each shard runs in a worker through the flatnav module and comes back as text; the merge is the
campaign's summary, the same as `flatnav campaign` on the same seed run at once (but for the
wall-clock figures, flatnav.campaign_timing_keys()). On one machine:

    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        report = flatnav.distributed.run_campaign(client, shards=4, trips=100, maps=["depot.yaml"])

A cluster's scheduler address works the same (Client("tcp://scheduler:8786")); every worker needs
the flatnav package and the map files at the same paths. Without Dask, a Slurm job array runs
`flatnav campaign --shard $SLURM_ARRAY_TASK_ID/N` per task and `flatnav campaign --merge` at the
end (docs/python.md).
"""

from typing import Any, Dict, Optional, Sequence

from . import _flatnav


def run_shard(spec: Dict[str, Any], shard: Sequence[int], threads: int = 1) -> str:
    """One shard, as a worker runs it: flatnav.campaign_shard of the spec's keyword arguments."""
    return _flatnav.campaign_shard(shard=tuple(shard), threads=threads, **spec)


def run_campaign(client: Any, shards: int, *, trips: int, maps: Sequence[str], seed: int = 7,
                 controllers: Sequence[str] = ("cascaded",), rooms: int = 1, robot: str = "",
                 threads_per_shard: int = 1, timeout_s: Optional[float] = None) -> Dict[str, Any]:
    """Runs the campaign as `shards` shards on the client's workers and merges them (the report of
    flatnav.merge_campaign)."""
    if shards < 1:
        raise _flatnav.InputError("shards: must be 1 or more")
    spec = dict(trips=trips, seed=seed, controllers=list(controllers), maps=list(maps), rooms=rooms, robot=robot)
    # A module-level Python function: workers import it by name (the C++ one cannot be pickled).
    futures = client.map(run_shard, [spec] * shards, [(k, shards) for k in range(1, shards + 1)],
                         [threads_per_shard] * shards, pure=False)
    texts = client.gather(futures) if timeout_s is None else [f.result(timeout=timeout_s) for f in futures]
    return _flatnav.merge_campaign(texts)
