"""zonotrace — certified intersection of Bézier patches, and batch jobs over STEP / CadQuery models.

The C++ core does the work (``zonotrace._zonotrace``, built by ``pip install .``); this package
converts the input, releases the GIL while the core runs, and hands the core's own answers back:

* :class:`BezierPatch` — a tensor-product patch, polynomial or rational, from lists or numpy arrays;
* :func:`intersect` — every intersection curve of two patches, in 3D and in both parameter planes;
  the :class:`Result`'s :meth:`Result.to_dict` is exactly the JSON of ``zonotrace intersect``;
* :class:`Model` — the faces of a STEP file or of a CadQuery / build123d shape as patches;
* :func:`batch` — the batch job of ``zonotrace batch``, yielding its JSON Lines records;
* :mod:`zonotrace.cluster` — the same job on a Dask cluster.

A ``KeyboardInterrupt`` (Ctrl-C) cancels a running :func:`intersect` or :func:`batch`. Bad input
raises ``ValueError`` whose message starts with the field (``"a.weights[3]: weight must be > 0"``).
See docs/python.md.
"""
from __future__ import annotations

import json
import os
import tempfile
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _zonotrace as _core

__all__ = [
    "BezierPatch", "Curve", "Spline", "Result", "intersect", "load_case", "Model", "BatchRun", "batch",
    "DEFAULT_TOLERANCE", "DEFAULT_BUDGET", "MAX_DEGREE", "__version__",
]

__version__: str = _core.version
DEFAULT_TOLERANCE: float = _core.default_tolerance
DEFAULT_BUDGET: int = _core.default_budget
MAX_DEGREE: int = _core.max_degree
HAVE_BATCH: bool = _core.have_batch


