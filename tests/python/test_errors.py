"""Bad input raises ValueError naming the field."""
import math
import os

import numpy as np
import pytest

import zonotrace
from conftest import CASES, STEP

SQUARE = [[0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0]]


def test_good_patch():
    p = zonotrace.BezierPatch((1, 1), SQUARE)
    assert p.degree == (1, 1) and not p.is_rational and p.weights is None
    assert np.allclose(p.evaluate(0.5, 0.5), [0.5, 0.5, 0])


@pytest.mark.parametrize("kwargs,field", [
    (dict(degree=(1,), points=SQUARE), "a.degree"),
    (dict(degree=(1, 1.5), points=SQUARE), r"a.degree\[1\]"),
    (dict(degree=(0, 1), points=SQUARE), "a"),
    (dict(degree=(25, 1), points=[[0, 0, 0]] * 52), "a"),
    (dict(degree=(1, 1), points=SQUARE[:3]), "a.points"),
    (dict(degree=(1, 1), points=[[0, 0], [0, 1], [1, 0], [1, 1]]), "a.points"),
    (dict(degree=(1, 1), points=[[0, 0, 0], [0, 1, 0], [1, 0, math.nan], [1, 1, 0]]), r"a.points\[2\]"),
    (dict(degree=(1, 1), points="abc"), "a.points"),
    (dict(degree=(1, 1), points=SQUARE, weights=[1, 1, -1, 1]), r"a.weights\[2\]"),
    (dict(degree=(1, 1), points=SQUARE, weights=[1, 1, 1]), "a.weights"),
    (dict(degree=(1, 1), points=SQUARE, weights=[1, 1, math.inf, 1]), r"a.weights\[2\]"),
])
def test_bad_patch(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        zonotrace.BezierPatch(name="a", **kwargs)


def test_bad_patch_dict():
    with pytest.raises(ValueError, match="^b"):
        zonotrace.intersect(zonotrace.BezierPatch((1, 1), SQUARE), {"degree": [1, 1], "points": SQUARE[:2]})
    with pytest.raises(ValueError, match="^b: expected a BezierPatch"):
        zonotrace.intersect(zonotrace.BezierPatch((1, 1), SQUARE), 42)


@pytest.mark.parametrize("kwargs,field", [
    (dict(tolerance=0), "tolerance"),
    (dict(tolerance=-1e-6), "tolerance"),
    (dict(tolerance=math.nan), "tolerance"),
    (dict(tolerance="x"), "tolerance"),
    (dict(tolerance=1e-20), "tolerance"),   # below the floor 1e-13 x the patches' size: the core's message
    (dict(budget=0), "budget"),
    (dict(budget=1.5), "budget"),
    (dict(timeout=-1), "timeout"),
    (dict(timeout=0), "timeout"),
])
def test_bad_intersect_options(kwargs, field):
    a, b, _ = zonotrace.load_case(os.path.join(CASES, "steinmetz-cylinders.json"))
    with pytest.raises(ValueError, match=f"^{field}"):
        zonotrace.intersect(a, b, **kwargs)


def test_bad_case_file(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text('{"a": {"degree": [1, 1], "points": [[0,0,0]]}, "b": {"degree": [1,1], "points": []}}')
    with pytest.raises(ValueError, match="a"):
        zonotrace.load_case(p)


@pytest.mark.parametrize("kwargs,field", [
    (dict(transform_b=[1, 0, 0]), "transform_b"),
    (dict(transform_b=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, math.nan, 0]), r"transform_b\[10\]"),
    (dict(tolerance=0), "tolerance"),
    (dict(budget=0), "budget"),
    (dict(pair_time_limit=-1), "pair_time_limit"),
    (dict(threads=-1), "threads"),
    (dict(shard=(2, 2)), "shard"),
    (dict(engine="sisl"), "engine"),
    (dict(resume=True), "resume"),
])
def test_bad_batch_options(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        zonotrace.batch(os.path.join(STEP, "screw.step"), **kwargs)


def test_bad_model_inputs(tmp_path):
    with pytest.raises(ValueError, match="^model_a"):
        zonotrace.batch(str(tmp_path / "missing.step"))
    with pytest.raises(ValueError, match="^model_b"):
        zonotrace.batch(os.path.join(STEP, "screw.step"), 3)
    bad = tmp_path / "bad.step"
    bad.write_text("not a step file\n")
    with pytest.raises((RuntimeError, ValueError), match="bad.step"):
        zonotrace.Model.from_step(bad)
    with pytest.raises(ValueError, match="^shape"):
        zonotrace.Model.from_ocp(42)
