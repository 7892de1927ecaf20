# Type stubs of the package zonotrace (issue 16); the implementation is __init__.py / _model.py.
import os
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
DEFAULT_TOLERANCE: float
DEFAULT_BUDGET: int
MAX_DEGREE: int
HAVE_BATCH: bool

PathLike = Union[str, os.PathLike[str]]
PatchLike = Union["BezierPatch", Dict[str, Any]]

class BezierPatch:
    """A tensor-product Bézier patch over [0,1]², polynomial or rational (points row-major, u index outer)."""
    def __init__(self, degree: Tuple[int, int], points: npt.ArrayLike, weights: Optional[npt.ArrayLike] = None,
                 *, name: str = "patch") -> None: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any], name: str = "patch") -> BezierPatch: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @property
    def degree(self) -> Tuple[int, int]: ...
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def weights(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def is_rational(self) -> bool: ...
    def evaluate(self, u: float, v: float) -> npt.NDArray[np.float64]: ...

class Spline:
    """A certified C1 cubic Hermite spline over tau, one row per knot (FORMAT.md "spline")."""
    tau: npt.NDArray[np.float64]
    points: npt.NDArray[np.float64]
    tangents: npt.NDArray[np.float64]
    uv_a: npt.NDArray[np.float64]
    uv_a_tangents: npt.NDArray[np.float64]
    st_b: npt.NDArray[np.float64]
    st_b_tangents: npt.NDArray[np.float64]
    vertex: npt.NDArray[np.int64]
    bound: float
    def evaluate(self, tau: Any) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def __len__(self) -> int: ...

class Curve:
    """Matched vertices: points[k] (3D), uv_a[k] on A, st_b[k] on B; spline (or None and spline_error)."""
    closed: bool
    tangential: bool
    ends: List[str]
    points: npt.NDArray[np.float64]
    uv_a: npt.NDArray[np.float64]
    st_b: npt.NDArray[np.float64]
    spline: Optional[Spline]
    spline_error: str
    def to_dict(self) -> Dict[str, Any]: ...
    def __len__(self) -> int: ...

class Result:
    """The answer of intersect(); to_dict() is exactly the JSON of `zonotrace intersect`."""
    curves: List[Curve]
    def to_dict(self) -> Dict[str, Any]: ...
    def to_json(self, indent: Optional[int] = None) -> str: ...
    @property
    def status(self) -> str: ...
    @property
    def complete(self) -> bool: ...
    @property
    def status_reason(self) -> str: ...
    @property
    def tolerance(self) -> float: ...
    @property
    def isolated_points(self) -> List[Dict[str, Any]]: ...
    @property
    def overlaps(self) -> List[Dict[str, Any]]: ...
    @property
    def unresolved(self) -> List[Dict[str, Any]]: ...
    @property
    def stats(self) -> Dict[str, Any]: ...
    def write(self, path: PathLike, *, format: Optional[str] = None, with_surfaces: bool = False,
              with_parameter_planes: bool = False) -> None: ...

def intersect(a: PatchLike, b: PatchLike, *, tolerance: float = ..., budget: int = ...,
              timeout: Optional[float] = None, splines: bool = False) -> Result:
    """Every intersection curve of a and b (GIL released; Ctrl-C cancels). ValueError names a bad field."""
    ...

def load_case(path: PathLike) -> Tuple[BezierPatch, BezierPatch, float]: ...

class Model:
    """The faces of a STEP file / .obj / .off mesh / CadQuery or build123d shape as Bézier patches."""
    def __init__(self, path: PathLike) -> None: ...
    @classmethod
    def from_step(cls, path: PathLike) -> Model: ...
    @classmethod
    def from_ocp(cls, shape: Any) -> Model:
        """Handed over as a temporary STEP file written by OCP (its OCCT is not the core's)."""
        ...
    @property
    def path(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def face_count(self) -> int: ...
    @property
    def patch_count(self) -> int: ...
    @property
    def converted_face_count(self) -> int: ...
    def faces(self) -> List[Dict[str, Any]]: ...
    def patch(self, index: int) -> BezierPatch: ...

class BatchRun:
    """Iterate to run the job: the records of `zonotrace batch`'s JSON Lines, in order."""
    header: Optional[Dict[str, Any]]
    summary: Optional[Dict[str, Any]]
    exit_status: Optional[int]
    log: str
    def run(self) -> List[Dict[str, Any]]: ...
    def __iter__(self) -> Iterator[Dict[str, Any]]: ...

def batch(model_a: Union[Model, PathLike], model_b: Optional[Union[Model, PathLike]] = None, *,
          transform_b: Optional[Sequence[float]] = None, tolerance: float = ..., budget: int = ...,
          pair_time_limit: float = 10.0, threads: int = 0, shard: Tuple[int, int] = (0, 1),
          output: Optional[PathLike] = None, resume: bool = False, allow_partial: bool = False,
          engine: str = "zonotrace", progress: str = "none") -> BatchRun: ...
