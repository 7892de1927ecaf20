// bench_batch — the batch job on real models: faces, patches, candidate pairs after the broad
// phase vs all pairs, seconds, curves; the two-model job timed against OpenCASCADE's
// BRepAlgoAPI_Section; growth with model size: the screw against ONE model holding 1, 2, 4, 8 moved
// copies of it (a STEP compound written here), one job per count, each checked against the Section.
// Usage: bench_batch [zonotrace|occt] [--only models|growth|copies]... [--repeat N]
//   default: models and growth; copies = each growth copy alone (a diagnostic); --repeat N: fastest of N runs.
//   ZT_STEP_DIR: where the models are; ZT_BENCH_KEEP=1 keeps the written STEP compounds in the temp directory.
// Needs zonotrace::batch and OCCT (ZT_HAVE_BATCH); bench/CMakeLists.txt must link them:
//   if(TARGET zonotrace_batch AND name STREQUAL "bench_batch") ... (see bench/README.md "## Batch").
#include <cstdio>

#ifndef ZT_HAVE_BATCH
int main() {
  std::puts("bench_batch: built without zonotrace::batch (link it in bench/CMakeLists.txt); nothing to measure");
  return 0;
}
#else
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <BRepAdaptor_Curve.hxx>
#include <BRepAdaptor_Surface.hxx>
#include <BRepAlgoAPI_Section.hxx>
#include <BRepBndLib.hxx>
#include <Bnd_Box.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRep_Builder.hxx>
#include <GCPnts_AbscissaPoint.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Reader.hxx>
#include <STEPControl_Writer.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <gp_Ax1.hxx>
#include <gp_Cylinder.hxx>
#include <gp_Trsf.hxx>
#include <nlohmann/json.hpp>

#include "zonotrace/batch/batch.hpp"

using namespace zonotrace;

namespace {

std::string stepDir() {
  const char* e = std::getenv("ZT_STEP_DIR");
  return e != nullptr ? e : ZT_STEP_DIR;
}

/// Scratch files of this run (the pid keeps concurrent runs apart).
std::string scratch(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("zt_bench_batch_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

int repeat = 1;  ///< --repeat N: every job and every Section runs N times; the fastest wall time counts

struct Row {
  std::string name;
  nlohmann::json summary;
  double seconds = 0;
  double length = 0;  ///< total polyline length of every curve in the records
};

double polylineLength(const IntersectionCurve& c) {
  double L = 0;
  for (std::size_t k = 1; k < c.points.size(); ++k)
    L += std::hypot(c.points[k][0] - c.points[k - 1][0], c.points[k][1] - c.points[k - 1][1],
                    c.points[k][2] - c.points[k - 1][2]);
  if (c.closed && c.points.size() > 2) {
    const auto& a = c.points.front();
    const auto& b = c.points.back();
    L += std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  }
  return L;
}

Row run(const std::string& name, batch::JobOptions o) {
  o.output = scratch(std::to_string(std::hash<std::string>{}(name)) + ".jsonl");
  o.progress = batch::ProgressMode::None;
  Row r;
  r.name = name;
  r.seconds = INFINITY;
  for (int n = 0; n < repeat; ++n) {
    const auto t0 = std::chrono::steady_clock::now();
    std::ostringstream err;
    const int status = batch::runJob(o, err);
    r.seconds = std::min(r.seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (status == 1) {
      std::fprintf(stderr, "bench_batch: %s failed: %s", name.c_str(), err.str().c_str());
      std::exit(1);
    }
  }
  for (const auto& rj : batch::readRecords(o.output, &r.summary))
    for (const auto& c : batch::recordFromJson(rj).curves) r.length += polylineLength(c);
  std::filesystem::remove(o.output);
  return r;
}

/// The moved copy of the two-model rows: 20 degrees about (0.3,0.2,1) through the origin, then shifted.
gp_Trsf movedCopy() {
  gp_Trsf R;
  R.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0.3, 0.2, 1.0)), 20.0 * M_PI / 180.0);
  gp_Trsf T;
  T.SetTranslation(gp_Vec(2.1, 1.3, 3.7));
  return T * R;
}

/// The moved copy for a model other than the screw (whose copy above sits for its size): 20 degrees
/// about (0.3,0.2,1) through the bounding-box centre, then shifted by 3 % of the box diagonal, so the
/// copy interpenetrates the model whatever its size and placement.
gp_Trsf movedCopy(const TopoDS_Shape& s, const std::string& name) {
  if (name == "screw.step") return movedCopy();
  Bnd_Box box;
  BRepBndLib::Add(s, box);
  double x0, y0, z0, x1, y1, z1;
  box.Get(x0, y0, z0, x1, y1, z1);
  const gp_Pnt c(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1));
  const double diag = std::hypot(x1 - x0, y1 - y0, z1 - z0);
  gp_Trsf R;
  R.SetRotation(gp_Ax1(c, gp_Dir(0.3, 0.2, 1.0)), 20.0 * M_PI / 180.0);
  gp_Trsf T;
  T.SetTranslation(gp_Vec(gp_Dir(1.0, 0.5, 0.2)) * (0.03 * diag));
  return T * R;
}

