"""The batch job on a Dask distributed cluster: ``python -m zonotrace.cluster batch A.step [B.step] ...``.

Tasks are shards of the job's candidate face pairs (``zonotrace.batch(..., shard=(i, n))``, the
CLI's ``--shard i/n``: pair k goes to shard k mod n, so every shard gets a mix of cheap and costly
pairs). Each finished shard's JSON Lines (header, records, summary) is streamed back to the client
and written at once to ``OUT.jsonl.parts/shard-I-of-N.jsonl`` (via a temporary file and a rename: a
part exists only whole); when all are there the core's own merge (``zonotrace merge``) joins them
into ``OUT.jsonl``: the single-process job's records in the same order, one summary.

* Failures: a task that raises (or whose worker process dies) is retried, up to ``retries`` times,
  by Dask; a shard is written once however often it ran, and the merge refuses a face pair twice.
* Resumable: with ``--resume`` the parts already on disk (of the same job: ``job.json`` in the
  parts folder) are kept and only the missing shards are run.
* Progress: one line per finished shard on stderr (``--progress json``: JSON objects).
* The models are read by the workers from their paths: on a multi-machine cluster the paths must
  be on a file system every worker sees (Kubernetes: a shared volume, docker/k8s/).

Why Dask and not Ray: the tasks are coarse (a shard is seconds to minutes of C++), independent and
return text, which is what Dask's scheduler does with two pure-Python packages (dask, distributed:
24 MB installed; a LocalCluster of 2 workers starts in 0.84 s here); Ray 2.60's wheel is 79 MB
(193 MB installed) with a raylet and an object store we would not use. docs/python.md.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from typing import Any, Dict, List, Optional, Sequence, TextIO

__all__ = ["run_shard", "run", "main"]


def _job_spec(model_a: str, model_b: Optional[str], transform_b: Optional[Sequence[float]], tolerance: float,
              budget: int, pair_time_limit: float, engine: str, allow_partial: bool, threads: int) -> Dict[str, Any]:
    return dict(model_a=os.path.abspath(model_a), model_b=None if not model_b else os.path.abspath(model_b),
                transform_b=None if transform_b is None else [float(x) for x in transform_b],
                tolerance=float(tolerance), budget=int(budget), pair_time_limit=float(pair_time_limit),
                engine=engine, allow_partial=bool(allow_partial), threads=int(threads))


def run_shard(spec: Dict[str, Any], index: int, count: int) -> str:
    """One task: shard ``index`` of ``count`` of the job ``spec`` through the module; returns the
    shard's JSON Lines text (header, records, summary). Raises on a fatal error or a stop, so the
    scheduler retries it. (``spec["_test_fail_once"]``: a folder; the first run of each shard listed in
    ``spec["_test_fail_shards"]`` raises there, to test the retry. ``spec["_test_delay"]``: seconds to
    sleep first.)"""
    import zonotrace
    if spec.get("_test_delay"):
        time.sleep(float(spec["_test_delay"]))
    marker_dir = spec.get("_test_fail_once")
    if marker_dir and index in spec.get("_test_fail_shards", []):
        marker = os.path.join(marker_dir, f"failed-{index}")
        if not os.path.exists(marker):
            open(marker, "w").close()
            raise RuntimeError(f"injected failure of shard {index} (test)")
    with tempfile.TemporaryDirectory(prefix="zonotrace-shard-") as tmp:
        out = os.path.join(tmp, "shard.jsonl")
        run = zonotrace.batch(spec["model_a"], spec["model_b"], transform_b=spec["transform_b"],
                              tolerance=spec["tolerance"], budget=spec["budget"],
                              pair_time_limit=spec["pair_time_limit"], threads=spec["threads"],
                              shard=(index, count), output=out, engine=spec["engine"],
                              allow_partial=spec["allow_partial"])
        for _ in run:
            pass
        if run.exit_status not in (0, 2) or run.summary is None or run.summary.get("stopped"):
            raise RuntimeError(f"shard {index}/{count} did not finish (exit {run.exit_status}): {run.log.strip()}")
        with open(out, encoding="utf-8") as f:
            return f.read()


def _part_name(index: int, count: int) -> str:
    return f"shard-{index:05d}-of-{count:05d}.jsonl"


def _part_done(path: str) -> bool:
    """A part is kept only whole (rename), and a whole part ends with its summary."""
    try:
        with open(path, "rb") as f:
            lines = f.read().splitlines()
        return bool(lines) and b'"summary"' in lines[-1] and "summary" in json.loads(lines[-1])
    except (OSError, ValueError):
        return False


class _Progress:
    def __init__(self, mode: str, err: TextIO, shards: int, workers: int) -> None:
        self.mode, self.err, self.shards, self.workers = mode, err, shards, workers
        self.t0 = time.monotonic()
        self.done_shards = 0
        self.pairs = 0

    def shard(self, index: int, pairs: int, resumed: bool = False) -> None:
        self.done_shards += 1
        self.pairs += pairs
        dt = max(time.monotonic() - self.t0, 1e-9)
        rate = self.pairs / dt
        if self.mode == "none":
            return
        if self.mode == "json":
            self.err.write(json.dumps({"shards_done": self.done_shards, "shards": self.shards, "shard": index,
                                       "pairs_done": self.pairs, "seconds": round(dt, 3),
                                       "pairs_per_second": round(rate, 3), "resumed": resumed}) + "\n")
        else:
            self.err.write(f"zonotrace.cluster: {self.done_shards}/{self.shards} shards, {self.pairs} pairs, "
                           f"{dt:.1f} s, {rate:.2f} pairs/s{' (resumed)' if resumed else ''}\n")
        self.err.flush()


def _count_records(text: str) -> int:
    # face-pair records; the summary names face pairs too (its "wires"), the header does not
    return sum(1 for line in text.splitlines()
               if line.startswith('{"') and not line.startswith(('{"summary"', '{"job"')) and '"face_a"' in line)


def run(model_a: str, model_b: Optional[str] = None, *, output: str, workers: int = 2, address: Optional[str] = None,
        shards: Optional[int] = None, transform_b: Optional[Sequence[float]] = None, tolerance: float = 1e-6,
        budget: int = 4_000_000, pair_time_limit: float = 10.0, engine: str = "zonotrace",
        allow_partial: bool = False, resume: bool = False, retries: int = 3, progress: str = "text",
        threads_per_task: int = 1, err: TextIO = sys.stderr, _test: Optional[Dict[str, Any]] = None) -> int:
    """Runs the job on the cluster at ``address`` (a scheduler, e.g. ``tcp://host:8786``), or on a
    LocalCluster of ``workers`` worker processes (one thread each) when None. ``shards``: number of
    tasks (default 4 × workers). Returns the exit status of the merge (as the CLI's: 0 every pair
    complete, 2 some pair incomplete or a face not converted, 1 an error)."""
    from distributed import Client, LocalCluster, as_completed

    import zonotrace
    from zonotrace import _zonotrace as _core

    if workers < 1:
        raise ValueError(f"workers: expected an integer >= 1, got {workers!r}")
    nshards = shards if shards is not None else 4 * workers
    if nshards < 1:
        raise ValueError(f"shards: expected an integer >= 1, got {shards!r}")
    for field, path in (("model_a", model_a), ("model_b", model_b)):
        if path and not os.path.exists(path):
            raise ValueError(f"{field}: no such file: {path}")
    spec = _job_spec(model_a, model_b, transform_b, tolerance, budget, pair_time_limit, engine, allow_partial,
                     threads_per_task)
    output = os.path.abspath(output)
    parts = output + ".parts"
    os.makedirs(parts, exist_ok=True)
    job_file = os.path.join(parts, "job.json")
    job = dict(spec, shards=nshards)
    if resume and os.path.exists(job_file):
        with open(job_file, encoding="utf-8") as f:
            old = json.load(f)
        for k, v in job.items():
            if old.get(k) != v:
                err.write(f"zonotrace.cluster: error: cannot resume: {parts} was made with {k} = {json.dumps(old.get(k))}, "
                          f"this job has {json.dumps(v)}\n")
                return 1
    else:
        for name in os.listdir(parts):
            if name.startswith("shard-") and name.endswith(".jsonl"):
                os.remove(os.path.join(parts, name))
        with open(job_file, "w", encoding="utf-8") as f:
            json.dump(job, f)
    task_spec = dict(spec, **(_test or {}))
    paths = [os.path.join(parts, _part_name(i, nshards)) for i in range(nshards)]
    todo = [i for i in range(nshards) if not (resume and _part_done(paths[i]))]

    cluster = None
    if address is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(address)
    prog = _Progress(progress, err, nshards, workers)
    try:
        for i in range(nshards):
            if i not in todo:
                with open(paths[i], encoding="utf-8") as f:
                    prog.shard(i, _count_records(f.read()), resumed=True)
        futures = {client.submit(run_shard, task_spec, i, nshards, retries=retries, pure=False,
                                 key=f"zonotrace-shard-{i}-of-{nshards}-{os.getpid()}-{time.time_ns()}"): i
                   for i in todo}
        written = set()
        for fut in as_completed(list(futures)):
            i = futures[fut]
            text = fut.result()  # raises once the retries are used up
            if i in written:
                continue
            tmp = paths[i] + ".tmp"
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, paths[i])
            written.add(i)
            prog.shard(i, _count_records(text))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    rc, log = _core.merge_shards(paths, output)
    if log:
        err.write(log)
    return rc


def main(argv: Optional[List[str]] = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m zonotrace.cluster",
                                description="zonotrace batch jobs on a Dask distributed cluster (docs/python.md).")
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("batch", help="the batch job of `zonotrace batch`, one task per shard of the face pairs")
    b.add_argument("models", nargs="+", metavar="MODEL", help="A [B] (STEP, .obj/.off)")
    b.add_argument("-o", "--output", required=True, help="OUT.jsonl (parts in OUT.jsonl.parts/)")
    b.add_argument("--workers", type=int, default=2, help="worker processes of the LocalCluster (default 2)")
    b.add_argument("--address", default=None, help="a running scheduler (tcp://host:8786) instead of a LocalCluster")
    b.add_argument("--shards", type=int, default=None, help="tasks (default 4 x workers)")
    b.add_argument("--transform-b", default=None, help="12 comma-separated numbers, 3x4 row-major [R|t], applied to B")
    b.add_argument("--tolerance", type=float, default=1e-6)
    b.add_argument("--budget", type=int, default=4_000_000, help="work budget per face pair")
    b.add_argument("--pair-time-limit", type=float, default=10.0, help="seconds per face pair (0: none)")
    b.add_argument("--engine", choices=["zonotrace", "occt"], default="zonotrace")
    b.add_argument("--allow-partial", action="store_true")
    b.add_argument("--resume", action="store_true", help="keep the finished shards in OUT.jsonl.parts/")
    b.add_argument("--retries", type=int, default=3, help="retries of a failed task (default 3)")
    b.add_argument("--threads-per-task", type=int, default=1, help="core threads per task (default 1)")
    b.add_argument("--progress", choices=["text", "json", "none"], default="text")
    a = p.parse_args(argv)
    if len(a.models) > 2:
        p.error("batch takes one or two models")
    transform = None
    if a.transform_b is not None:
        try:
            transform = [float(x) for x in a.transform_b.split(",")]
        except ValueError:
            p.error("--transform-b: twelve comma-separated numbers")
        if len(transform) != 12:
            p.error("--transform-b: twelve comma-separated numbers")
    try:
        return run(a.models[0], a.models[1] if len(a.models) > 1 else None, output=a.output, workers=a.workers,
                   address=a.address, shards=a.shards, transform_b=transform, tolerance=a.tolerance, budget=a.budget,
                   pair_time_limit=a.pair_time_limit, engine=a.engine, allow_partial=a.allow_partial,
                   resume=a.resume, retries=a.retries, progress=a.progress, threads_per_task=a.threads_per_task)
    except ValueError as e:
        sys.stderr.write(f"zonotrace.cluster: error: {e}\n")
        return 1
