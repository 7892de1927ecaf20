// Fuzz target: the case/patch JSON reader (core/src/patch/case_file.cpp).
#include <nlohmann/json.hpp>

#include "targets.hpp"
#include "zonotrace/patch/case_file.hpp"

namespace zonotrace::fuzz {
namespace {

void requireSame(const BezierPatch& x, const BezierPatch& y) {
  if (x.degreeU() != y.degreeU() || x.degreeV() != y.degreeV() || x.points() != y.points() || x.weights() != y.weights())
    __builtin_trap();  // a patch that does not survive patchToJson -> patchFromJson
}

}  // namespace

std::string caseJson(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j;
  try {
    // The bytes as readCaseFile sees a file's contents (the file wrapper itself is not fuzzed).
    j = nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::exception& e) {  // parse_error, out_of_range (1e999): readCaseFile's own catch
    return std::string("rejected: not valid JSON: ") + e.what();
  }
  IntersectionCase c;
  try {
    c = caseFromJson(j);
  } catch (const PatchError& e) {  // the documented rejection; any other exception is a finding
    return std::string("rejected: ") + e.what();
  }
  requireSame(c.a, patchFromJson(patchToJson(c.a), "a"));
  requireSame(c.b, patchFromJson(patchToJson(c.b), "b"));
  return "ok: case '" + c.name + "'";
}

}  // namespace zonotrace::fuzz

ZT_FUZZ_TARGET(caseJson)
