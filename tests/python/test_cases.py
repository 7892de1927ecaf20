"""Every public case through the module equals the CLI's answer (same JSON apart from timing)."""
import glob
import json
import os
import subprocess

import numpy as np
import pytest

import zonotrace
from conftest import CASES, strip_timing

CASE_FILES = sorted(glob.glob(os.path.join(CASES, "*.json")))


def test_there_are_cases():
    assert len(CASE_FILES) >= 15


@pytest.mark.parametrize("path", CASE_FILES, ids=[os.path.basename(p)[:-5] for p in CASE_FILES])
def test_case_equals_cli(path, cli, tmp_path):
    out = tmp_path / "cli.json"
    subprocess.run([cli, "intersect", path, "-o", str(out)], check=True)
    with open(out) as f:
        expected = json.load(f)
    a, b, tol = zonotrace.load_case(path)
    r = zonotrace.intersect(a, b, tolerance=tol)
    got = r.to_dict()
    assert strip_timing(got) == strip_timing(expected)
    assert got["stats"]["seconds"] >= 0
    # the same answer from patches built from the case's raw lists (the public constructor)
    with open(path) as f:
        case = json.load(f)
    pa = zonotrace.BezierPatch(degree=tuple(case["a"]["degree"]), points=case["a"]["points"],
                               weights=case["a"].get("weights"), name="a")
    pb = zonotrace.BezierPatch(degree=tuple(case["b"]["degree"]), points=np.array(case["b"]["points"]),
                               weights=None if "weights" not in case["b"] else np.array(case["b"]["weights"]), name="b")
    for mine, theirs in ((pa, a), (pb, b)):  # the same patches as the core's case reader's
        assert mine.degree == theirs.degree and np.array_equal(mine.points, theirs.points)
        assert (mine.weights is None and theirs.weights is None) or np.array_equal(mine.weights, theirs.weights)
    if os.path.basename(path) in ("steinmetz-cylinders.json", "rational-cylinder-vs-bicubic.json"):
        assert strip_timing(zonotrace.intersect(pa, pb, tolerance=tol).to_dict()) == strip_timing(expected)
    # numpy views of the curves are the dict's numbers
    assert r.status == expected["status"]
    assert len(r.curves) == len(expected["curves"])
    for c, e in zip(r.curves, expected["curves"]):
        assert c.points.shape == (len(e["points"]), 3) and c.uv_a.shape == (len(e["uv_a"]), 2)
        assert c.st_b.shape == (len(e["st_b"]), 2)
        assert np.array_equal(c.points, np.array(e["points"]).reshape(-1, 3))
        assert np.array_equal(c.uv_a, np.array(e["uv_a"]).reshape(-1, 2))
        assert np.array_equal(c.st_b, np.array(e["st_b"]).reshape(-1, 2))
        assert c.closed == e["closed"] and c.ends == e["ends"]
        # matched vertices: S_A(uv_a[k]) and S_B(st_b[k]) within the tolerance of points[k]
        for k in range(0, len(c.points), max(1, len(c.points) // 7)):
            assert np.linalg.norm(a.evaluate(*c.uv_a[k]) - c.points[k]) <= tol
            assert np.linalg.norm(b.evaluate(*c.st_b[k]) - c.points[k]) <= tol
    assert r.unresolved == expected.get("unresolved", [])
    assert r.stats["leaves"] == expected["stats"]["leaves"]


def test_write_uses_the_core_writers(tmp_path, cli):
    path = os.path.join(CASES, "steinmetz-cylinders.json")
    a, b, tol = zonotrace.load_case(path)
    r = zonotrace.intersect(a, b, tolerance=tol)
    r.write(tmp_path / "x.json")
    with open(tmp_path / "x.json") as f:
        assert strip_timing(json.load(f)) == strip_timing(r.to_dict())
    r.write(tmp_path / "x.glb", with_surfaces=True)
    subprocess.run([cli, "intersect", path, "-o", str(tmp_path / "cli.glb"), "--with-surfaces"], check=True)
    glb = (tmp_path / "x.glb").read_bytes()
    assert glb[:4] == b"glTF"
    # same scene: the size differs at most by the printed seconds in the asset extras
    assert abs(len(glb) - (tmp_path / "cli.glb").stat().st_size) < 64
    # .vtm: the same blocks as the CLI's, search leaves included (the pieces are named after the file)
    r.write(tmp_path / "x.vtm")
    subprocess.run([cli, "intersect", path, "-o", str(tmp_path / "cli.vtm")], check=True)
    ours = (tmp_path / "x.vtm").read_text().replace("x/x_", "P/P_")
    theirs = (tmp_path / "cli.vtm").read_text().replace("cli/cli_", "P/P_")
    assert "search_leaves" in ours and ours == theirs
    assert len(os.listdir(tmp_path / "x")) == len(os.listdir(tmp_path / "cli")) >= 5
    r.write(tmp_path / "x.vtp")
    assert b"VTKFile" in (tmp_path / "x.vtp").read_bytes()[:200]
    with pytest.raises(ValueError, match="format"):
        r.write(tmp_path / "x.txt")


def test_incomplete_result_lists_unresolved():
    a, b, tol = zonotrace.load_case(os.path.join(CASES, "egg-crate-loops.json"))
    r = zonotrace.intersect(a, b, tolerance=tol, budget=300)
    assert r.status == "incomplete" and not r.complete
    assert r.unresolved and all(len(u["a"]) == 4 and len(u["b"]) == 4 for u in r.unresolved)
    assert r.status_reason


def test_patch_round_trip():
    a, _, _ = zonotrace.load_case(os.path.join(CASES, "rational-cylinder-vs-bicubic.json"))
    d = a.to_dict()
    c = zonotrace.BezierPatch.from_dict(d)
    assert c.degree == a.degree and np.array_equal(c.points, a.points)
    assert (a.weights is None) == (c.weights is None)
    grid = np.array(d["points"]).reshape(a.degree[0] + 1, a.degree[1] + 1, 3)
    e = zonotrace.BezierPatch(a.degree, grid, d.get("weights"))
    assert np.array_equal(e.points, a.points)
    assert np.allclose(e.evaluate(0.3, 0.7), a.evaluate(0.3, 0.7))
