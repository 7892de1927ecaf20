#!/usr/bin/env python3
"""Render a zonotrace .vtm (from `write(..., OutputFormat::Vtm, ...)`) to a PNG.

Usage:
    render_vtm.py RESULT.vtm OUT.png [--size 1600x900]

Layout: the 3D model on the left (curves as red tubes, isolated points as spheres, patch A blue
and patch B orange, semi-transparent); on the right the two parameter planes, A above and B
below, each with its unit square, its curves, the overlap boundaries, the unresolved boxes and the
kept search leaves (if the file has them).

Only plain VTK is used (vtkmodules), so the same script runs with
  - Debian's python3-vtk9:   xvfb-run -a -s "-screen 0 1600x900x24" /usr/bin/python3 render_vtm.py x.vtm x.png
    (use /usr/bin/python3, not pyenv's python3; Debian's VTK is GLX-only, so it needs an X server)
  - PyPI vtk (pip install vtk): python render_vtm.py x.vtm x.png   (EGL offscreen, no X needed)
  - ParaView's pvbatch:       xvfb-run -a pvbatch render_vtm.py x.vtm x.png  (its Python has vtkmodules)
(Debian ships VTK 9.1 with GLX only: offscreen rendering needs Xvfb.)
"""
import argparse
import sys

from vtkmodules.vtkCommonCore import vtkIdList, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet, vtkMultiBlockDataSet, vtkPolyData
from vtkmodules.vtkFiltersCore import vtkTubeFilter
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.vtkFiltersCore import vtkGlyph3D
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkIOXML import vtkXMLMultiBlockDataReader
from vtkmodules.vtkRenderingCore import (vtkActor, vtkPolyDataMapper, vtkRenderer, vtkRenderWindow,
                                         vtkWindowToImageFilter, vtkTextActor)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (registers the OpenGL render window)
try:
    import vtkmodules.vtkRenderingFreeType  # noqa: F401  (text labels)
    HAVE_TEXT = True
except ImportError:
    HAVE_TEXT = False

RED = (0.85, 0.08, 0.08)
BLUE = (0.25, 0.45, 0.85)
ORANGE = (0.95, 0.6, 0.2)


def blocks(mb, prefix=""):
    """{'curves': polydata, 'search_leaves/a': polydata, ...} — every polydata leaf by its path."""
    out = {}
    for i in range(mb.GetNumberOfBlocks()):
        meta = mb.GetMetaData(i) if mb.HasMetaData(i) else None
        name = prefix + (meta.Get(vtkCompositeDataSet.NAME()) if meta is not None else "block%d" % i)
        block = mb.GetBlock(i)
        if isinstance(block, vtkMultiBlockDataSet):
            out.update(blocks(block, name + "/"))
        elif isinstance(block, vtkPolyData):
            out[name] = block
    return out


def actor(data, colour, opacity=1.0, line_width=1.0, point_size=1.0, port=None):
    mapper = vtkPolyDataMapper()
    if port is not None:
        mapper.SetInputConnection(port)
    else:
        mapper.SetInputData(data)
    mapper.ScalarVisibilityOff()
    a = vtkActor()
    a.SetMapper(mapper)
    p = a.GetProperty()
    p.SetColor(*colour)
    p.SetOpacity(opacity)
    p.SetLineWidth(line_width)
    p.SetPointSize(point_size)
    return a


def diagonal(datasets):
    lo, hi = [float("inf")] * 3, [float("-inf")] * 3
    for d in datasets:
        if d is None or d.GetNumberOfPoints() == 0:
            continue
        b = d.GetBounds()
        for k in range(3):
            lo[k], hi[k] = min(lo[k], b[2 * k]), max(hi[k], b[2 * k + 1])
    if lo[0] > hi[0]:
        return 1.0
    return max(1e-12, sum((hi[k] - lo[k]) ** 2 for k in range(3)) ** 0.5)


def label(renderer, text):
    if not HAVE_TEXT:
        return
    t = vtkTextActor()
    t.SetInput(text)
    t.GetTextProperty().SetFontSize(18)
    t.GetTextProperty().SetColor(0.1, 0.1, 0.1)
    t.SetPosition(10, 10)
    renderer.AddActor2D(t)