def _float_array(value: Any, field: str, ndim: int, width: Optional[int]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{field}: not an array of numbers ({e})") from None
    if arr.ndim != ndim or (width is not None and arr.shape[-1] != width):
        want = f"(N, {width})" if width is not None else "(N,)"
        raise ValueError(f"{field}: expected an array of shape {want}, got shape {arr.shape}")
    return np.ascontiguousarray(arr)


class BezierPatch:
    """A tensor-product Bézier patch over [0,1]², polynomial or rational.

    ``degree=(p, q)``; ``points``: (p+1)(q+1) control points ``[x, y, z]``, row-major with the u
    index outer (point ``i*(q+1)+j`` is P_ij), as in the case format (tests/cases/FORMAT.md); a list
    of lists or a numpy array of shape ((p+1)(q+1), 3) (a ((p+1), (q+1), 3) array is flattened in
    that order). ``weights`` (optional): one finite weight > 0 per point; the patch is then rational.
    ``name`` prefixes error messages (``intersect`` uses "a" and "b").

    Raises ``ValueError`` naming the field: ``degree``, ``<name>.points``, ``<name>.weights[k]``, ...
    """

    __slots__ = ("_p",)

    def __init__(self, degree: Tuple[int, int], points: Any, weights: Any = None, *, name: str = "patch") -> None:
        try:
            p, q = degree
        except (TypeError, ValueError):
            raise ValueError(f"{name}.degree: expected (p, q), got {degree!r}") from None
        for k, d in (("0", p), ("1", q)):
            if isinstance(d, bool) or not isinstance(d, (int, np.integer)):
                raise ValueError(f"{name}.degree[{k}]: expected an integer, got {d!r}")
        try:
            pts = np.asarray(points, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name}.points: not an array of numbers ({e})") from None
        if pts.ndim == 3:  # ((p+1), (q+1), 3): row-major with the u index outer
            pts = pts.reshape(-1, pts.shape[-1])
        pts = _float_array(pts, f"{name}.points", 2, 3)
        w = None
        if weights is not None:
            w = _float_array(np.reshape(weights, -1) if np.ndim(weights) == 2 else weights, f"{name}.weights", 1, None)
        self._p = _core.make_patch(int(p), int(q), pts, w, name)

    @classmethod
    def _wrap(cls, handle: "_core.Patch") -> "BezierPatch":
        self = cls.__new__(cls)
        self._p = handle
        return self

    @classmethod
    def from_dict(cls, d: Dict[str, Any], name: str = "patch") -> "BezierPatch":
        """From a PATCH object of the case format (read by the core's own case reader)."""
        return cls._wrap(_core.patch_from_json(json.dumps(d), name))

    def to_dict(self) -> Dict[str, Any]:
        """The PATCH object of the case format."""
        return json.loads(self._p.json())

    @property
    def degree(self) -> Tuple[int, int]:
        return (self._p.degree_u, self._p.degree_v)

    @property
    def points(self) -> np.ndarray:
        """Control points, shape ((p+1)(q+1), 3), row-major with the u index outer."""
        return self._p.points()

    @property
    def weights(self) -> Optional[np.ndarray]:
        """Weights, shape ((p+1)(q+1),), or None for a polynomial patch."""
        return np.asarray(self._p.weights, dtype=np.float64) if self._p.is_rational else None

    @property
    def is_rational(self) -> bool:
        return self._p.is_rational

    def evaluate(self, u: float, v: float) -> np.ndarray:
        """S(u, v) for u, v in [0, 1]."""
        return np.asarray(self._p.evaluate(float(u), float(v)))

    def __repr__(self) -> str:
        kind = "rational" if self.is_rational else "polynomial"
        return f"BezierPatch(degree={self.degree}, {kind})"


class Spline:
    """A curve's certified C¹ cubic Hermite spline over one parameter ``tau`` (cumulative chord
    length), in 3D (``points``, ``tangents``), on A (``uv_a``, ``uv_a_tangents``) and on B
    (``st_b``, ``st_b_tangents``), one row per knot; ``vertex[i]`` is the polyline vertex of knot i
    (-1: inserted between vertices). Proven for every tau, not only at samples: (u,v), (s,t) in
    [0,1]² and the 3D point within ``bound`` <= the tolerance of both surfaces
    (tests/cases/FORMAT.md, "spline")."""

    __slots__ = ("tau", "points", "tangents", "uv_a", "uv_a_tangents", "st_b", "st_b_tangents", "vertex", "bound")

    def __init__(self, d: Dict[str, Any]) -> None:
        self.tau: np.ndarray = np.asarray(d["tau"], dtype=np.float64)
        self.points: np.ndarray = np.asarray(d["points"], dtype=np.float64).reshape(-1, 3)
        self.tangents: np.ndarray = np.asarray(d["tangents"], dtype=np.float64).reshape(-1, 3)
        self.uv_a: np.ndarray = np.asarray(d["uv_a"], dtype=np.float64).reshape(-1, 2)
        self.uv_a_tangents: np.ndarray = np.asarray(d["uv_a_tangents"], dtype=np.float64).reshape(-1, 2)
        self.st_b: np.ndarray = np.asarray(d["st_b"], dtype=np.float64).reshape(-1, 2)
        self.st_b_tangents: np.ndarray = np.asarray(d["st_b_tangents"], dtype=np.float64).reshape(-1, 2)
        self.vertex: np.ndarray = np.asarray(d.get("vertex", [-1] * len(self.tau)), dtype=np.int64)
        self.bound: float = float(d.get("bound", 0.0))

    def evaluate(self, tau: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(points, uv_a, st_b) at the parameters ``tau`` (clamped to the spline's range)."""
        t = np.clip(np.atleast_1d(np.asarray(tau, dtype=np.float64)), self.tau[0], self.tau[-1])
        if len(self.tau) == 1:
            n = len(t)
            return np.repeat(self.points, n, 0), np.repeat(self.uv_a, n, 0), np.repeat(self.st_b, n, 0)
        i = np.clip(np.searchsorted(self.tau, t, side="right") - 1, 0, len(self.tau) - 2)
        h = self.tau[i + 1] - self.tau[i]
        x = np.clip((t - self.tau[i]) / h, 0.0, 1.0)[:, None]
        h00, h10 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x
        h01, h11 = -2 * x**3 + 3 * x**2, x**3 - x**2
        hh = h[:, None]

        def f(v: np.ndarray, d: np.ndarray) -> np.ndarray:
            return h00 * v[i] + h10 * hh * d[i] + h01 * v[i + 1] + h11 * hh * d[i + 1]

        return f(self.points, self.tangents), f(self.uv_a, self.uv_a_tangents), f(self.st_b, self.st_b_tangents)

    def __len__(self) -> int:
        return max(len(self.tau) - 1, 0)

    def __repr__(self) -> str:
        return f"Spline({len(self)} segments, bound={self.bound:.3g})"


class Curve:
    """One intersection curve: matched vertices ``points[k]`` (3D), ``uv_a[k]`` (on A), ``st_b[k]`` (on B);
    ``spline`` the certified spline (None when not built or not proven: then ``spline_error`` says why)."""

    __slots__ = ("closed", "tangential", "ends", "points", "uv_a", "st_b", "spline", "spline_error", "_d")

    def __init__(self, d: Dict[str, Any]) -> None:
        self._d = d
        self.closed: bool = bool(d.get("closed", False))
        self.tangential: bool = bool(d.get("tangential", False))
        self.ends: List[str] = list(d.get("ends", []))
        self.points: np.ndarray = np.asarray(d.get("points", []), dtype=np.float64).reshape(-1, 3)
        self.uv_a: np.ndarray = np.asarray(d.get("uv_a", []), dtype=np.float64).reshape(-1, 2)
        self.st_b: np.ndarray = np.asarray(d.get("st_b", []), dtype=np.float64).reshape(-1, 2)
        self.spline: Optional[Spline] = Spline(d["spline"]) if "spline" in d else None
        self.spline_error: str = str(d.get("spline_error", ""))

    def to_dict(self) -> Dict[str, Any]:
        return self._d

    def __len__(self) -> int:
        return len(self.points)

    def __repr__(self) -> str:
        return f"Curve({'closed' if self.closed else 'open'}, {len(self.points)} vertices, ends={self.ends})"


class Result:
    """The answer of :func:`intersect`: the core's IntersectionResult.

    ``to_dict()`` is exactly what ``zonotrace intersect CASE --format json`` writes (the core's one
    JSON writer); ``curves`` give numpy arrays; ``write(path)`` uses the core's writers (.json,
    .gltf, .glb, .vtp, .vtm).
    """

    __slots__ = ("_r", "_d", "curves")

    def __init__(self, handle: "_core.Result") -> None:
        self._r = handle
        self._d: Dict[str, Any] = json.loads(handle.json())
        self.curves: List[Curve] = [Curve(c) for c in self._d.get("curves", [])]

    def to_dict(self) -> Dict[str, Any]:
        """The result format of tests/cases/FORMAT.md (a fresh copy)."""
        return json.loads(self._r.json())

    def to_json(self, indent: Optional[int] = None) -> str:
        """The JSON text, from the core's writer (indent None: one line)."""
        return self._r.json(-1 if indent is None else indent)

    @property
    def status(self) -> str:
        """``"complete"`` (a proof: nothing missed) or ``"incomplete"`` (see status_reason, unresolved)."""
        return self._d["status"]

    @property
    def complete(self) -> bool:
        return self.status == "complete"

    @property
    def status_reason(self) -> str:
        return self._d.get("status_reason", "")

    @property
    def tolerance(self) -> float:
        return self._d.get("tolerance", DEFAULT_TOLERANCE)

    @property
    def isolated_points(self) -> List[Dict[str, Any]]:
        return self._d.get("isolated_points", [])

    @property
    def overlaps(self) -> List[Dict[str, Any]]:
        return self._d.get("overlaps", [])

    @property
    def unresolved(self) -> List[Dict[str, Any]]:
        """Parameter-box pairs left undecided (only when incomplete): boxes a, b as [u0,u1,v0,v1] and a reason."""
        return self._d.get("unresolved", [])

    @property
    def stats(self) -> Dict[str, Any]:
        return self._d.get("stats", {})

    def write(self, path: Union[str, os.PathLike], *, format: Optional[str] = None,
              with_surfaces: bool = False, with_parameter_planes: bool = False) -> None:
        """Writes the result with the core's writers; the format from the extension unless given."""
        try:
            self._r.write(os.fspath(path), format, with_surfaces, with_parameter_planes)
        except ValueError as e:
            raise ValueError(f"format: {e}") from None

    def __repr__(self) -> str:
        return (f"Result({self.status}, {len(self.curves)} curves, {len(self.isolated_points)} isolated points, "
                f"{len(self.overlaps)} overlaps)")


def _number(value: Any, field: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{field}: expected a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field}: expected a number, got {value!r}") from None
    if not np.isfinite(x):
        raise ValueError(f"{field}: must be finite, got {value!r}")
    return x


def _count(value: Any, field: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{field}: expected an integer >= 1, got {value!r}")
    return int(value)


def _patch(x: Any, name: str) -> "_core.Patch":
    if isinstance(x, BezierPatch):
        return x._p
    if isinstance(x, dict):
        return BezierPatch.from_dict(x, name)._p
    raise ValueError(f"{name}: expected a BezierPatch or a PATCH dict, got {type(x).__name__}")


def intersect(a: Union[BezierPatch, Dict[str, Any]], b: Union[BezierPatch, Dict[str, Any]], *,
              tolerance: float = DEFAULT_TOLERANCE, budget: int = DEFAULT_BUDGET,
              timeout: Optional[float] = None, splines: bool = False) -> Result:
    """Intersects patch ``a`` (parameters u,v) with patch ``b`` (s,t), as ``zonotrace intersect``.

    ``tolerance``: absolute 3D distance (every vertex within it of both surfaces; at least 1e-13 ×
    the patches' size). ``budget``: work units (box pairs tested and root-isolation steps); when
    they run out the result is ``incomplete`` with the undecided boxes. ``timeout``: seconds of
    wall clock (None: none), then ``incomplete`` ("time limit"). The GIL is released while the core
    runs; Ctrl-C (KeyboardInterrupt) cancels the call. ``splines``: also each curve as a certified
    spline (``Curve.spline``; ``zonotrace intersect --splines``).
    """
    tol = _number(tolerance, "tolerance")
    if tol <= 0:
        raise ValueError(f"tolerance: must be > 0, got {tolerance!r}")
    n = _count(budget, "budget")
    t = 0.0 if timeout is None else _number(timeout, "timeout")
    if timeout is not None and t <= 0:
        raise ValueError(f"timeout: must be > 0 seconds (None: no limit), got {timeout!r}")
    return Result(_core.intersect(_patch(a, "a"), _patch(b, "b"), tol, n, t, bool(splines)))


def load_case(path: Union[str, os.PathLike]) -> Tuple[BezierPatch, BezierPatch, float]:
    """Reads a case file (tests/cases/FORMAT.md): (patch a, patch b, tolerance)."""
    a, b, tol, _name = _core.read_case(os.fspath(path))
    return BezierPatch._wrap(a), BezierPatch._wrap(b), tol


from ._model import Model, BatchRun, batch  # noqa: E402  (needs the names above)
