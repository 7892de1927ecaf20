// STEP → faces (TopExp_Explorer order) → Bézier patches over known sub-rectangles of each face's (u,v).
// OCCT's reader and transfer run in a forked child (readStepIsolated, isolated_read.hpp): a crash
// or hang of OCCT on a bad file becomes a ModelError, the batch goes on.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include <BinTools.hxx>

#include <BRepClass_FaceClassifier.hxx>
#include <BRepTools.hxx>
#include <BRep_Tool.hxx>
#include <GeomConvert.hxx>
#include <GeomConvert_BSplineSurfaceToBezierSurface.hxx>
#include <GeomLib_Tool.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_BezierSurface.hxx>
#include <Geom_ConicalSurface.hxx>
#include <Geom_CylindricalSurface.hxx>
#include <Geom_OffsetSurface.hxx>
#include <Geom_Plane.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <Geom_SphericalSurface.hxx>
#include <Geom_SurfaceOfLinearExtrusion.hxx>
#include <Geom_SurfaceOfRevolution.hxx>
#include <Geom_ToroidalSurface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Reader.hxx>
#include <Interface_Check.hxx>
#include <Interface_CheckIterator.hxx>
#include <Interface_InterfaceModel.hxx>
#include <StepShape_ConnectedFaceSet.hxx>
#include <StepShape_Face.hxx>
#include <StepShape_HArray1OfFace.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <XSControl_WorkSession.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColStd_Array2OfReal.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_DataMapOfShapeInteger.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>

#include "isolated_read.hpp"
#include "model_impl.hpp"

