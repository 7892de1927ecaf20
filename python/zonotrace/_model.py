"""Models (STEP files, CadQuery / build123d shapes) and the batch job (zonotrace::batch::runJob)."""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

from . import _zonotrace as _core
from . import BezierPatch, DEFAULT_TOLERANCE, DEFAULT_BUDGET, _number, _count

PathLike = Union[str, "os.PathLike[str]"]


def _need_batch() -> None:
    if not _core.have_batch:
        raise RuntimeError("this zonotrace module was built without OpenCASCADE/CGAL/OpenSubdiv: no Model or batch")


class Model:
    """The faces of a model as Bézier patches: a STEP file, a Catmull–Clark mesh (.obj/.off), or a
    CadQuery / build123d shape (:meth:`from_ocp`).

    Faces are numbered from 0 as in the batch records (``face_a``, ``face_b``). The core reads the
    file (its STEP reader runs in a child process, so a crash of OpenCASCADE on a bad file is a
    ``RuntimeError`` naming the file, not a crash of Python).
    """

    __slots__ = ("_m", "_path", "_tmp")

    def __init__(self, path: PathLike, _tmp: Optional[tempfile.TemporaryDirectory] = None) -> None:
        _need_batch()
        self._path = os.path.abspath(os.fspath(path))
        self._tmp = _tmp  # keeps the temporary STEP file of from_ocp alive
        try:
            self._m = _core.Model.load(self._path)
        except RuntimeError:
            raise
        except ValueError as e:
            raise ValueError(f"path: {e}") from None

    @classmethod
    def from_step(cls, path: PathLike) -> "Model":
        """Reads a STEP file (.step / .stp); also .obj / .off control meshes."""
        return cls(path)

    @classmethod
    def from_ocp(cls, shape: Any) -> "Model":
        """A CadQuery or build123d shape (``cq.Workplane``, ``cq.Shape``, a build123d ``Shape`` or
        ``Part``, or an ``OCP.TopoDS.TopoDS_Shape``).

        The OCP wheel of CadQuery / build123d carries its own OpenCASCADE, not the one the core
        links, so no C++ object crosses over: the shape is written as STEP by OCP's own writer to a
        temporary file that lives as long as this Model, and read back by the core.
        """
        _need_batch()
        topo = _topods(shape)
        from OCP.IFSelect import IFSelect_RetDone  # the OCP wheel (cadquery-ocp)
        from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer
        tmp = tempfile.TemporaryDirectory(prefix="zonotrace-ocp-")
        path = os.path.join(tmp.name, "shape.step")
        writer = STEPControl_Writer()
        if writer.Transfer(topo, STEPControl_AsIs) != IFSelect_RetDone or writer.Write(path) != IFSelect_RetDone:
            tmp.cleanup()
            raise ValueError("shape: OCP's STEP writer could not write it")
        return cls(path, tmp)

    @property
    def path(self) -> str:
        """The file the model was read from (for from_ocp: the temporary STEP file)."""
        return self._path

    @property
    def kind(self) -> str:
        return self._m.kind

    @property
    def face_count(self) -> int:
        return self._m.face_count

    @property
    def patch_count(self) -> int:
        return self._m.patch_count

    @property
    def converted_face_count(self) -> int:
        return self._m.converted_face_count

    def faces(self) -> List[Dict[str, Any]]:
        """Per face: index, surface type, number of patches, conversion error ("" if converted), trimmed."""
        return self._m.faces()

    def patch(self, index: int) -> BezierPatch:
        """Patch ``index`` (model coordinates) as a :class:`BezierPatch`."""
        return BezierPatch._wrap(self._m.patch(index))

    def __repr__(self) -> str:
        return f"Model({self._path!r}, {self.face_count} faces, {self.patch_count} patches)"


