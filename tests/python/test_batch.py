"""batch() yields the CLI's JSON Lines records; Ctrl-C stops it; the GIL is released."""
import os
import signal
import subprocess
import threading
import time

import pytest

import zonotrace
from conftest import CASES, SCREW_T, STEP, read_jsonl, strip_timing

SCREW = os.path.join(STEP, "screw.step")


def test_batch_equals_cli(screw_single):
    run = zonotrace.batch(zonotrace.Model.from_step(SCREW), transform_b=SCREW_T)
    records = list(run)
    expected = screw_single
    assert "job" in expected[0] and "summary" in expected[-1]
    assert len(records) == len(expected) - 2 == 24
    assert [strip_timing(r) for r in records] == [strip_timing(r) for r in expected[1:-1]]
    assert run.header == expected[0]["job"]
    assert strip_timing(run.summary) == strip_timing(expected[-1]["summary"])
    assert run.exit_status == 0 and run.summary["curves"] == 19


def test_batch_shards_and_resume(tmp_path, screw_single):
    expected = [strip_timing(r) for r in screw_single[1:-1]]
    parts = [list(zonotrace.batch(SCREW, transform_b=SCREW_T, shard=(i, 3), threads=1)) for i in range(3)]
    assert sorted((strip_timing(r) for p in parts for r in p), key=lambda r: (r["face_a"], r["face_b"])) == expected
    # a stopped run, resumed, ends with every pair once
    out = tmp_path / "out.jsonl"
    run = zonotrace.batch(SCREW, transform_b=SCREW_T, output=out, threads=1)
    it = iter(run)
    first = [next(it) for _ in range(3)]
    it.close()  # breaking off the iteration stops the job cleanly
    lines = read_jsonl(out)
    assert lines[-1]["summary"]["stopped"] is True
    assert [strip_timing(r) for r in first] == expected[:3]
    resumed = zonotrace.batch(SCREW, transform_b=SCREW_T, output=out, resume=True)
    assert [strip_timing(r) for r in resumed] == expected
    assert resumed.summary["resumed_pairs"] >= 3 and resumed.summary["stopped"] is False


def test_batch_scene_output(tmp_path, screw_single):
    """output=OUT.glb: the records in OUT.glb.jsonl (and yielded), the faces and curves in OUT.glb."""
    out = tmp_path / "s.glb"
    run = zonotrace.batch(SCREW, transform_b=SCREW_T, output=out)
    records = list(run)
    assert [strip_timing(r) for r in records] == [strip_timing(r) for r in screw_single[1:-1]]
    assert out.read_bytes()[:4] == b"glTF" and out.stat().st_size > 10000
    assert len(read_jsonl(str(out) + ".jsonl")) == 26


def test_batch_fatal_error_raises(tmp_path):
    out = tmp_path / "x.jsonl"
    out.write_text('{"job": {"model_a": "other"}}\n')
    with pytest.raises(RuntimeError, match="cannot resume"):
        list(zonotrace.batch(SCREW, output=out, resume=True))


def _hard():
    a, b, _ = zonotrace.load_case(os.path.join(CASES, "high-degree-9x9-vs-7x7.json"))
    return a, b


def test_keyboard_interrupt_cancels_intersect():
    a, b = _hard()
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        zonotrace.intersect(a, b, tolerance=1e-10, budget=10**9)  # about 10 s uninterrupted
    assert time.monotonic() - t0 < 3.0
    # and the module still works afterwards
    assert zonotrace.intersect(a, b).complete


def test_gil_released_during_intersect():
    a, b = _hard()
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    th = threading.Thread(target=count)
    th.start()
    t0 = time.monotonic()
    r = zonotrace.intersect(a, b, tolerance=1e-10, timeout=1.0)
    t1 = time.monotonic()
    done.set()
    th.join()
    assert r.status == "incomplete" and "time limit" in r.status_reason
    during = [t for t in ticks if t0 < t < t1]
    assert t1 - t0 >= 0.9 and len(during) > 20  # the other thread ran while the core worked


def test_keyboard_interrupt_stops_batch(tmp_path):
    out = tmp_path / "lr.jsonl"
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    run = zonotrace.batch(os.path.join(STEP, "linkrods.step"), output=out, threads=2)  # about 2 min in full
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        for _ in run:
            pass
    assert time.monotonic() - t0 < 12  # a running face pair stops at its next check
    summary = read_jsonl(out)[-1]["summary"]
    assert summary["stopped"] is True and summary["pairs_not_done"] > 0
