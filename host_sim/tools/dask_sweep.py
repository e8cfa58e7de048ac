#!/usr/bin/python3
"""A formation-batch study spread over a Dask cluster, shard by shard.

Each task runs `formation-batch ... --shard I/N` on a worker (the binary and the scenario
files must be at the same paths there: a shared file system, or the same checkout on
every machine) and returns its JSON lines; the client writes them in shard order, which
is byte for byte the output of the whole study in one process (formation-batch --shard).
The scheduling is Dask's (Debian's python3-distributed); nothing here schedules.

  host_sim/tools/dask_sweep.py --shards 8 --out study.jsonl -- \\
      host_sim/experiments/table1-case4.toml --runs 100 --max-duration 30
  host_sim/tools/dask_sweep.py --scheduler tcp://head:8786 --shards 64 ...   # a running cluster
  (start one with `dask-scheduler` on the head node and `dask-worker tcp://head:8786` on
   each machine; both come with python3-distributed)

Without --scheduler a LocalCluster of --workers processes is started on this machine.
Exit status: that of the first failing shard (its stderr is printed), else 0.
"""
import argparse
import os
import subprocess
import sys


def run_shard(batch, args, index, count):
    """One shard on a worker: (exit status, stdout, stderr)."""
    cmd = [batch, *args, "--quiet", "--threads", "1", "--shard", f"{index}/{count}"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--batch", default=os.path.join(here, "..", "..", "build", "host", "host_sim", "batch",
                                                    "formation-batch"),
                    help="the formation-batch binary (default: the host build's)")
    ap.add_argument("--shards", type=int, default=8, help="number of shards (tasks)")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster here)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    ap.add_argument("--out", help="merged JSON-lines output (default: stdout)")
    ap.add_argument("batch_args", nargs=argparse.REMAINDER,
                    help="-- then formation-batch's scenarios and options (not --shard, --out, --threads)")
    a = ap.parse_args()
    args = a.batch_args[1:] if a.batch_args[:1] == ["--"] else a.batch_args
    if not args or a.shards < 1:
        ap.error("give at least one scenario after --, and --shards >= 1")
    for bad in ("--shard", "--out", "--threads", "--bench"):
        if bad in args:
            ap.error(f"{bad} is set by this tool")
    batch = os.path.abspath(a.batch)

    from dask.distributed import Client, LocalCluster  # Debian: python3-distributed

    cluster = None
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = [client.submit(run_shard, batch, args, i, a.shards, pure=False) for i in range(a.shards)]
        results = client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    for i, (rc, _, err) in enumerate(results):
        if rc != 0:
            sys.stderr.write(f"dask_sweep: shard {i}/{a.shards} failed (exit {rc}):\n{err}")
            return rc
    out = open(a.out, "w") if a.out else sys.stdout
    for _, text, _ in results:
        out.write(text)
    out.flush()
    if a.out:
        out.close()
    lines = sum(t.count("\n") for _, t, _ in results)
    sys.stderr.write(f"dask_sweep: {a.shards} shards, {lines} runs merged\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