def _topods(shape: Any) -> Any:
    """The OCP TopoDS_Shape inside a CadQuery / build123d object."""
    try:
        from OCP.BRep import BRep_Builder
        from OCP.TopoDS import TopoDS_Compound, TopoDS_Shape
    except ImportError as e:
        raise RuntimeError(f"Model.from_ocp needs the OCP wheel (pip install cadquery or build123d): {e}") from None
    obj = shape
    if callable(getattr(obj, "vals", None)):  # cq.Workplane: every shape on its stack
        shapes = [v.wrapped for v in obj.vals() if isinstance(getattr(v, "wrapped", None), TopoDS_Shape)]
        if not shapes:
            raise ValueError("shape: the Workplane holds no shape")
        if len(shapes) == 1:
            obj = shapes[0]
        else:
            compound = TopoDS_Compound()
            builder = BRep_Builder()
            builder.MakeCompound(compound)
            for s in shapes:
                builder.Add(compound, s)
            obj = compound
    elif hasattr(obj, "wrapped"):  # cq.Shape, build123d Shape / Part
        obj = obj.wrapped
    if not isinstance(obj, TopoDS_Shape) or obj.IsNull():
        raise ValueError(f"shape: expected a CadQuery/build123d shape or an OCP TopoDS_Shape, got {type(shape).__name__}")
    return obj


def _model_path(m: Any, field: str) -> str:
    if isinstance(m, Model):
        return m.path
    if isinstance(m, (str, os.PathLike)):
        p = os.path.abspath(os.fspath(m))
        if not os.path.exists(p):
            raise ValueError(f"{field}: no such file: {p}")
        return p
    raise ValueError(f"{field}: expected a Model or a path, got {type(m).__name__}")


class BatchRun:
    """One batch job (``zonotrace batch``): iterate it to run the job and get its records, the
    same dicts as the lines of the CLI's JSON Lines output, in the same order.

    After the iteration: ``header`` (the job's first line), ``summary`` (its last line),
    ``exit_status`` (as the CLI's: 0 all complete, 2 some pair incomplete or a face not converted)
    and ``log`` (what the job reported). The job runs on a thread of the core with the GIL released;
    records are read from its output file as they are written. Breaking off the iteration, or
    Ctrl-C, stops the job cleanly (the file then ends with a summary saying "stopped"; ``resume=True``
    continues it). A fatal error (unreadable model, mismatched ``resume``) raises RuntimeError.
    """

    def __init__(self, options: Dict[str, Any]) -> None:
        self._o = options
        self._started = False
        self.header: Optional[Dict[str, Any]] = None
        self.summary: Optional[Dict[str, Any]] = None
        self.exit_status: Optional[int] = None
        self.log: str = ""

    def run(self) -> List[Dict[str, Any]]:
        """Runs the job to the end; the records as a list."""
        return list(self)

    def __iter__(self) -> Iterator[Dict[str, Any]]:
        if self._started:
            raise RuntimeError("a BatchRun runs once; call batch() again")
        self._started = True
        o = dict(self._o)
        tmp = None
        if o["output"] is None:
            tmp = tempfile.mkdtemp(prefix="zonotrace-batch-")
            o["output"] = os.path.join(tmp, "out.jsonl")
        out = o["output"]
        if os.path.splitext(out)[1].lower() in (".vtm", ".vtp", ".glb", ".gltf"):
            out += ".jsonl"  # as the CLI: the records go to OUT.<ext>.jsonl, OUT gets the scene at the end
        stream = not o["resume"]  # a resumed file is rewritten in place: read it at the end
        if stream and os.path.exists(out):
            os.remove(out)
        job = _core.Job(**o)
        job.start()
        seen = set()
        f = None
        buf = b""
        try:
            while True:
                finished = job.wait(0.1)
                if not stream and not finished:
                    continue
                if f is None and os.path.exists(out):
                    f = open(out, "rb")
                if f is not None:
                    buf += f.read()
                    *lines, buf = buf.split(b"\n")
                    for line in lines:
                        rec = self._take(line, seen)
                        if rec is not None:
                            yield rec
                if finished:
                    break
        except BaseException:
            job.cancel()
            job.wait(-1)
            raise
        finally:
            if f is not None:
                f.close()
            if job.finished:
                self.exit_status = job.exit_status
                self.log = job.log
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)
        if self.exit_status == 1:
            raise RuntimeError(self.log.strip() or "zonotrace batch: failed")

    def _take(self, line: bytes, seen: set) -> Optional[Dict[str, Any]]:
        if not line.strip():
            return None
        j = json.loads(line)
        if "job" in j:
            self.header = j["job"]
            return None
        if "summary" in j:
            self.summary = j["summary"]
            return None
        key = (j["face_a"], j["face_b"])
        if key in seen:
            return None
        seen.add(key)
        return j


