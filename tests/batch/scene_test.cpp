// The picture of a batch job: Model::tessellateFace (trims, orientation, transform) and the scene
// written by `zonotrace batch -o OUT.vtm|OUT.glb` (blocks / nodes per face and per face pair).
#include <gtest/gtest.h>

#include <BRepAlgoAPI_Cut.hxx>
#include <gp_Ax2.hxx>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "batch_support.hpp"
#include "zonotrace/io/read.hpp"
#include "zonotrace/model/model.hpp"

using namespace zonotrace;
using zt_test::runCli;
using zt_test::scratch;

namespace {

// As in job_test.cpp: the box against a moved, rotated cylinder (curves on several face pairs).
const std::string kMove = "0.8,-0.6,0,0.9,0.6,0.8,0,0.7,0,0,1,-0.5";

std::string job(const std::string& out) {
  return "batch " + zt_test::boxStep() + " " + zt_test::cylinderStep() +
         " --engine occt --progress none --transform-b " + kMove + " -o " + out;
}

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double area(const model::FaceMesh& m) {
  double s = 0;
  for (const auto& t : m.triangles) {
    const Vec3 c = cross(sub(m.positions[t[1]], m.positions[t[0]]), sub(m.positions[t[2]], m.positions[t[0]]));
    s += 0.5 * std::sqrt(dot(c, c));
  }
  return s;
}

/// Every triangle's winding agrees with its vertex normals, and every normal is unit.
void expectConsistentOrientation(const model::FaceMesh& m, const std::string& what) {
  ASSERT_EQ(m.normals.size(), m.positions.size()) << what;
  ASSERT_EQ(m.params.size(), m.positions.size()) << what;
  for (const auto& n : m.normals) EXPECT_NEAR(dot(n, n), 1.0, 1e-9) << what;
  for (const auto& t : m.triangles) {
    const Vec3 c = cross(sub(m.positions[t[1]], m.positions[t[0]]), sub(m.positions[t[2]], m.positions[t[0]]));
    EXPECT_GT(dot(c, m.normals[t[0]]), 0.0) << what;
  }
}

TEST(ModelTessellateFace, BoxFacesPointOutward) {
  const model::Model box = model::Model::load(zt_test::boxStep());  // [0,2]×[0,1.5]×[0,1]
  const Vec3 centre{1.0, 0.75, 0.5};
  double total = 0;
  for (const auto& f : box.faces()) {
    const model::FaceMesh m = box.tessellateFace(f.index, 1e-3);
    ASSERT_GE(m.triangles.size(), 2u) << f.index;
    expectConsistentOrientation(m, "face " + std::to_string(f.index));
    for (std::size_t k = 0; k < m.positions.size(); ++k)
      EXPECT_GT(dot(m.normals[k], sub(m.positions[k], centre)), 0.0) << "face " << f.index << " normal points inward";
    // The (u,v) of each vertex is the face's own: evaluating the face there gives the vertex.
    for (std::size_t k = 0; k < m.positions.size(); ++k) {
      const Vec3 p = box.evaluateFace(f.index, m.params[k][0], m.params[k][1]);
      EXPECT_NEAR(std::sqrt(dot(sub(p, m.positions[k]), sub(p, m.positions[k]))), 0.0, 1e-9);
    }
    total += area(m);
  }
  EXPECT_NEAR(total, 2 * (2 * 1.5 + 2 * 1 + 1.5 * 1), 1e-9);
  EXPECT_THROW(box.tessellateFace(6, 1e-3), model::ModelError);
  EXPECT_THROW(box.tessellateFace(0, 0.0), model::ModelError);
}

TEST(ModelTessellateFace, TrimsAndTransformAreApplied) {
  // A box with a through hole of radius 0.4 along z: its top and bottom faces are trimmed.
  const std::string path = scratch("holed_box.step").string();
  if (!std::filesystem::exists(path)) {
    const TopoDS_Shape box = BRepPrimAPI_MakeBox(2.0, 1.5, 1.0).Shape();
    const TopoDS_Shape pin = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(1.0, 0.75, -0.5), gp_Dir(0, 0, 1)), 0.4, 2.0).Shape();
    STEPControl_Writer w;
    w.Transfer(BRepAlgoAPI_Cut(box, pin).Shape(), STEPControl_AsIs);
    w.Write(path.c_str());
  }
  model::Model m = model::Model::load(path);
  const model::AffineMap t = model::parseAffineMap(kMove);
  m.transform(t);
  const double hole = M_PI * 0.4 * 0.4;
  int holedPlanes = 0;
  for (const auto& f : m.faces()) {
    const model::FaceMesh mesh = m.tessellateFace(f.index, 1e-4);
    ASSERT_FALSE(mesh.triangles.empty()) << f.index;
    expectConsistentOrientation(mesh, "face " + std::to_string(f.index));
    // Back to the box's frame: x = Rᵀ (x' - t).
    for (const auto& x : mesh.positions) {
      const Vec3 d{x[0] - t[3], x[1] - t[7], x[2] - t[11]};
      const Vec3 p{t[0] * d[0] + t[4] * d[1] + t[8] * d[2], t[1] * d[0] + t[5] * d[1] + t[9] * d[2],
                   t[2] * d[0] + t[6] * d[1] + t[10] * d[2]};
      EXPECT_GT(p[0], -1e-7);
      EXPECT_LT(p[0], 2 + 1e-7);
      EXPECT_GT(p[1], -1e-7);
      EXPECT_LT(p[1], 1.5 + 1e-7);
      EXPECT_GT(p[2], -1e-7);
      EXPECT_LT(p[2], 1 + 1e-7);
      const double r = std::hypot(p[0] - 1.0, p[1] - 0.75);
      EXPECT_GT(r, 0.4 - 1e-4) << "a vertex inside the hole: the trim was not applied";
    }
    if (f.surfaceType == "plane" && std::abs(area(mesh) - (3.0 - hole)) < 1e-3) ++holedPlanes;
  }
  EXPECT_EQ(holedPlanes, 2);  // top and bottom: 2×1.5 minus the hole (chords: within 1e-3)
}

