"""`zonotrace batch ... -o section.step` read back by CadQuery (the OCP wheel's OpenCASCADE 7.9, not the
7.6 the core links and writes with): screw.step against its moved copy, the section file's edges are
the summary's, in the order of the summary's wires, and each edge lies on its piece's polyline in the
records both ways (dense samples of the edge within 2 tol of the polyline; polyline vertices within
2 tol of the edge)."""
import json
import os
import subprocess

import numpy as np
import pytest

import cadquery as cq  # noqa: E402  (a dependency of the suite: scripts/setup installs it)
from OCP.BRep import BRep_Tool  # noqa: E402
from OCP.BRepAdaptor import BRepAdaptor_Curve  # noqa: E402
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve  # noqa: E402
from OCP.gp import gp_Pnt  # noqa: E402

from conftest import SCREW_T, STEP, read_jsonl

TOL = 1e-6


def polyline_distance(pts, q):
    """Distances of the points q (m x 3) to the polyline pts (n x 3)."""
    a, b = pts[:-1], pts[1:]
    ab = b - a
    l2 = np.maximum((ab * ab).sum(axis=1), 1e-300)
    t = np.clip(((q[:, None, :] - a[None]) * ab[None]).sum(axis=2) / l2[None], 0, 1)
    foot = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(q[:, None, :] - foot, axis=2).min(axis=1)


@pytest.fixture(scope="module")
def section(cli, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("section") / "screw_section.step")
    run = subprocess.run([cli, "batch", os.path.join(STEP, "screw.step"), "--transform-b", ",".join(map(repr, SCREW_T)),
                          "--progress", "none", "-o", out], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    lines = read_jsonl(out + ".jsonl")
    return out, lines[1:-1], lines[-1]["summary"]


def test_cadquery_reads_the_section_edges(section):
    path, records, summary = section
    wires, info = summary["wires"], summary["section_file"]
    assert "error" not in info
    curves = {(r["face_a"], r["face_b"]): r["curves"] for r in records}
    pieces = [p for w in wires["wires"] for p in w["pieces"]]
    assert len(pieces) == sum(len(c) for c in curves.values()) == info["edges"]
    assert wires["count"] < len(pieces)  # joined across face pairs
    shape = cq.importers.importStep(path)
    edges = shape.edges().vals()
    assert len(edges) == info["edges"]
    for k, (p, e) in enumerate(zip(pieces, edges)):
        pts = np.array(curves[(p["face_a"], p["face_b"])][p["curve"]]["points"])
        c = BRepAdaptor_Curve(e.wrapped)
        f, l = c.FirstParameter(), c.LastParameter()
        samples = np.array([[c.Value(float(t)).X(), c.Value(float(t)).Y(), c.Value(float(t)).Z()]
                            for t in np.linspace(f, l, 200)])
        assert polyline_distance(pts, samples).max() <= 2 * TOL, k
        proj = GeomAPI_ProjectPointOnCurve()
        proj.Init(BRep_Tool.Curve_s(e.wrapped, 0.0, 0.0), f, l)
        for q in pts[:: max(1, len(pts) // 20)]:
            proj.Perform(gp_Pnt(*q))
            assert proj.NbPoints() > 0 and proj.LowerDistance() <= 2 * TOL, (k, q)