def batch(model_a: Union[Model, PathLike], model_b: Optional[Union[Model, PathLike]] = None, *,
          transform_b: Optional[Sequence[float]] = None, tolerance: float = DEFAULT_TOLERANCE,
          budget: int = DEFAULT_BUDGET, pair_time_limit: float = 10.0, threads: int = 0,
          shard: Tuple[int, int] = (0, 1), output: Optional[PathLike] = None, resume: bool = False,
          allow_partial: bool = False, engine: str = "zonotrace", progress: str = "none") -> BatchRun:
    """The batch job of ``zonotrace batch A [B]``: every face pair of one model (``model_b`` None: a
    B-rep self-check; with ``transform_b``: A against a moved copy of itself) or of two models.

    Options as the CLI's: ``transform_b`` 12 numbers, 3×4 row-major [R|t] applied to B;
    ``budget`` work units and ``pair_time_limit`` seconds per face pair (0: none); ``threads``
    (0: all cores; the records do not depend on it); ``shard=(i, n)``: the i-th of n deterministic
    parts; ``output``: also keep the JSON Lines file there (``resume=True`` continues it;
    ``OUT.vtm`` / ``.glb`` / ``.gltf`` / ``.vtp``: the records go to ``OUT.<ext>.jsonl`` and OUT gets the
    faces and curves, as ``zonotrace batch -o OUT.glb``);
    ``engine`` "zonotrace" or "occt"; ``progress`` "none" | "bar" | "json" (on stderr).
    Returns a :class:`BatchRun`; iterating it runs the job and yields the records.
    """
    _need_batch()
    a = _model_path(model_a, "model_a")
    b = "" if model_b is None else _model_path(model_b, "model_b")
    t = None
    if transform_b is not None:
        try:
            vals = list(transform_b)
        except TypeError:
            raise ValueError("transform_b: expected 12 numbers (3x4 row-major [R|t])") from None
        if len(vals) != 12:
            raise ValueError(f"transform_b: expected 12 numbers (3x4 row-major [R|t]), got {len(vals)}")
        t = [_number(x, f"transform_b[{k}]") for k, x in enumerate(vals)]
    tol = _number(tolerance, "tolerance")
    if tol <= 0:
        raise ValueError(f"tolerance: must be > 0, got {tolerance!r}")
    limit = _number(pair_time_limit, "pair_time_limit")
    if limit < 0:
        raise ValueError(f"pair_time_limit: must be >= 0 (0: none), got {pair_time_limit!r}")
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise ValueError(f"threads: expected an integer >= 0, got {threads!r}")
    try:
        si, sc = shard
        si, sc = int(si), int(sc)
    except (TypeError, ValueError):
        raise ValueError(f"shard: expected (index, count), got {shard!r}") from None
    if not (sc >= 1 and 0 <= si < sc):
        raise ValueError(f"shard: needs 0 <= index < count, got {shard!r}")
    if engine not in ("zonotrace", "occt"):
        raise ValueError(f"engine: 'zonotrace' or 'occt', got {engine!r}")
    if progress not in ("none", "bar", "json", "auto"):
        raise ValueError(f"progress: 'none', 'bar', 'json' or 'auto', got {progress!r}")
    if resume and output is None:
        raise ValueError("resume: needs output=")
    return BatchRun(dict(model_a=a, model_b=b, transform_b=t, tolerance=tol, budget=_count(budget, "budget"),
                         pair_time_limit=limit, threads=threads, shard_index=si, shard_count=sc, resume=bool(resume),
                         output=None if output is None else os.path.abspath(os.fspath(output)), engine=engine,
                         allow_partial=bool(allow_partial), progress=progress))
