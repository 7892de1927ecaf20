#!/usr/bin/env python3
"""Render a batch scene .vtm (from `zonotrace batch A [B] -o OUT.vtm`) to a PNG.

Usage:
    render_batch.py SCENE.vtm OUT.png [--size 1600x900] [--azimuth 30] [--elevation 25] [--zoom 1.0]
                    [--title TEXT]

The faces of model_a grey and of model_b blue, both semi-transparent with their outlines; the
intersection curves of every face pair ("curves/faces I-J" blocks) as red tubes, isolated points
as red spheres. Runs like render_vtm.py (same helpers, plain VTK):
    xvfb-run -a -s "-screen 0 1600x900x24" /usr/bin/python3 tools/paraview/render_batch.py x.vtm x.png
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from render_vtm import HAVE_TEXT, actor, curve_actors, diagonal, read_blocks, save_png  # noqa: E402

from vtkmodules.vtkFiltersCore import vtkAppendPolyData, vtkFeatureEdges  # noqa: E402
from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow, vtkTextActor  # noqa: E402
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401,E402

GREY = (0.62, 0.62, 0.66)
BLUE = (0.35, 0.55, 0.95)


def merged(parts, prefix):
    """All polydata blocks under prefix (e.g. 'model_a/') appended into one polydata, or None."""
    pieces = [pd for name, pd in sorted(parts.items()) if name.startswith(prefix) and pd.GetNumberOfPoints() > 0]
    if not pieces:
        return None, 0
    app = vtkAppendPolyData()
    for pd in pieces:
        app.AddInputData(pd)
    app.Update()
    return app.GetOutput(), len(pieces)


def face_actors(renderer, faces, colour, opacity):
    renderer.AddActor(actor(faces, colour, opacity=opacity))
    # The face outlines (trim loops, shared edges) make the shape readable through the transparency.
    edges = vtkFeatureEdges()
    edges.SetInputData(faces)
    edges.BoundaryEdgesOn()
    edges.FeatureEdgesOff()
    edges.NonManifoldEdgesOff()
    edges.ManifoldEdgesOff()
    renderer.AddActor(actor(None, tuple(0.55 * c for c in colour), opacity=0.8, line_width=1.0,
                            port=edges.GetOutputPort()))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vtm")
    ap.add_argument("png")
    ap.add_argument("--size", default="1600x900")
    ap.add_argument("--azimuth", type=float, default=30.0)
    ap.add_argument("--elevation", type=float, default=25.0)
    ap.add_argument("--zoom", type=float, default=1.0)
    ap.add_argument("--opacity", type=float, default=0.35)
    ap.add_argument("--title", default="")
    args = ap.parse_args(argv)
    width, height = (int(x) for x in args.size.lower().split("x"))

    parts = read_blocks(args.vtm)
    if parts is None:
        print("render_batch.py: cannot read '%s' as a zonotrace batch scene" % args.vtm, file=sys.stderr)
        return 2
    faces_a, na = merged(parts, "model_a/")
    faces_b, nb = merged(parts, "model_b/")
    curves, npairs = merged(parts, "curves/")
    if faces_a is None and curves is None:
        print("render_batch.py: '%s' has no model_a or curves blocks (a result .vtm? use render_vtm.py)"
              % args.vtm, file=sys.stderr)
        return 2

    r = vtkRenderer()
    r.SetBackground(1, 1, 1)
    size = diagonal([faces_a, faces_b, curves])
    if faces_a is not None:
        face_actors(r, faces_a, GREY, args.opacity)
    if faces_b is not None:
        face_actors(r, faces_b, BLUE, args.opacity)
    ncurves = 0
    if curves is not None:
        for a in curve_actors(curves, 0.004 * size, 0.008 * size):
            r.AddActor(a)
        ncurves = curves.GetNumberOfLines()
    r.ResetCamera()
    cam = r.GetActiveCamera()
    cam.Azimuth(args.azimuth)
    cam.Elevation(args.elevation)
    cam.OrthogonalizeViewUp()
    r.ResetCamera()
    cam.Zoom(args.zoom)
    r.ResetCameraClippingRange()
    if HAVE_TEXT:
        text = args.title + ("\n" if args.title else "")
        text += "model A: %d faces (grey)" % na
        if nb:
            text += ", model B: %d faces (blue)" % nb
        text += "; %d curves on %d face pairs (red)" % (ncurves, npairs)
        t = vtkTextActor()
        t.SetInput(text)
        t.GetTextProperty().SetFontSize(20)
        t.GetTextProperty().SetColor(0.1, 0.1, 0.1)
        t.SetPosition(14, 14)
        r.AddActor2D(t)

    window = vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(width, height)
    window.SetAlphaBitPlanes(1)
    window.SetMultiSamples(0)
    r.SetUseDepthPeeling(1)  # correct order of the transparent faces
    r.SetMaximumNumberOfPeels(12)
    window.AddRenderer(r)
    window.Render()

    save_png(window, args.png)
    print("wrote %s (%dx%d; %d + %d faces, %d curves on %d face pairs)" % (args.png, width, height, na, nb, ncurves, npairs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