/// The axis of the screw's shank (its one cylindrical face).
gp_Ax1 screwAxis(const TopoDS_Shape& s) {
  for (TopExp_Explorer ex(s, TopAbs_FACE); ex.More(); ex.Next()) {
    const BRepAdaptor_Surface surf(TopoDS::Face(ex.Current()));
    if (surf.GetType() == GeomAbs_Cylinder) return surf.Cylinder().Axis();
  }
  throw std::runtime_error("screw.step has no cylindrical face");
}

/// Copy i of the growth rows: the moved copy, then turned about A's axis by 360°·i/8. A is (nearly)
/// symmetric about that axis, so every copy meets A about as the moved copy does.
gp_Trsf growthPlacement(const gp_Ax1& axisA, int i) {
  gp_Trsf R;
  R.SetRotation(axisA, 2.0 * M_PI * i / 8.0);
  return R * movedCopy();
}

model::AffineMap toMap(const gp_Trsf& T) {
  model::AffineMap m{};
  for (int r = 1; r <= 3; ++r)
    for (int c = 1; c <= 4; ++c) m[static_cast<std::size_t>(4 * (r - 1) + c - 1)] = T.Value(r, c);
  return m;
}

TopoDS_Shape readStep(const std::string& file) {
  STEPControl_Reader rd;
  if (rd.ReadFile(file.c_str()) != IFSelect_RetDone) throw std::runtime_error(file + ": cannot read");
  rd.TransferRoots();
  return rd.OneShape();
}

struct SectionResult {
  double seconds = 0, length = 0;
  int edges = 0;
};

/// OpenCASCADE's answer on the same shapes (approximation on), timed without reading the files.
SectionResult section(const TopoDS_Shape& a, const TopoDS_Shape& b) {
  SectionResult r;
  r.seconds = INFINITY;
  TopoDS_Shape result;
  for (int n = 0; n < repeat; ++n) {
    const auto t0 = std::chrono::steady_clock::now();
    BRepAlgoAPI_Section sec(a, b, false);
    sec.Approximation(true);
    sec.Build();
    r.seconds = std::min(r.seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (!sec.IsDone()) throw std::runtime_error("BRepAlgoAPI_Section failed");
    result = sec.Shape();
  }
  for (TopExp_Explorer ex(result, TopAbs_EDGE); ex.More(); ex.Next()) {
    const BRepAdaptor_Curve c(TopoDS::Edge(ex.Current()));
    r.length += GCPnts_AbscissaPoint::Length(c);
    ++r.edges;
  }
  return r;
}

/// |ours - Section| / Section, or "-" when the Section is empty.
std::string relDiff(double ours, double occt) {
  if (!(occt > 0)) return ours > 0 ? "inf" : "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e", std::abs(ours - occt) / occt);
  return buf;
}

int incomplete(const nlohmann::json& s) { return s.value("incomplete", 0) + s.value("error", 0); }

