"""zonotrace.cluster on a local Dask cluster started here (a scheduler and two worker processes):
the output equals the single-process job record for record; a failed task is retried; killing a
worker process mid-run still ends with every pair done exactly once; --resume runs only what is missing."""
import io
import os
import signal
import subprocess
import sys
import threading
import time

import pytest
from distributed import Client, LocalCluster

from zonotrace import cluster
from conftest import REPO, SCREW_T, STEP, read_jsonl, strip_timing

SCREW = os.path.join(STEP, "screw.step")
# summary fields that say how the job was split (shard "merged", shards N) or timed
SPLIT = {"shard", "shards"}


@pytest.fixture(scope="module")
def local_cluster():
    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    yield c
    c.close()


def same_as_single(lines, single):
    assert "job" in lines[0] and "summary" in lines[-1]
    assert [strip_timing(r) for r in lines[1:-1]] == [strip_timing(r) for r in single[1:-1]]
    head = {k: v for k, v in lines[0]["job"].items() if k != "shard"}
    assert head == {k: v for k, v in single[0]["job"].items() if k != "shard"}
    got = {k: v for k, v in strip_timing(lines[-1]["summary"]).items() if k not in SPLIT}
    want = {k: v for k, v in strip_timing(single[-1]["summary"]).items() if k not in SPLIT}
    assert got == want
    keys = [(r["face_a"], r["face_b"]) for r in lines[1:-1]]
    assert len(keys) == len(set(keys)) == lines[-1]["summary"]["candidate_face_pairs"]


def test_cluster_equals_single_process_and_retries(local_cluster, screw_single, tmp_path):
    out = tmp_path / "c.jsonl"
    err = io.StringIO()
    marks = tmp_path / "marks"
    marks.mkdir()
    rc = cluster.run(SCREW, None, transform_b=SCREW_T, output=str(out), address=local_cluster.scheduler_address,
                     shards=6, err=err, _test={"_test_fail_once": str(marks), "_test_fail_shards": [1, 4]})
    assert rc == 0, err.getvalue()
    same_as_single(read_jsonl(out), screw_single)
    assert sorted(os.listdir(marks)) == ["failed-1", "failed-4"]  # both failed once and were retried
    progress = err.getvalue().splitlines()
    assert progress[-1].startswith("zonotrace.cluster: 6/6 shards, 24 pairs")
    # resume: drop one part; only that shard runs again
    parts = sorted(p for p in os.listdir(str(out) + ".parts") if p.startswith("shard-"))
    assert len(parts) == 6
    os.remove(os.path.join(str(out) + ".parts", parts[2]))
    err2 = io.StringIO()
    rc = cluster.run(SCREW, None, transform_b=SCREW_T, output=str(out), address=local_cluster.scheduler_address,
                     shards=6, resume=True, err=err2)
    assert rc == 0
    assert sum("(resumed)" in line for line in err2.getvalue().splitlines()) == 5
    same_as_single(read_jsonl(out), screw_single)
    # a resume of another job is refused
    err3 = io.StringIO()
    assert cluster.run(SCREW, None, output=str(out), address=local_cluster.scheduler_address, shards=6,
                       resume=True, err=err3) == 1
    assert "cannot resume" in err3.getvalue()


def test_killed_worker(local_cluster, screw_single, tmp_path):
    out = tmp_path / "k.jsonl"
    parts = str(out) + ".parts"
    result = {}

    def job():
        result["rc"] = cluster.run(SCREW, None, transform_b=SCREW_T, output=str(out),
                                   address=local_cluster.scheduler_address, shards=8, err=io.StringIO(),
                                   _test={"_test_delay": 0.8})

    th = threading.Thread(target=job)
    th.start()
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (
            os.path.isdir(parts) and any(p.startswith("shard-") for p in os.listdir(parts))):
        time.sleep(0.05)
    with Client(local_cluster.scheduler_address) as c:
        pids = c.run(os.getpid)
        processing = c.processing()
    assert len(pids) == 2
    # kill a worker that holds a task (both do: 8 tasks of 0.8 s on 2 workers)
    victim = next((w for w, tasks in processing.items() if tasks), next(iter(pids)))
    os.kill(pids[victim], signal.SIGKILL)
    th.join(120)
    assert not th.is_alive()
    assert result["rc"] == 0
    with Client(local_cluster.scheduler_address) as c:  # the nanny restarted the killed worker: a new process
        assert pids[victim] not in c.run(os.getpid).values()
    same_as_single(read_jsonl(out), screw_single)
    assert len([p for p in os.listdir(parts) if p.startswith("shard-")]) == 8


def test_command_line(screw_single, tmp_path):
    """python -m zonotrace.cluster with its own LocalCluster of 2 workers."""
    out = tmp_path / "cli.jsonl"
    p = subprocess.run([sys.executable, "-m", "zonotrace.cluster", "batch", SCREW, "--transform-b",
                        ",".join(map(repr, SCREW_T)), "-o", str(out), "--workers", "2", "--progress", "json"],
                       capture_output=True, text=True, timeout=300, cwd=REPO)
    assert p.returncode == 0, p.stderr
    same_as_single(read_jsonl(out), screw_single)
    assert '"shards_done": 8' in p.stderr