/// Total points of a record's curves and isolated points (the vtp layout repeats no point).
std::size_t recordPoints(const nlohmann::json& r) {
  std::size_t n = 0;
  for (const auto& c : r["curves"]) n += c["points"].size();
  return n + r.value("isolated_points", nlohmann::json::array()).size();
}

bool hasCurves(const nlohmann::json& r) {
  return !r["curves"].empty() || !r.value("isolated_points", nlohmann::json::array()).empty();
}

TEST(BatchScene, VtmHasAFaceBlockPerFaceAndACurveBlockPerPair) {
  const auto out = scratch("scene_blocks.vtm").string();
  std::filesystem::remove(out);
  const auto run = runCli(job(out), "scene_blocks");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto records = batch::readRecords(out + ".jsonl");
  const auto blocks = io::readVtmBlocks(out);
  std::map<std::string, const io::VtmPolyBlock*> byName;
  for (const auto& b : blocks) byName[b.name] = &b;

  const model::Model a = model::Model::load(zt_test::boxStep());
  const model::Model b = model::Model::load(zt_test::cylinderStep());
  std::size_t faceBlocks = 0;
  for (const auto& [name, m] : {std::pair{std::string("model_a"), &a}, std::pair{std::string("model_b"), &b}})
    for (const auto& f : m->faces()) {
      const std::string key = name + "/face " + std::to_string(f.index);
      ASSERT_TRUE(byName.count(key)) << key;
      const io::VtmPolyBlock& blk = *byName[key];
      EXPECT_GT(blk.polys, 0) << key;
      EXPECT_EQ(blk.cellData.at("face"), std::vector<double>(static_cast<std::size_t>(blk.polys), f.index)) << key;
      for (const char* arr : {"face", "surface_type", "model"})
        EXPECT_NE(std::find(blk.fieldArrays.begin(), blk.fieldArrays.end(), arr), blk.fieldArrays.end()) << key << " " << arr;
      EXPECT_EQ(blk.pointData.at("uv").size(), 2 * static_cast<std::size_t>(blk.points)) << key;
      ++faceBlocks;
    }

  std::size_t pairBlocks = 0, withCurves = 0;
  for (const auto& r : records) {
    const std::string key = "curves/faces " + r["face_a"].dump() + "-" + r["face_b"].dump();
    if (!hasCurves(r)) {
      EXPECT_FALSE(byName.count(key)) << key << " has no curves, so no block";
      continue;
    }
    ++withCurves;
    ASSERT_TRUE(byName.count(key)) << key;
    const io::VtmPolyBlock& blk = *byName[key];
    EXPECT_EQ(static_cast<std::size_t>(blk.points), recordPoints(r)) << key;
    EXPECT_EQ(static_cast<std::size_t>(blk.lines), r["curves"].size()) << key;
    for (const char* arr : {"uv_a", "st_b"})
      EXPECT_EQ(blk.pointData.at(arr).size(), 2 * static_cast<std::size_t>(blk.points)) << key << " " << arr;
    for (const char* arr : {"closed", "tangential"}) EXPECT_TRUE(blk.cellData.count(arr)) << key << " " << arr;
    for (const char* arr : {"status", "pair_status", "face_a", "face_b"})
      EXPECT_NE(std::find(blk.fieldArrays.begin(), blk.fieldArrays.end(), arr), blk.fieldArrays.end()) << key << " " << arr;
  }
  for (const auto& blk : blocks) pairBlocks += blk.name.rfind("curves/", 0) == 0 ? 1 : 0;
  EXPECT_GT(withCurves, 0u);
  EXPECT_EQ(pairBlocks, withCurves);
  // The wires: one polyline each, as the summary lists them.
  nlohmann::json sum;
  batch::readRecords(out + ".jsonl", &sum);
  ASSERT_TRUE(byName.count("wires"));
  const io::VtmPolyBlock& wires = *byName["wires"];
  const auto& listed = sum.at("wires").at("wires");
  ASSERT_EQ(static_cast<std::size_t>(wires.lines), listed.size());
  for (std::size_t w = 0; w < listed.size(); ++w) {
    EXPECT_EQ(wires.cellData.at("wire")[w], static_cast<double>(w));
    EXPECT_EQ(wires.cellData.at("closed")[w], listed[w].at("closed").get<bool>() ? 1.0 : 0.0);
    EXPECT_EQ(wires.cellData.at("pieces")[w], static_cast<double>(listed[w].at("pieces").size()));
  }
  EXPECT_EQ(blocks.size(), faceBlocks + pairBlocks + 1);  // nothing else
}

