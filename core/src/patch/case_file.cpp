#include "zonotrace/patch/case_file.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace zonotrace {
namespace {

using nlohmann::json;

const json& requireField(const json& j, const char* key, const std::string& field) {
  if (!j.is_object()) throw PatchError(field + ": expected a JSON object");
  auto it = j.find(key);
  if (it == j.end()) throw PatchError(field + "." + key + ": missing field");
  return *it;
}

double finiteNumber(const json& j, const std::string& field) {
  if (!j.is_number()) throw PatchError(field + ": expected a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw PatchError(field + ": not a finite number");
  return x;
}

int degreeValue(const json& j, const std::string& field) {
  if (!j.is_number_integer() && !j.is_number_unsigned())
    throw PatchError(field + ": expected an integer degree");
  const auto d = j.get<long long>();
  if (d < 1 || d > kMaxDegree)
    throw PatchError(field + ": degree must be in 1.." + std::to_string(kMaxDegree) + ", got " + std::to_string(d));
  return static_cast<int>(d);
}

/// An optional string field (absent or null: empty). json::value() would throw json::type_error
/// for a number, which is no PatchError (fuzz finding, tests/data/fuzz/case_json/name-number.json).
std::string optionalString(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return {};
  if (!it->is_string()) throw PatchError(std::string(key) + ": expected a string");
  return it->get<std::string>();
}

/// An optional count of the expectation (absent or null: 0). json::value("closed_loops", 0) threw
/// json::type_error for a string and converted 1e300 to int (undefined behaviour): fuzz findings.
int optionalCount(const json& e, const char* key) {
  const auto it = e.find(key);
  if (it == e.end() || it->is_null()) return 0;
  const std::string field = std::string("expect.") + key;
  if (!it->is_number_integer() && !it->is_number_unsigned()) throw PatchError(field + ": expected a non-negative integer");
  if (it->is_number_unsigned() ? it->get<std::uint64_t>() > 1'000'000'000u : (it->get<std::int64_t>() < 0 || it->get<std::int64_t>() > 1'000'000'000))
    throw PatchError(field + ": expected a non-negative integer up to 1e9");
  return static_cast<int>(it->get<std::int64_t>());
}

json parseFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw std::runtime_error(path + ": is a directory, not a file");
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {  // parse_error, and out_of_range 406 (number overflow, e.g. 1e999)
    throw std::runtime_error(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

}  // namespace

BezierPatch patchFromJson(const json& j, const std::string& field) {
  const json& degree = requireField(j, "degree", field);
  if (!degree.is_array() || degree.size() != 2)
    throw PatchError(field + ".degree: expected [p, q] (two integers)");
  const int p = degreeValue(degree[0], field + ".degree[0]");
  const int q = degreeValue(degree[1], field + ".degree[1]");
  const json& pts = requireField(j, "points", field);
  if (!pts.is_array()) throw PatchError(field + ".points: expected an array of [x,y,z]");
  const std::size_t expected = static_cast<std::size_t>(p + 1) * static_cast<std::size_t>(q + 1);
  if (pts.size() != expected)
    throw PatchError(field + ".points: degree [" + std::to_string(p) + "," + std::to_string(q) + "] needs " +
                     std::to_string(expected) + " control points, got " + std::to_string(pts.size()));
  std::vector<Vec3> points;
  points.reserve(expected);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const std::string f = field + ".points[" + std::to_string(k) + "]";
    if (!pts[k].is_array() || pts[k].size() != 3) throw PatchError(f + ": expected [x, y, z]");
    points.push_back({finiteNumber(pts[k][0], f + "[0]"), finiteNumber(pts[k][1], f + "[1]"),
                      finiteNumber(pts[k][2], f + "[2]")});
  }
  std::vector<double> weights;
  if (auto it = j.find("weights"); it != j.end() && !it->is_null()) {
    if (!it->is_array()) throw PatchError(field + ".weights: expected an array of numbers");
    for (std::size_t k = 0; k < it->size(); ++k)
      weights.push_back(finiteNumber((*it)[k], field + ".weights[" + std::to_string(k) + "]"));
  }
  return BezierPatch(p, q, std::move(points), std::move(weights), field);
}

json patchToJson(const BezierPatch& patch) {
  json j = {{"degree", {patch.degreeU(), patch.degreeV()}}, {"points", patch.points()}};
  if (patch.isRational()) j["weights"] = patch.weights();
  return j;
}

IntersectionCase caseFromJson(const json& j) {
  if (!j.is_object()) throw PatchError("case: expected a JSON object");
  IntersectionCase c;
  c.name = optionalString(j, "name");
  c.description = optionalString(j, "description");
  if (auto it = j.find("tolerance"); it != j.end() && !it->is_null()) {
    c.tolerance = finiteNumber(*it, "tolerance");
    if (!(c.tolerance > 0)) throw PatchError("tolerance: must be > 0");
  }
  c.a = patchFromJson(requireField(j, "a", "case"), "a");
  c.b = patchFromJson(requireField(j, "b", "case"), "b");
  if (auto it = j.find("expect"); it != j.end() && !it->is_null()) {
    if (!it->is_object()) throw PatchError("expect: expected a JSON object");
    CaseExpectation e;
    e.closedLoops = optionalCount(*it, "closed_loops");
    e.openCurves = optionalCount(*it, "open_curves");
    e.isolatedPoints = optionalCount(*it, "isolated_points");
    if (auto o = it->find("overlap"); o != it->end() && !o->is_null()) {
      if (!o->is_boolean()) throw PatchError("expect.overlap: expected true or false");
      e.overlap = o->get<bool>();
    }
    if (auto l = it->find("length"); l != it->end() && !l->is_null()) e.length = finiteNumber(*l, "expect.length");
    c.expect = e;
  }
  return c;
}

IntersectionCase readCaseFile(const std::string& path) {
  const json j = parseFile(path);
  if (j.is_object() && j.contains("degree") && !j.contains("a"))
    throw PatchError(path + ": holds a single patch, not a case; pass two patch files (A.json B.json)");
  try {
    return caseFromJson(j);
  } catch (const PatchError& e) {
    throw PatchError(path + ": " + e.what());
  }
}

BezierPatch readPatchFile(const std::string& path, const std::string& field) {
  const json j = parseFile(path);
  try {
    return patchFromJson(j, field);
  } catch (const PatchError& e) {
    throw PatchError(path + ": " + e.what());
  }
}

}  // namespace zonotrace
