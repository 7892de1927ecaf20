"""The type stubs describe the package: every public name is in __init__.pyi with the same parameters,
the extension module's stub (nanobind stubgen) is installed, and the public API has docstrings."""
import ast
import inspect
import os

import zonotrace
from zonotrace import _zonotrace

PKG = os.path.dirname(zonotrace.__file__)


def _stub():
    with open(os.path.join(PKG, "__init__.pyi"), encoding="utf-8") as f:
        return ast.parse(f.read())


def test_stub_files_installed():
    for name in ("__init__.pyi", "_zonotrace.pyi", "py.typed"):
        assert os.path.exists(os.path.join(PKG, name)), name
    with open(os.path.join(PKG, "_zonotrace.pyi"), encoding="utf-8") as f:
        text = f.read()
    for name in ("class Patch", "def intersect", "def make_patch", "class Result"):
        assert name in text


def test_every_public_name_in_the_stub():
    tree = _stub()
    names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    names |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    missing = [n for n in zonotrace.__all__ if n not in names]
    assert not missing


def test_stub_signatures_match():
    tree = _stub()
    stubs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    for name in ("intersect", "batch", "load_case"):
        args = stubs[name].args
        stub_params = [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs]
        real = list(inspect.signature(getattr(zonotrace, name)).parameters)
        assert stub_params == real, name
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    for cls in ("BezierPatch", "Result", "Model", "BatchRun", "Curve"):
        stub_members = {m.name for m in classes[cls].body if isinstance(m, ast.FunctionDef)}
        public = ("__init__", "__iter__", "__len__") if cls in ("BezierPatch", "Model") else ("__iter__", "__len__")
        real_members = {m for m in vars(getattr(zonotrace, cls)) if not m.startswith("_") or m in public}
        real_members -= set(getattr(getattr(zonotrace, cls), "__slots__", ()))
        assert real_members - {"_wrap", "_take"} <= stub_members | {a.target.id for a in classes[cls].body
                                                                    if isinstance(a, ast.AnnAssign)}, cls


def test_docstrings():
    for obj in (zonotrace, zonotrace.BezierPatch, zonotrace.intersect, zonotrace.Result, zonotrace.Model,
                zonotrace.Model.from_ocp, zonotrace.batch, zonotrace.BatchRun):
        assert (obj.__doc__ or "").strip(), obj
    assert "GIL" in zonotrace.intersect.__doc__ and "KeyboardInterrupt" in zonotrace.intersect.__doc__
    assert _zonotrace.__doc__