namespace zonotrace::model {
namespace {

void silenceOcct() {
  static std::once_flag once;
  std::call_once(once, [] {
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  });
}

std::string occtMessage(const Standard_Failure& f) {
  const char* s = f.GetMessageString();
  std::string what = f.DynamicType()->Name();
  if (s != nullptr && *s != 0) what += std::string(": ") + s;
  return what;
}

std::string surfaceTypeName(const Handle(Geom_Surface)& s) {
  if (s->IsKind(STANDARD_TYPE(Geom_Plane))) return "plane";
  if (s->IsKind(STANDARD_TYPE(Geom_CylindricalSurface))) return "cylinder";
  if (s->IsKind(STANDARD_TYPE(Geom_ConicalSurface))) return "cone";
  if (s->IsKind(STANDARD_TYPE(Geom_SphericalSurface))) return "sphere";
  if (s->IsKind(STANDARD_TYPE(Geom_ToroidalSurface))) return "torus";
  if (s->IsKind(STANDARD_TYPE(Geom_BSplineSurface))) return "bspline";
  if (s->IsKind(STANDARD_TYPE(Geom_BezierSurface))) return "bezier";
  if (s->IsKind(STANDARD_TYPE(Geom_SurfaceOfRevolution))) return "revolution";
  if (s->IsKind(STANDARD_TYPE(Geom_SurfaceOfLinearExtrusion))) return "extrusion";
  if (s->IsKind(STANDARD_TYPE(Geom_OffsetSurface))) return "offset";
  return s->DynamicType()->Name();
}

BezierPatch toPatch(const Handle(Geom_BezierSurface)& b, int face, int k) {
  const int p = b->UDegree(), q = b->VDegree();
  std::vector<Vec3> pts;
  std::vector<double> w;
  pts.reserve(static_cast<std::size_t>((p + 1) * (q + 1)));
  const bool rational = b->IsURational() || b->IsVRational();
  for (int i = 1; i <= p + 1; ++i)
    for (int j = 1; j <= q + 1; ++j) {
      const gp_Pnt& P = b->Pole(i, j);
      pts.push_back({P.X(), P.Y(), P.Z()});
      if (rational) w.push_back(b->Weight(i, j));
    }
  return BezierPatch(p, q, std::move(pts), std::move(w),
                     "face " + std::to_string(face) + " patch " + std::to_string(k));
}

/// Shift a periodic parameter to the representative nearest `ref`.
double nearestPeriodic(double x, double ref, double period) {
  if (period <= 0) return x;
  return x - period * std::round((x - ref) / period);
}

/// The face parameters of a point P on the face's surface: the exact projection (GeomLib_Tool),
/// in each periodic direction the representative nearest (uc, vc).
Point2 projectToSurface(const Handle(Geom_Surface)& surf, const Vec3& P, double uc, double vc) {
  double u = 0, v = 0;
  try {
    GeomLib_Tool::Parameters(surf, gp_Pnt(P[0], P[1], P[2]), 1e300, u, v);
  } catch (const Standard_Failure&) {
  }
  if (surf->IsUPeriodic()) u = nearestPeriodic(u, uc, surf->UPeriod());
  if (surf->IsVPeriodic()) v = nearestPeriodic(v, vc, surf->VPeriod());
  return {u, v};
}

/// What the reader process hands back: the transferred shape and what the file lost on the way.
struct StepRead {
  TopoDS_Shape shape;
  FileLosses losses;
};

/// In the child: OCCT's reader and transfer, then the answer as bytes for the pipe:
/// 'O', facesLost and entitiesFailed (u64 each), a 0/1 "has a shape" byte, the shape (BinTools:
/// binary, so every double and the face order survive exactly); or 'E' and a ModelError message.
std::string readAndTransfer(const std::string& path) {
  try {
    STEPControl_Reader reader;
    if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) return "E" + path + ": OpenCASCADE cannot read this STEP file";
    // What the file declares, before the transfer: its shells' face references (an unresolved
    // one is read as a null entry) and its face entities; the load failures OpenCASCADE checked.
    std::size_t missingRefs = 0, faceEntities = 0;
    FileLosses losses;
    const Handle(Interface_InterfaceModel) stepModel = reader.Model();
    for (Standard_Integer i = 1; i <= stepModel->NbEntities(); ++i) {
      const Handle(Standard_Transient) e = stepModel->Value(i);
      if (e->IsKind(STANDARD_TYPE(StepShape_Face))) ++faceEntities;
      if (const auto cfs = Handle(StepShape_ConnectedFaceSet)::DownCast(e); !cfs.IsNull() && !cfs->CfsFaces().IsNull())
        for (Standard_Integer k = cfs->CfsFaces()->Lower(); k <= cfs->CfsFaces()->Upper(); ++k)
          missingRefs += cfs->CfsFaces()->Value(k).IsNull() ? 1 : 0;
    }
    const Interface_CheckIterator checks = reader.WS()->ModelCheckList();
    for (checks.Start(); checks.More(); checks.Next()) losses.entitiesFailed += checks.Value()->HasFailed() ? 1 : 0;
    reader.TransferRoots();
    const TopoDS_Shape shape = reader.OneShape();
    TopTools_IndexedMapOfShape transferred;
    if (!shape.IsNull()) TopExp::MapShapes(shape, TopAbs_FACE, transferred);
    const auto got = static_cast<std::size_t>(transferred.Extent());
    losses.facesLost = missingRefs + (faceEntities > got ? faceEntities - got : 0);
    std::ostringstream os(std::ios::binary);
    const std::uint64_t counts[2] = {losses.facesLost, losses.entitiesFailed};
    os.put('O');
    os.write(reinterpret_cast<const char*>(counts), sizeof counts);
    os.put(shape.IsNull() ? 0 : 1);
    if (!shape.IsNull()) BinTools::Write(shape, os);
    return std::move(os).str();
  } catch (const Standard_Failure& f) {
    return "E" + path + ": OpenCASCADE failed reading the STEP file (" + occtMessage(f) + ")";
  } catch (const std::exception& e) {
    return "E" + path + ": reading the STEP file failed (" + e.what() + ")";
  }
}

/// OCCT's reader in a child process (isolated_read.hpp): this process only parses the bytes the
/// child sends back.
StepRead readStepIsolated(const std::string& path) {
  const std::string bytes = readInChildProcess(path, "OpenCASCADE's STEP reader", [&] { return readAndTransfer(path); });
  StepRead out;
  std::uint64_t counts[2] = {0, 0};
  if (bytes.size() < 1 + sizeof counts) throw ModelError(path + ": the STEP reader process sent an unreadable answer");
  std::memcpy(counts, bytes.data(), sizeof counts);
  out.losses.facesLost = static_cast<std::size_t>(counts[0]);
  out.losses.entitiesFailed = static_cast<std::size_t>(counts[1]);
  if (bytes[sizeof counts] == 1) {
    try {
      std::istringstream is(bytes.substr(1 + sizeof counts), std::ios::binary);
      BinTools::Read(out.shape, is);
    } catch (const Standard_Failure& f) {
      throw ModelError(path + ": the shape from the STEP reader process does not read back (" + occtMessage(f) + ")");
    }
  }
  return out;
}

}  // namespace