def curve_actors(curves, tube_radius, sphere_radius):
    """Red tubes along the polylines of a curves polydata and red spheres at its isolated points
    (its vertex cells, not every curve vertex)."""
    out = []
    if curves.GetNumberOfLines() > 0:
        lines = vtkPolyData()
        lines.SetPoints(curves.GetPoints())
        lines.SetLines(curves.GetLines())
        tube = vtkTubeFilter()
        tube.SetInputData(lines)
        tube.SetRadius(tube_radius)
        tube.SetNumberOfSides(12)
        out.append(actor(None, RED, port=tube.GetOutputPort()))
    if curves.GetNumberOfVerts() > 0:
        iso = vtkPoints()
        ids = vtkIdList()
        verts = curves.GetVerts()
        for c in range(verts.GetNumberOfCells()):
            verts.GetCellAtId(c, ids)
            for k in range(ids.GetNumberOfIds()):
                iso.InsertNextPoint(curves.GetPoint(ids.GetId(k)))
        pts = vtkPolyData()
        pts.SetPoints(iso)
        sphere = vtkSphereSource()
        sphere.SetRadius(sphere_radius)
        glyph = vtkGlyph3D()
        glyph.SetInputData(pts)
        glyph.SetSourceConnection(sphere.GetOutputPort())
        glyph.ScalingOff()
        out.append(actor(None, RED, port=glyph.GetOutputPort()))
    return out


def model_renderer(parts):
    r = vtkRenderer()
    r.SetViewport(0.0, 0.0, 0.62, 1.0)
    r.SetBackground(1, 1, 1)
    curves = parts.get("curves")
    size = diagonal([curves, parts.get("surface_a"), parts.get("surface_b")])
    for name, colour in (("surface_a", BLUE), ("surface_b", ORANGE)):
        if name in parts:
            r.AddActor(actor(parts[name], colour, opacity=0.45))
    if curves is not None and curves.GetNumberOfPoints() > 0:
        for a in curve_actors(curves, 0.004 * size, 0.012 * size):
            r.AddActor(a)
    r.ResetCamera()
    cam = r.GetActiveCamera()
    cam.Azimuth(30)
    cam.Elevation(25)
    r.ResetCamera()
    n = curves.GetNumberOfLines() if curves is not None else 0
    status = ""
    if curves is not None and curves.GetFieldData().GetAbstractArray("status") is not None:
        status = curves.GetFieldData().GetAbstractArray("status").GetValue(0)
    label(r, "3D: %d curve(s)%s" % (n, (", " + status) if status else ""))
    return r


def plane_renderer(parts, which, viewport):
    r = vtkRenderer()
    r.SetViewport(*viewport)
    r.SetBackground(0.97, 0.97, 0.97)
    leaves = parts.get("search_leaves/" + which)
    if leaves is not None:
        a = actor(leaves, (0.55, 0.75, 0.55), opacity=0.6)
        r.AddActor(a)
        edges = actor(leaves, (0.3, 0.5, 0.3), line_width=1.0)
        edges.GetProperty().SetRepresentationToWireframe()
        r.AddActor(edges)
    plane = parts.get("parameter_plane_" + which)
    if plane is not None:
        r.AddActor(actor(plane, RED, line_width=2.5, point_size=7.0))
    r.ResetCamera()
    cam = r.GetActiveCamera()
    cam.SetFocalPoint(0.5, 0.5, 0.0)
    cam.SetPosition(0.5, 0.5, 3.0)
    cam.SetViewUp(0, 1, 0)
    cam.ParallelProjectionOn()
    cam.SetParallelScale(0.6)
    r.ResetCameraClippingRange()
    label(r, "parameter plane A (u,v)" if which == "a" else "parameter plane B (s,t)")
    return r


def read_blocks(path):
    """blocks() of the .vtm at path, or None when it is not a non-empty multiblock file."""
    reader = vtkXMLMultiBlockDataReader()
    reader.SetFileName(path)
    reader.Update()
    mb = reader.GetOutput()
    if not isinstance(mb, vtkMultiBlockDataSet) or mb.GetNumberOfBlocks() == 0:
        return None
    return blocks(mb)


def save_png(window, path):
    """Writes what the (rendered) window shows to a PNG."""
    grab = vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.ReadFrontBufferOff()
    grab.Update()
    png = vtkPNGWriter()
    png.SetFileName(path)
    png.SetInputConnection(grab.GetOutputPort())
    png.Write()


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vtm")
    ap.add_argument("png")
    ap.add_argument("--size", default="1600x900")
    args = ap.parse_args(argv)
    width, height = (int(x) for x in args.size.lower().split("x"))

    parts = read_blocks(args.vtm)
    if parts is None:
        print("render_vtm.py: cannot read '%s' as a zonotrace .vtm" % args.vtm, file=sys.stderr)
        return 2

    window = vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(width, height)
    window.AddRenderer(model_renderer(parts))
    window.AddRenderer(plane_renderer(parts, "a", (0.62, 0.5, 1.0, 1.0)))
    window.AddRenderer(plane_renderer(parts, "b", (0.62, 0.0, 1.0, 0.5)))
    window.Render()

    save_png(window, args.png)
    print("wrote %s (%dx%d; blocks: %s)" % (args.png, width, height, ", ".join(sorted(parts))))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
