// The certified splines in the writers (write.hpp): glTF nodes "curve K spline" sampled at
// WriteOptions::splineSamples per segment, the vtm block "splines" (knots with the whole spline
// data, and the samples), nothing when there are no splines. The polyline nodes and blocks are
// unchanged by them.
#include <gtest/gtest.h>
#include <tiny_gltf.h>  // Debian's shared tinygltf: no TINYGLTF_IMPLEMENTATION

#include <algorithm>
#include <sstream>
#include <string>

#include "io_fixtures.hpp"
#include "zonotrace/io/read.hpp"
#include "zonotrace/io/write.hpp"
#include "zonotrace/trace/intersect.hpp"

using namespace zt_io_test;
using namespace zonotrace::io;

namespace {

// The paraboloid against the plane z = 0.25 (the circle of radius 1/2), traced with splines.
struct Traced {
  BezierPatch a = paraboloid(), b = horizontalPlane(0.25);
  IntersectionResult r;
  Traced() {
    IntersectOptions o;
    o.tolerance = 1e-6;
    o.splines = true;
    r = intersect(a, b, o);
  }
};

const Traced& traced() {
  static const Traced t;
  return t;
}

tinygltf::Model loadGltf(const std::string& bytes) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), ""))
      << err;
  return model;
}

const tinygltf::Node* node(const tinygltf::Model& m, const std::string& name) {
  for (const auto& n : m.nodes)
    if (n.name == name) return &n;
  return nullptr;
}

}  // namespace

TEST(SplineOutput, GltfDrawsEachSplineSampled) {
  const Traced& t = traced();
  ASSERT_EQ(t.r.curves.size(), 1u);
  const CurveSpline& s = t.r.curves[0].spline;
  ASSERT_GE(s.segments(), 1u);
  for (int samples : {16, 3}) {
    WriteOptions wo;
    wo.splineSamples = samples;
    std::ostringstream os;
    write(t.r, OutputFormat::Gltf, wo, os);
    const tinygltf::Model m = loadGltf(os.str());
    const tinygltf::Node* n = node(m, "curve 0 spline");
    ASSERT_NE(n, nullptr);
    const auto& prim = m.meshes.at(static_cast<std::size_t>(n->mesh)).primitives.at(0);
    EXPECT_EQ(prim.mode, TINYGLTF_MODE_LINE_STRIP);
    EXPECT_EQ(m.accessors.at(static_cast<std::size_t>(prim.attributes.at("POSITION"))).count,
              static_cast<std::size_t>(samples) * s.segments() + 1);
    EXPECT_TRUE(prim.attributes.count("_UV_A") && prim.attributes.count("_ST_B"));
    // The polyline node is still the traced vertices.
    const tinygltf::Node* poly = node(m, "curve 0 (closed)");
    ASSERT_NE(poly, nullptr);
    const auto& pp = m.meshes.at(static_cast<std::size_t>(poly->mesh)).primitives.at(0);
    EXPECT_EQ(m.accessors.at(static_cast<std::size_t>(pp.attributes.at("POSITION"))).count, t.r.curves[0].points.size());
  }
  WriteOptions none;
  none.splineSamples = 0;
  std::ostringstream os;
  write(t.r, OutputFormat::Gltf, none, os);
  EXPECT_EQ(node(loadGltf(os.str()), "curve 0 spline"), nullptr);
}

TEST(SplineOutput, VtmBlockCarriesTheKnotsAndSamples) {
  const Traced& t = traced();
  const CurveSpline& s = t.r.curves.at(0).spline;
  TempDir dir;
  WriteOptions wo;
  wo.splineSamples = 8;
  const std::string path = dir.file("s.vtm");
  writeFile(t.r, OutputFormat::Vtm, wo, path);
  const VtmContents vtm = readVtmFile(path);
  const VtmPolyBlock* b = vtm.find("splines");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->verts, static_cast<long>(s.tau.size()));
  EXPECT_EQ(b->lines, 1);
  EXPECT_EQ(b->points, static_cast<long>(s.tau.size() + 8 * s.segments() + 1));
  for (const char* a : {"uv_a", "st_b", "tau", "tangent", "uv_a_tangent", "st_b_tangent", "curve_id", "vertex"})
    EXPECT_NE(std::find(b->pointArrays.begin(), b->pointArrays.end(), a), b->pointArrays.end()) << a;
  // The knots carry the spline exactly (double arrays).
  const auto& tau = b->pointData.at("tau");
  const auto& tan = b->pointData.at("tangent");
  for (std::size_t k = 0; k < s.tau.size(); ++k) {
    EXPECT_EQ(tau[k], s.tau[k]);
    EXPECT_EQ(tan[3 * k], s.tangents[k][0]);
    EXPECT_EQ(b->coordinates[k], s.points[k]);
  }
  // The curves block read back is still the polyline.
  EXPECT_EQ(vtm.curves.curves.at(0).points, t.r.curves[0].points);
  // No splines, no block.
  IntersectionResult plain = t.r;
  plain.curves[0].spline = {};
  const std::string p2 = dir.file("p.vtm");
  writeFile(plain, OutputFormat::Vtm, wo, p2);
  EXPECT_EQ(readVtmFile(p2).find("splines"), nullptr);
}