void ModelBuilder::loadStep(Model& m, const std::string& path) {
  silenceOcct();
  {  // a STEP file ends with END-ISO-10303-21; — anything else was cut off
    std::ifstream in(path, std::ios::binary);
    in.seekg(0, std::ios::end);
    const auto size = static_cast<long long>(in.tellg());
    const long long tail = std::min<long long>(size, 4096);
    in.seekg(size - tail);
    std::string buf(static_cast<std::size_t>(tail), '\0');
    in.read(buf.data(), tail);
    if (buf.find("END-ISO-10303-21") == std::string::npos)
      throw ModelError(path + ": truncated STEP file (no END-ISO-10303-21; at the end)");
  }
  Model::Impl& I = impl(m);
  const StepRead read = readStepIsolated(path);
  I.shape = read.shape;
  ModelBuilder::losses(m) = read.losses;
  if (I.shape.IsNull()) throw ModelError(path + ": the STEP file has no shape");

  TopTools_DataMapOfShapeInteger faceNumber;
  for (TopExp_Explorer ex(I.shape, TopAbs_FACE); ex.More(); ex.Next()) {
    const TopoDS_Face f = TopoDS::Face(ex.Current());
    const int n = static_cast<int>(I.faces.size());
    if (!faceNumber.IsBound(f)) faceNumber.Bind(f, n);
    I.faces.push_back(f);
  }
  if (I.faces.empty()) throw ModelError(path + ": the STEP file has no faces");

  auto& faces = ModelBuilder::faces(m);
  auto& patches = ModelBuilder::patches(m);
  I.surfaces.resize(I.faces.size());
  I.faceTolerance.assign(I.faces.size(), 0.0);
  I.pcurveBounds.assign(I.faces.size(), ParamBox{});
  for (std::size_t fi = 0; fi < I.faces.size(); ++fi)
    for (TopExp_Explorer ex(I.faces[fi], TopAbs_EDGE); ex.More(); ex.Next())
      I.faceTolerance[fi] = std::max(I.faceTolerance[fi], BRep_Tool::Tolerance(TopoDS::Edge(ex.Current())));
  for (std::size_t fi = 0; fi < I.faces.size(); ++fi) {
    FaceInfo info;
    info.index = static_cast<int>(fi);
    const std::size_t firstPatch = patches.size();
    try {
      Handle(Geom_Surface) surf = BRep_Tool::Surface(I.faces[fi]);
      if (surf.IsNull()) throw ModelError("OpenCASCADE cannot read the face's surface");
      while (surf->IsKind(STANDARD_TYPE(Geom_RectangularTrimmedSurface)))
        surf = Handle(Geom_RectangularTrimmedSurface)::DownCast(surf)->BasisSurface();
      I.surfaces[fi] = surf;
      info.surfaceType = surfaceTypeName(surf);
      double u0, u1, v0, v1;
      BRepTools::UVBounds(I.faces[fi], u0, u1, v0, v1);
      I.pcurveBounds[fi] = {u0, u1, v0, v1};
      {  // a periodic direction spans at most one period; a B-spline face stays inside its surface
        double a0, a1, b0, b1;
        surf->Bounds(a0, a1, b0, b1);
        // A face closed around a periodic direction has bounds one period apart up to the
        // rounding of its pcurves (u in [-4e-13, 2 pi] from a boolean cut): such a range is the
        // whole period, started at the nearest multiple of it when it is that close to one.
        // GeomConvert cannot convert a full period that starts a rounding step away from its own
        // span ends (a zero-length first span: NCollection_Array2::Allocate).
        const auto wholePeriod = [](double& lo, double& hi, double period) {
          const double slack = 1e-9 * period;
          if (hi - lo < period - slack) return;
          const double k = std::round(lo / period) * period;
          if (std::abs(lo - k) <= slack) lo = k;
          hi = lo + period;
        };
        if (surf->IsUPeriodic()) wholePeriod(u0, u1, surf->UPeriod());
        if (surf->IsVPeriodic()) wholePeriod(v0, v1, surf->VPeriod());
        if (!surf->IsUPeriodic()) u0 = std::max(u0, a0), u1 = std::min(u1, a1);
        if (!surf->IsVPeriodic()) v0 = std::max(v0, b0), v1 = std::min(v1, b1);
      }
      info.bounds = {u0, u1, v0, v1};
      if (!(u1 > u0) || !(v1 > v0)) throw ModelError("empty parameter bounds");

      std::vector<Handle(Geom_BSplineSurface)> pieces;  // B-splines whose Bézier spans are the patches
      std::vector<ParamBox> pieceRanges;  // the face (u,v) range each piece was made for
      bool affine = true;
      if (info.surfaceType == "bspline") {
        Handle(Geom_BSplineSurface) bs = Handle(Geom_BSplineSurface)::DownCast(surf->Copy());
        // A face bound a hair away from a knot (pcurves ending 1.4e-8 past it) would leave a
        // sliver span after Segment(): a patch 3e-9 wide, on which marching crawls. Where that
        // sliver is no wider in 3D than the face's own edge tolerance (the accuracy the file
        // states for its trims), the bound is the knot.
        const auto snapToKnot = [&](double& bound, bool alongU) {
          const int n = alongU ? bs->NbUKnots() : bs->NbVKnots();
          for (int i = 1; i <= n; ++i) {
            const double k = alongU ? bs->UKnot(i) : bs->VKnot(i);
            if (k == bound) return;
            double speed = 0;
            for (int q = 0; q <= 8; ++q) {  // the speed across the knot line, sampled along it
              const double f = q / 8.0;
              gp_Pnt P;
              gp_Vec du, dv;
              bs->D1(alongU ? k : u0 + f * (u1 - u0), alongU ? v0 + f * (v1 - v0) : k, P, du, dv);
              speed = std::max(speed, (alongU ? du : dv).Magnitude());
            }
            if (std::abs(bound - k) * speed <= I.faceTolerance[fi]) {
              bound = k;
              return;
            }
          }
        };
        {
          double su0 = u0, su1 = u1, sv0 = v0, sv1 = v1;
          snapToKnot(su0, true);
          snapToKnot(su1, true);
          snapToKnot(sv0, false);
          snapToKnot(sv1, false);
          if (su1 > su0 && sv1 > sv0) u0 = su0, u1 = su1, v0 = sv0, v1 = sv1;  // (a face narrower than its tolerance keeps its bounds)
        }
        info.bounds = {u0, u1, v0, v1};
        double a0, a1, b0, b1;
        bs->Bounds(a0, a1, b0, b1);
        const double eps = 1e-12 * std::max({1.0, std::abs(a0), std::abs(a1), std::abs(b0), std::abs(b1)});
        if (u0 > a0 + eps || u1 < a1 - eps || v0 > b0 + eps || v1 < b1 - eps || bs->IsUPeriodic() ||
            bs->IsVPeriodic())
          bs->Segment(u0, u1, v0, v1);
        pieces.push_back(bs);
        pieceRanges.push_back({u0, u1, v0, v1});
      } else if (info.surfaceType == "bezier") {
        // A Bézier surface is one span over [0,1]²: convert, then cut at the face bounds.
        Handle(Geom_BSplineSurface) bs = GeomConvert::SurfaceToBSplineSurface(surf);
        bs->Segment(u0, u1, v0, v1);
        pieces.push_back(bs);
        pieceRanges.push_back({u0, u1, v0, v1});
      } else if (info.surfaceType == "plane" || info.surfaceType == "cylinder" || info.surfaceType == "cone" ||
                 info.surfaceType == "sphere" || info.surfaceType == "torus" || info.surfaceType == "revolution" ||
                 info.surfaceType == "extrusion") {
        // Infinite or periodic: trimmed to the face's UV bounds, then converted exactly (rational).
        // A periodic direction is converted in pieces of at most half a period: GeomConvert
        // does not keep the start of a (nearly) whole period (a torus face trimmed to
        // [1.3745, 1.3745 + 2 pi] came back over [1.4042, 1.4042 + 2 pi], so the face points in
        // [1.3745, 1.4042] were classified outside its trims and a curve there was lost), and
        // Geom_RectangularTrimmedSurface moves a range into its own period ([7.65, 10.80] comes
        // back as [1.37, 4.51]): each patch's face parameters are taken in the representative of
        // the range its piece was made for.
        const auto spans = [](double lo, double hi, bool periodic, double period) {
          const int n = periodic ? std::max(1, static_cast<int>(std::ceil((hi - lo) / (0.5 * period) - 1e-9))) : 1;
          std::vector<double> cuts;
          for (int i = 0; i <= n; ++i) cuts.push_back(i == n ? hi : lo + (hi - lo) * i / n);
          return cuts;
        };
        const std::vector<double> us = spans(u0, u1, surf->IsUPeriodic(), surf->IsUPeriodic() ? surf->UPeriod() : 0);
        const std::vector<double> vs = spans(v0, v1, surf->IsVPeriodic(), surf->IsVPeriodic() ? surf->VPeriod() : 0);
        for (std::size_t i = 0; i + 1 < us.size(); ++i)
          for (std::size_t j = 0; j + 1 < vs.size(); ++j) {
            Handle(Geom_RectangularTrimmedSurface) trimmed =
                new Geom_RectangularTrimmedSurface(surf, us[i], us[i + 1], vs[j], vs[j + 1]);
            pieces.push_back(GeomConvert::SurfaceToBSplineSurface(trimmed));
            pieceRanges.push_back({us[i], us[i + 1], vs[j], vs[j + 1]});
          }
        affine = false;  // conic arcs in rational form are not parametrised by angle
      } else {
        throw ModelError(info.surfaceType + " surface has no exact rational Bezier form");
      }
      int k = 0;
      for (std::size_t pi = 0; pi < pieces.size(); ++pi) {
        const Handle(Geom_BSplineSurface)& bs = pieces[pi];
        if (bs.IsNull()) throw ModelError("conversion to B-spline failed");
        double k0, k1, l0, l1;
        bs->Bounds(k0, k1, l0, l1);
        const ParamBox& range = pieceRanges[pi];
        // Non-affine patches: where in the piece's range the span lies (knots mapped linearly; only
        // used to choose the periodic representative of the projected corners, below).
        const auto inRange = [](double x, double a0, double a1, double b0, double b1) {
          return a1 > a0 ? b0 + (x - a0) / (a1 - a0) * (b1 - b0) : b0;
        };
        GeomConvert_BSplineSurfaceToBezierSurface conv(bs);
        const int nu = conv.NbUPatches(), nv = conv.NbVPatches();
        TColStd_Array1OfReal uk(1, nu + 1), vk(1, nv + 1);
        conv.UKnots(uk);
        conv.VKnots(vk);
        // Segment() on a periodic B-spline may return the range a whole number of periods away
        // from the face's (v in [160.0, 320.6] for a face trimmed in [-0.6, 160.0]): the knots are
        // shifted back, or the face's pcurves would classify every point of its patches outside.
        const auto unshift = [](TColStd_Array1OfReal& knots, double lo, bool periodic, double period) {
          if (!periodic || period <= 0) return;
          const double shift = std::round((knots(knots.Lower()) - lo) / period) * period;
          if (shift != 0)
            for (int i = knots.Lower(); i <= knots.Upper(); ++i) knots(i) -= shift;
        };
        if (affine) {
          unshift(uk, u0, surf->IsUPeriodic(), surf->IsUPeriodic() ? surf->UPeriod() : 0);
          unshift(vk, v0, surf->IsVPeriodic(), surf->IsVPeriodic() ? surf->VPeriod() : 0);
        }
        // A span of zero width (Segment() can leave one at a cut next to a knot: v in
        // [49.5341, 49.5341]) is a curve, not a piece of the face: its neighbours cover it.
        const double minU = 1e-12 * (k1 - k0), minV = 1e-12 * (l1 - l0);
        for (int i = 1; i <= nu; ++i)
          for (int j = 1; j <= nv; ++j) {
            if (!(uk(i + 1) - uk(i) > minU) || !(vk(j + 1) - vk(j) > minV)) continue;
            FacePatch fp;
            fp.patch = toPatch(conv.Patch(i, j), info.index, k);
            fp.face = info.index;
            fp.indexInFace = k++;
            fp.faceBox = {uk(i), uk(i + 1), vk(j), vk(j + 1)};
            if (!affine)
              fp.faceBox = {inRange(uk(i), k0, k1, range.u0, range.u1), inRange(uk(i + 1), k0, k1, range.u0, range.u1),
                            inRange(vk(j), l0, l1, range.v0, range.v1), inRange(vk(j + 1), l0, l1, range.v0, range.v1)};
            fp.affineMap = affine;
            patches.push_back(std::move(fp));
          }
      }
      // Non-affine patches (conic arcs in rational form, not parametrised by angle): the face box
      // is the span's knots in the piece's range. GeomConvert's conic conversions put the knots
      // at the arc ends' angles, so the box is exact; checked below where the corners' angles are
      // defined (not at a pole or apex), and the patch's centre must project into its box.
      for (std::size_t p = firstPatch; p < patches.size(); ++p) {
        const FacePatch& fp = patches[p];
        if (fp.affineMap) continue;
        const ParamBox& b = fp.faceBox;
        const double su = 1e-9 * (u1 - u0) + 1e-9 * (b.u1 - b.u0), sv = 1e-9 * (v1 - v0) + 1e-9 * (b.v1 - b.v0);
        const double uc = 0.5 * (b.u0 + b.u1), vc = 0.5 * (b.v0 + b.v1);
        const auto check = [&](double s, double t, double eu, double ev, bool exact) {
          const Point2 q = projectToSurface(surf, fp.patch.evaluate(s, t), uc, vc);
          gp_Pnt P;
          gp_Vec du, dv;
          surf->D1(q[0], q[1], P, du, dv);
          const double scale = std::max(1.0, fp.patch.maxAbsCoordinate());
          const bool uDefined = du.Magnitude() > 1e-9 * scale, vDefined = dv.Magnitude() > 1e-9 * scale;
          const bool bad = exact ? ((uDefined && std::abs(q[0] - eu) > su) || (vDefined && std::abs(q[1] - ev) > sv))
                                 : (q[0] < b.u0 - su || q[0] > b.u1 + su || q[1] < b.v0 - sv || q[1] > b.v1 + sv);
          if (bad)
            throw ModelError("patch " + std::to_string(fp.indexInFace) + " point (" + std::to_string(s) + "," +
                             std::to_string(t) + ") is not at its face parameters (conversion error)");
        };
        check(0, 0, b.u0, b.v0, true);
        check(1, 0, b.u1, b.v0, true);
        check(0, 1, b.u0, b.v1, true);
        check(1, 1, b.u1, b.v1, true);
        check(0.5, 0.5, uc, vc, false);
      }
      // Every patch must be its face: its face box inside the face's bounds, and (affine maps)
      // the face's surface at the mapped parameters the patch point. A conversion that moved the
      // parameters (a period, a reparametrisation) is an error here, reported with the face,
      // never a silently empty answer downstream.
      const double slackU = 1e-9 * (u1 - u0), slackV = 1e-9 * (v1 - v0);
      for (std::size_t p = firstPatch; p < patches.size(); ++p) {
        const ParamBox& b = patches[p].faceBox;
        if (!(b.u0 >= u0 - slackU && b.u1 <= u1 + slackU && b.v0 >= v0 - slackV && b.v1 <= v1 + slackV))
          throw ModelError("patch " + std::to_string(patches[p].indexInFace) +
                           " lies outside the face's parameter bounds (conversion error)");
      }
      for (std::size_t p = firstPatch; p < patches.size() && affine; ++p) {
        const FacePatch& fp = patches[p];
        const double scale = std::max(1.0, fp.patch.maxAbsCoordinate());
        for (const double st : {0.25, 0.5, 0.75}) {
          const Vec3 q = fp.patch.evaluate(st, 1 - st);
          const double u = fp.faceBox.u0 + st * (fp.faceBox.u1 - fp.faceBox.u0);
          const double v = fp.faceBox.v0 + (1 - st) * (fp.faceBox.v1 - fp.faceBox.v0);
          const gp_Pnt P = surf->Value(u, v);
          const double d = std::hypot(P.X() - q[0], P.Y() - q[1], P.Z() - q[2]);
          if (!(d <= 1e-9 * scale))
            throw ModelError("patch " + std::to_string(fp.indexInFace) + " is " + std::to_string(d) +
                             " from the face's surface at the same parameters (conversion error)");
        }
      }
    } catch (const Standard_Failure& f) {
      info.error = occtMessage(f);
    } catch (const std::exception& e) {
      info.error = e.what();
    }
    if (!info.error.empty()) patches.resize(firstPatch);
    for (std::size_t p = firstPatch; p < patches.size(); ++p) info.patches.push_back(p);
    faces.push_back(std::move(info));
  }
  for (const auto& p : patches) I.original.push_back(p.patch);
  // Trim polygons: deflection 1e-9 of the face's parameter extent, far below the (u,v) image of
  // any useful 3D tolerance, so only points in a thin shell around the trims need the exact classifier.
  I.trims.resize(I.faces.size());
  for (std::size_t fi = 0; fi < I.faces.size(); ++fi) {
    const ParamBox& b = faces[fi].bounds;
    const double extent = std::max(b.u1 - b.u0, b.v1 - b.v0);
    if (faces[fi].error.empty() && extent > 0) I.trims[fi] = TrimPolygon::build(I.faces[fi], 1e-9 * extent);
  }
  // Adjacency through shared edges (non-degenerate) and shared vertices.
  auto record = [&](TopAbs_ShapeEnum kind, std::set<std::pair<int, int>>& out) {
    TopTools_IndexedDataMapOfShapeListOfShape anc;
    TopExp::MapShapesAndAncestors(I.shape, kind, TopAbs_FACE, anc);
    for (int e = 1; e <= anc.Extent(); ++e) {
      if (kind == TopAbs_EDGE && BRep_Tool::Degenerated(TopoDS::Edge(anc.FindKey(e)))) continue;
      std::vector<int> ids;
      for (TopTools_ListOfShape::Iterator it(anc(e)); it.More(); it.Next())
        if (faceNumber.IsBound(it.Value())) ids.push_back(faceNumber.Find(it.Value()));
      for (std::size_t x = 0; x < ids.size(); ++x)
        for (std::size_t y = x + 1; y < ids.size(); ++y)
          if (ids[x] != ids[y]) out.insert({std::min(ids[x], ids[y]), std::max(ids[x], ids[y])});
    }
  };
  record(TopAbs_EDGE, I.edgeAdjacent);
  record(TopAbs_VERTEX, I.vertexAdjacent);
}