TEST(BatchScene, OneModelJobHasNoModelB) {
  const auto out = scratch("scene_self.vtm").string();
  ASSERT_EQ(runCli("batch " + zt_test::boxStep() + " --engine occt --progress none -o " + out, "scene_self").status, 0);
  const auto blocks = io::readVtmBlocks(out);
  std::size_t faces = 0;
  for (const auto& b : blocks) {
    EXPECT_NE(b.name.rfind("model_b/", 0), 0u) << b.name;
    faces += b.name.rfind("model_a/face ", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(faces, 6u);
}

/// The JSON chunk of a .glb.
nlohmann::json glbJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0) return nullptr;
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return nlohmann::json::parse(bytes.substr(20, length));
}

TEST(BatchScene, GlbIsValidWithANodePerFaceAndPair) {
  const auto out = scratch("scene_nodes.glb").string();
  std::filesystem::remove(out);
  const auto run = runCli(job(out), "scene_nodes");
  ASSERT_EQ(run.status, 0) << run.err;
  const nlohmann::json g = glbJson(out);
  ASSERT_TRUE(g.is_object()) << out << " is not a GLB";
  const auto& nodes = g["nodes"];
  auto node = [&](const std::string& name) -> const nlohmann::json* {
    for (const auto& n : nodes)
      if (n.value("name", "") == name) return &n;
    return nullptr;
  };
  const auto* root = node("zonotrace batch");
  ASSERT_NE(root, nullptr);
  EXPECT_EQ(root->at("children").size(), 4u);  // model_a, model_b, curves, wires
  const nlohmann::json* wires = node("wires");
  ASSERT_NE(wires, nullptr);
  nlohmann::json sum;
  batch::readRecords(out + ".jsonl", &sum);
  EXPECT_EQ(g["meshes"][wires->at("mesh").get<std::size_t>()]["primitives"].size(), sum.at("wires").at("count").get<std::size_t>());
  EXPECT_EQ(root->at("translation").size(), 3u);
  const auto* ma = node("model_a");
  const auto* mb = node("model_b");
  const auto* curves = node("curves");
  ASSERT_TRUE(ma && mb && curves);
  EXPECT_EQ(ma->at("children").size(), 6u);
  EXPECT_EQ(mb->at("children").size(), 3u);
  std::size_t withCurves = 0;
  for (const auto& r : batch::readRecords(out + ".jsonl")) withCurves += hasCurves(r) ? 1 : 0;
  EXPECT_GT(withCurves, 0u);
  EXPECT_EQ(curves->at("children").size(), withCurves);
  for (const auto& i : ma->at("children")) {
    const auto& prim = g["meshes"][nodes[i.get<std::size_t>()]["mesh"].get<std::size_t>()]["primitives"][0];
    EXPECT_EQ(prim.value("mode", 4), 4);  // TRIANGLES
    EXPECT_TRUE(prim["attributes"].contains("NORMAL"));
  }
  for (const auto& i : curves->at("children"))
    for (const auto& prim : g["meshes"][nodes[i.get<std::size_t>()]["mesh"].get<std::size_t>()]["primitives"])
      EXPECT_TRUE(prim["mode"] == 2 || prim["mode"] == 3 || prim["mode"] == 0) << prim.dump();

  // The Khronos glTF-Validator: no errors, no warnings.
  const auto tools = std::filesystem::path(ZT_EXAMPLES_DIR).parent_path() / "tools" / "gltf-validator";
  ASSERT_TRUE(std::filesystem::exists(tools / "node_modules" / "gltf-validator"))
      << "the glTF-Validator is not installed: run scripts/setup (npm ci --prefix tools/gltf-validator)";
  const std::string cmd = "node '" + (tools / "validate.js").string() + "' '" + out + "' 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) output.append(buf, n);
  pclose(pipe);
  const nlohmann::json report = nlohmann::json::parse(output, nullptr, false);
  ASSERT_TRUE(report.is_object()) << output;
  EXPECT_EQ(report.value("numErrors", -1), 0) << report.dump(1);
  EXPECT_EQ(report.value("numWarnings", -1), 0) << report.dump(1);
}

TEST(BatchScene, VtpStaysTheCurvesOnly) {
  const auto out = scratch("scene_curves.vtp").string();
  ASSERT_EQ(runCli(job(out), "scene_vtp").status, 0);
  std::size_t points = 0;
  for (const auto& r : batch::readRecords(out + ".jsonl")) points += recordPoints(r);
  const IntersectionResult back = io::readVtpFile(out);
  std::size_t got = back.isolatedPoints.size();
  for (const auto& c : back.curves) got += c.points.size();
  EXPECT_EQ(got, points);
}

}  // namespace
