"""Curve.spline: the certified spline of the core (FORMAT.md "spline") as numpy arrays."""
import os

import numpy as np

import zonotrace
from conftest import CASES


def test_spline_arrays_and_evaluation():
    a, b, tol = zonotrace.load_case(os.path.join(CASES, "sphere-band-vs-tilted-plane.json"))
    r = zonotrace.intersect(a, b, tolerance=tol, splines=True)
    (c,) = r.curves
    s = c.spline
    assert s is not None and c.spline_error == ""
    assert len(s) == len(s.tau) - 1 >= 1 and s.bound <= tol
    assert s.points.shape == s.tangents.shape == (len(s.tau), 3)
    assert s.uv_a.shape == s.st_b_tangents.shape == (len(s.tau), 2)
    assert s.vertex[0] == 0 and s.vertex[-1] == len(c.points) - 1
    p, uv, st = s.evaluate(s.tau)  # the knots themselves
    assert np.allclose(p, s.points, rtol=0, atol=1e-15) and np.allclose(uv, s.uv_a, rtol=0, atol=1e-15)
    t = np.linspace(s.tau[0], s.tau[-1], 301)
    p, uv, st = s.evaluate(t)
    assert uv.min() >= 0 and uv.max() <= 1 and st.min() >= 0 and st.max() <= 1
    for k in range(0, len(t), 10):  # every sample within the tolerance of both surfaces
        assert np.linalg.norm(a.evaluate(*uv[k]) - p[k]) <= tol
        assert np.linalg.norm(b.evaluate(*st[k]) - p[k]) <= tol
    assert r.to_dict()["curves"][0]["spline"]["tau"] == list(s.tau)


def test_splines_off():
    a, b, tol = zonotrace.load_case(os.path.join(CASES, "sphere-band-vs-tilted-plane.json"))
    for r in (zonotrace.intersect(a, b, tolerance=tol), zonotrace.intersect(a, b, tolerance=tol, splines=False)):
        assert r.curves[0].spline is None and "spline" not in r.to_dict()["curves"][0]