Point2 Model::faceParams(std::size_t patch, double s, double t) const {
  const FacePatch& fp = patches_[patch];
  const ParamBox& b = fp.faceBox;
  if (fp.affineMap) return {b.u0 + s * (b.u1 - b.u0), b.v0 + t * (b.v1 - b.v0)};
  // Exact projection of the untransformed patch point onto the face's analytic surface.
  const Handle(Geom_Surface)& surf = impl_->surfaces[static_cast<std::size_t>(fp.face)];
  return projectToSurface(surf, impl_->original[patch].evaluate(s, t), 0.5 * (b.u0 + b.u1), 0.5 * (b.v0 + b.v1));
}

TrimClass classifyStepFace(const Model::Impl& I, int face, double u, double v, double tol3d) {
  const auto f = static_cast<std::size_t>(face);
  gp_Pnt P;
  gp_Vec du, dv;
  I.surfaces[f]->D1(u, v, P, du, dv);
  // The band is tol3d in 3D in every direction: a (u,v) step of tol2d moves the point by at most
  // max(|S_u|, |S_v|)·tol2d·√2 to first order, so the faster direction sets it (the slower one
  // would let an OnBoundary point of an anisotropic face, a torus, lie 19 tol off the face).
  const double speed = std::max(std::hypot(du.Magnitude(), dv.Magnitude()), 1e-300);
  const double tol2d = std::min(tol3d / speed, 1e-3);
  const auto classifyAt = [&](double a, double b) {
    switch (I.trims[f].classify(a, b, tol2d)) {
      case TrimPolygon::Answer::Inside: return TrimClass::Inside;
      case TrimPolygon::Answer::Outside: return TrimClass::Outside;
      case TrimPolygon::Answer::OnBoundary: return TrimClass::OnBoundary;
      case TrimPolygon::Answer::Undecided: break;
    }
    BRepClass_FaceClassifier cls(I.faces[f], gp_Pnt2d(a, b), tol2d);
    switch (cls.State()) {
      case TopAbs_IN: return TrimClass::Inside;
      case TopAbs_ON: return TrimClass::OnBoundary;
      default: return TrimClass::Outside;
    }
  };
  // A periodic face's pcurves may span more than one period (a spherical pocket's face over u in
  // [-0.53, 6.43]): the same surface point then has two representatives inside the pcurves' box,
  // and it is on the face if either is. Inside wins over OnBoundary over Outside.
  const Handle(Geom_Surface)& s = I.surfaces[f];
  const ParamBox& pb = I.pcurveBounds[f];
  const double pu = s->IsUPeriodic() ? s->UPeriod() : 0, pv = s->IsVPeriodic() ? s->VPeriod() : 0;
  TrimClass best = classifyAt(u, v);  // the given representative first: the usual answer
  if (best == TrimClass::Inside || (pu == 0 && pv == 0)) return best;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) {
      if ((i == 0 && j == 0) || (i != 0 && pu == 0) || (j != 0 && pv == 0)) continue;
      const double a = u + i * pu, b = v + j * pv;
      if (a < pb.u0 - tol2d || a > pb.u1 + tol2d || b < pb.v0 - tol2d || b > pb.v1 + tol2d) continue;
      const TrimClass c = classifyAt(a, b);
      if (c == TrimClass::Inside) return c;
      if (c == TrimClass::OnBoundary) best = c;
    }
  return best;
}

Vec3 evaluateStepFace(const Model::Impl& I, int face, double u, double v) {
  const gp_Pnt P = I.surfaces[static_cast<std::size_t>(face)]->Value(u, v);
  const Vec3 x{P.X(), P.Y(), P.Z()};
  return I.transformed ? applyAffine(I.transform, x) : x;
}

const TopoDS_Shape& occtShape(const Model& m) { return m.impl().shape; }
const TopoDS_Face& occtFace(const Model& m, int face) { return m.impl().faces.at(static_cast<std::size_t>(face)); }

}  // namespace zonotrace::model