void models(batch::Engine engine) {
  std::printf("| job | faces | patches | face pairs: candidates / all | patch pairs: candidates / all | curves | incomplete | seconds |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::vector<Row> rows;
  for (const char* m : {"screw.step", "linkrods.step"}) {
    batch::JobOptions o;
    o.modelA = stepDir() + "/" + m;
    o.engine = engine;
    rows.push_back(run(std::string(m) + " (one model)", o));
    o.transformB = toMap(movedCopy(readStep(o.modelA), m));
    rows.push_back(run(std::string(m) + " x moved copy", o));
  }
  for (const auto& r : rows) {
    const auto& s = r.summary;
    std::printf("| %s | %d | %d | %d / %d | %d / %d | %d | %d | %.2f |\n", r.name.c_str(), s.value("faces_a", 0),
                s.value("patches_a", 0), s.value("candidate_face_pairs", 0), s.value("all_face_pairs", 0),
                s.value("candidate_patch_pairs", 0), s.value("all_patch_pairs", 0), s.value("curves", 0),
                incomplete(s), r.seconds);
  }
  // Against BRepAlgoAPI_Section: the model and its moved copy.
  std::printf("\n| model x moved copy | length | Section length | relative difference | batch s | Section s | ratio |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  for (std::size_t i = 1; i < rows.size(); i += 2) {
    const std::string name = i == 1 ? "screw.step" : "linkrods.step";
    const TopoDS_Shape s = readStep(stepDir() + "/" + name);
    const TopoDS_Shape moved = BRepBuilderAPI_Transform(s, movedCopy(s, name), true).Shape();
    const SectionResult sec = section(s, moved);
    std::printf("| %s | %.3f | %.3f | %s | %.2f | %.3f | %.1f |\n", rows[i].name.c_str(), rows[i].length,
                sec.length, relDiff(rows[i].length, sec.length).c_str(), rows[i].seconds, sec.seconds,
                rows[i].seconds / sec.seconds);
  }
}

// Growth: the screw (model A) against ONE model B holding k moved copies of it — one job per k.
void growth(batch::Engine engine) {
  const std::string fileA = stepDir() + "/screw.step";
  const TopoDS_Shape A = readStep(fileA);
  const gp_Ax1 axis = screwAxis(A);
  std::printf("\nscrew.step against k copies in one STEP compound; copy i = the moved copy turned 360°·i/8 about the "
              "screw's axis.\nSection length of the screw against each copy alone:");
  for (int i = 0; i < 8; ++i)
    std::printf(" %.3f", section(A, BRepBuilderAPI_Transform(A, growthPlacement(axis, i), true).Shape()).length);
  std::printf("\n\n");
  std::printf("| copies | faces of B | patches of B | face pairs: candidates / all | patch pairs: candidates / all | "
              "curves | incomplete | length | Section length | relative difference | batch s | Section s | ratio |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (int k : {1, 2, 4, 8}) {
    BRep_Builder bb;
    TopoDS_Compound copies;
    bb.MakeCompound(copies);
    for (int i = 0; i < k; ++i) bb.Add(copies, BRepBuilderAPI_Transform(A, growthPlacement(axis, i), true).Shape());
    const std::string fileB = scratch("copies" + std::to_string(k) + ".step");
    STEPControl_Writer w;
    if (w.Transfer(copies, STEPControl_AsIs) != IFSelect_RetDone || w.Write(fileB.c_str()) != IFSelect_RetDone)
      throw std::runtime_error(fileB + ": cannot write");
    batch::JobOptions o;
    o.modelA = fileA;
    o.modelB = fileB;
    o.engine = engine;
    const Row r = run("copies" + std::to_string(k), o);
    const SectionResult sec = section(A, readStep(fileB));  // the shapes the job read
    if (std::getenv("ZT_BENCH_KEEP") == nullptr) std::filesystem::remove(fileB);  // set: keep it for the CLI
    const auto& s = r.summary;
    std::printf("| %d | %d | %d | %d / %d | %d / %d | %d | %d | %.3f | %.3f | %s | %.2f | %.3f | %.1f |\n", k,
                s.value("faces_b", 0), s.value("patches_b", 0), s.value("candidate_face_pairs", 0),
                s.value("all_face_pairs", 0), s.value("candidate_patch_pairs", 0), s.value("all_patch_pairs", 0),
                s.value("curves", 0), incomplete(s), r.length, sec.length, relDiff(r.length, sec.length).c_str(),
                r.seconds, sec.seconds, r.seconds / sec.seconds);
    std::fflush(stdout);
  }
}

// Diagnostic (only with --only copies): each copy of the growth rows alone, as its own two-model job.
void copies(batch::Engine engine) {
  const std::string fileA = stepDir() + "/screw.step";
  const TopoDS_Shape A = readStep(fileA);
  const gp_Ax1 axis = screwAxis(A);
  std::printf("| copy | face pairs | curves | incomplete | length | Section length | relative difference | batch s |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (int i = 0; i < 8; ++i) {
    batch::JobOptions o;
    o.modelA = fileA;
    o.engine = engine;
    o.transformB = toMap(growthPlacement(axis, i));
    const Row r = run("copy" + std::to_string(i), o);
    const SectionResult sec = section(A, BRepBuilderAPI_Transform(A, growthPlacement(axis, i), true).Shape());
    const auto& s = r.summary;
    std::printf("| %d | %d | %d | %d | %.3f | %.3f | %s | %.2f |\n", i, s.value("candidate_face_pairs", 0),
                s.value("curves", 0), incomplete(s), r.length, sec.length, relDiff(r.length, sec.length).c_str(),
                r.seconds);
    std::fflush(stdout);
  }
}

[[noreturn]] void usage() {
  std::fputs("usage: bench_batch [zonotrace|occt] [--only models|growth|copies]... [--repeat N]\n", stderr);
  std::exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  batch::Engine engine = batch::Engine::Zonotrace;
  std::set<std::string> only;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--only" && i + 1 < argc) {
        const std::string what = argv[++i];
        if (what != "models" && what != "growth" && what != "copies") usage();
        only.insert(what);
      } else if (a == "--repeat" && i + 1 < argc) {
        repeat = std::max(1, std::atoi(argv[++i]));
      } else if (a.rfind("--", 0) == 0) {
        usage();
      } else {
        engine = batch::parseEngine(a);
      }
    }
  } catch (const std::invalid_argument&) {
    usage();
  }
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));  // the STEP reader/writer chatter
  std::printf("engine %s, tolerance 1e-6, threads %u, fastest of %d run(s)\n\n", batch::toString(engine),
              std::thread::hardware_concurrency(), repeat);
  try {
    if (only.empty() || only.count("models") != 0) models(engine);
    if (only.empty() || only.count("growth") != 0) growth(engine);
    if (only.count("copies") != 0) copies(engine);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_batch: %s\n", e.what());
    return 1;
  }
  return 0;
}
#endif
