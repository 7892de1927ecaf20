"""pytest suite of the Python package (issue 16): run by ctest as Python.Suite (tests/python/CMakeLists.txt
is not needed: the test is added in tests/CMakeLists.txt) or by hand:
    .venv/bin/python -m pytest tests/python
The CLI answers come from ZT_CLI (default build/zonotrace)."""
import json
import os
import subprocess

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CASES = os.path.join(REPO, "tests", "cases")
STEP = os.path.join(REPO, "tests", "data", "step")
CLI = os.environ.get("ZT_CLI", os.path.join(REPO, "build", "zonotrace"))
# screw.step against a copy rotated 20 deg about (0.3,0.2,1) and moved by (2.1,1.3,3.7) (the README's picture)
SCREW_T = [0.9444958633781813, -0.3185433245058237, 0.08035990588771037, 2.1, 0.32494764796218734,
           0.9418273952713629, -0.08584977344292881, 1.3, -0.04833828860589183, 0.1071975182974745,
           0.9930619829222727, 3.7]
# Fields that are wall-clock measurements, not answers.
TIMING = {"seconds", "spline_seconds", "pair_seconds", "peak_rss_mb"}


def strip_timing(x):
    if isinstance(x, dict):
        return {k: strip_timing(v) for k, v in x.items() if k not in TIMING}
    if isinstance(x, list):
        return [strip_timing(v) for v in x]
    return x


def read_jsonl(path):
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


@pytest.fixture(scope="session")
def cli():
    if not os.access(CLI, os.X_OK):
        pytest.fail(f"the CLI {CLI} is not built (scripts/setup builds it; or set ZT_CLI)")
    return CLI


@pytest.fixture(scope="session")
def screw_single(cli, tmp_path_factory):
    """The single-process CLI job on screw.step against its moved copy: its JSONL lines."""
    out = tmp_path_factory.mktemp("screw") / "single.jsonl"
    subprocess.run([cli, "batch", os.path.join(STEP, "screw.step"), "--transform-b", ",".join(map(repr, SCREW_T)),
                    "-o", str(out), "--progress", "none"], check=True)
    return read_jsonl(out)
