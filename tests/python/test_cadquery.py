"""A CadQuery model end to end: a filleted box against a tilted cylinder, through Model.from_ocp and
batch(), checked against OpenCASCADE's own BRepAlgoAPI_Section on the same shapes (the OCP wheel's
OCCT, not the one the core links): every vertex of ours lies on both faces' surfaces and on the
Section's edges, and every sampled point of the Section's edges lies near
our curves."""
import numpy as np
import pytest

import zonotrace

import cadquery as cq  # noqa: E402  (a dependency of the suite: scripts/setup installs it)
from OCP.BRep import BRep_Tool  # noqa: E402
from OCP.BRepAdaptor import BRepAdaptor_Curve  # noqa: E402
from OCP.BRepAlgoAPI import BRepAlgoAPI_Section  # noqa: E402
from OCP.BRepTools import BRepTools  # noqa: E402
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve, GeomAPI_ProjectPointOnSurf  # noqa: E402
from OCP.gp import gp_Pnt  # noqa: E402
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE  # noqa: E402
from OCP.TopExp import TopExp_Explorer  # noqa: E402
from OCP.TopoDS import TopoDS  # noqa: E402

TOL = 1e-6


@pytest.fixture(scope="module")
def shapes():
    box = cq.Workplane("XY").box(20, 20, 20).edges().fillet(3)
    cyl = cq.Workplane("XY").cylinder(40, 5).rotate((0, 0, 0), (1, 2, 0), 35).translate((2, 1, 0))
    return box, cyl


@pytest.fixture(scope="module")
def ours(shapes):
    box, cyl = shapes
    a, b = zonotrace.Model.from_ocp(box), zonotrace.Model.from_ocp(cyl)
    assert a.face_count == 26 and a.converted_face_count == 26
    assert b.face_count == 3 and b.converted_face_count == 3
    run = zonotrace.batch(a, b, tolerance=TOL, threads=2)
    records = run.run()
    assert run.exit_status == 0, run.log
    assert run.summary["complete"] == len(records) == run.summary["candidate_face_pairs"]
    curves = [np.array(c["points"]) for r in records for c in r["curves"]]
    assert len(curves) >= 8
    return records, curves


def section_edges(box, cyl):
    sec = BRepAlgoAPI_Section(box.val().wrapped, cyl.val().wrapped)
    sec.Build()
    assert sec.IsDone()
    edges = []
    ex = TopExp_Explorer(sec.Shape(), TopAbs_EDGE)
    while ex.More():
        edges.append(TopoDS.Edge_s(ex.Current()))
        ex.Next()
    return sec.Shape(), edges


def _faces(shape):
    out = []
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        out.append(TopoDS.Face_s(ex.Current()))
        ex.Next()
    return out


def test_vertices_on_both_surfaces_and_the_section(shapes, ours):
    """Every vertex of ours: within TOL of both faces' surfaces (OCP's projection; the records' face
    numbers are TopExp_Explorer order, which the STEP hand-over keeps) and on the Section's edges
    (within TOL plus three times the edges' own approximation tolerance: OCCT's edge tolerance is an
    estimate, here its approximated curves are up to 1.13 x it from points that lie within 1e-6 of
    both surfaces; the bound, ~1.4e-4 on a 20 mm part, still catches any vertex off the curves)."""
    box, cyl = shapes
    _, edges = section_edges(box, cyl)
    assert len(edges) >= 4
    fa, fb = _faces(box.val().wrapped), _faces(cyl.val().wrapped)
    assert len(fa) == 26 and len(fb) == 3
    curves, samples, owner = [], [], []
    for k, e in enumerate(edges):
        c = BRepAdaptor_Curve(e)
        f, l = c.FirstParameter(), c.LastParameter()
        curves.append(GeomAPI_ProjectPointOnCurve())
        curves[-1].Init(BRep_Tool.Curve_s(e, 0.0, 0.0), f, l)
        for t in np.linspace(f, l, 400):
            p = c.Value(float(t))
            samples.append((p.X(), p.Y(), p.Z()))
            owner.append(k)
    samples, owner = np.array(samples), np.array(owner)
    edge_tol = max(BRep_Tool.Tolerance_s(e) for e in edges)
    projectors = {}

    def on_surface(face, q):
        if id(face) not in projectors:
            u1, u2, v1, v2 = BRepTools.UVBounds_s(face)
            proj = GeomAPI_ProjectPointOnSurf()
            proj.Init(BRep_Tool.Surface_s(face), u1 - 1, u2 + 1, v1 - 1, v2 + 1)
            projectors[id(face)] = proj
        proj = projectors[id(face)]
        proj.Perform(q)
        return proj.LowerDistance() if proj.NbPoints() > 0 else np.inf

    n = 0
    for r in ours[0]:
        face_a, face_b = fa[r["face_a"]], fb[r["face_b"]]
        for c in r["curves"]:
            pts = np.array(c["points"])
            nearest = owner[np.argmin(np.linalg.norm(samples[None, :, :] - pts[:, None, :], axis=2), axis=1)]
            for p, k in zip(pts, nearest):
                q = gp_Pnt(*p)
                assert on_surface(face_a, q) <= TOL and on_surface(face_b, q) <= TOL, (r["face_a"], r["face_b"], p)
                d = np.inf
                for j in [k] + [j for j in range(len(curves)) if j != k]:  # the nearest edge first
                    curves[j].Perform(q)
                    if curves[j].NbPoints() > 0:
                        d = min(d, curves[j].LowerDistance())
                    if d <= TOL + 3 * edge_tol:
                        break
                assert d <= TOL + 3 * edge_tol, (p, d)
                n += 1
    assert n > 100


def _distance_to_polylines(q, curves):
    best = np.inf
    for pts in curves:
        a, b = pts[:-1], pts[1:]
        if len(pts) == 1:
            best = min(best, np.linalg.norm(pts[0] - q))
            continue
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", q - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
        best = min(best, np.min(np.linalg.norm(a + t[:, None] * ab - q, axis=1)))
        # closed curves: the chord from the last vertex back to the first
        best = min(best, np.linalg.norm(pts[0] - q) if len(pts) else np.inf)
    return best


def test_section_near_our_curves(shapes, ours):
    box, cyl = shapes
    _, edges = section_edges(box, cyl)
    curves = ours[1]
    # closed curves do not repeat their first vertex: add it for the polyline distance
    closed = [np.vstack([pts, pts[:1]]) for pts in curves]
    worst = 0.0
    for e in edges:
        c = BRepAdaptor_Curve(e)
        tol = BRep_Tool.Tolerance_s(e)
        for s in np.linspace(c.FirstParameter(), c.LastParameter(), 40):
            p = c.Value(float(s))
            d = _distance_to_polylines(np.array([p.X(), p.Y(), p.Z()]), closed)
            worst = max(worst, d)
            assert d <= tol + 10 * TOL, (p.X(), p.Y(), p.Z(), d)
    assert worst > 0  # the comparison did run on distinct geometry


def test_from_ocp_forms(shapes):
    """A Workplane, a cq.Shape and a bare TopoDS_Shape give the same model; a Workplane of two solids
    gives both (a compound)."""
    box, _ = shapes
    counts = {zonotrace.Model.from_ocp(x).face_count for x in (box, box.val(), box.val().wrapped)}
    assert counts == {26}
    pair = cq.Workplane("XY").pushPoints([(0, 0, 0), (5, 0, 0)]).box(1, 1, 1, combine=False)
    assert len(pair.vals()) == 2
    assert zonotrace.Model.from_ocp(pair).face_count == 12
    with pytest.raises(ValueError, match="^shape"):
        zonotrace.Model.from_ocp(cq.Workplane("XY"))
