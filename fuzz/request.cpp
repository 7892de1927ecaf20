// Fuzz target: a serialized zonotrace.v1.IntersectRequest through the server's validator and the
// Intersect path (server/src/convert.cpp + the core), as IntersectorService::process runs it.
#include <algorithm>
#include <new>
#include <sstream>
#include <stdexcept>

#include "convert.hpp"
#include "targets.hpp"
#include "zonotrace/io/write.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zonotrace::fuzz {

std::string request(const std::uint8_t* data, std::size_t size) {
  v1::IntersectRequest req;
  if (!req.ParseFromArray(data, static_cast<int>(size))) return "rejected: not an IntersectRequest";
  const server::Limits limits;  // the server's defaults
  server::ValidatedRequest v;
  try {
    v = server::validateRequest(req, limits);
  } catch (const server::RequestError& e) {
    return "rejected: " + e.message;
  }
  IntersectionResult result;
  try {
    IntersectOptions options;
    options.tolerance = v.tolerance;
    // A small budget and deadline so one slow input is an `incomplete` answer, not a fuzz timeout;
    // the budget's and deadline's own exits are then exercised on every hard input.
    options.workBudget = std::min<std::uint64_t>(v.workBudget, 20'000);
    options.timeLimit = 0.2;
    result = intersect(v.a, v.b, options);
  } catch (const std::invalid_argument& e) {  // process(): INVALID_ARGUMENT (tolerance floor)
    return std::string("rejected: ") + e.what();
  }
  // std::bad_alloc (process(): RESOURCE_EXHAUSTED) is not caught: under the fuzzer's memory
  // limits an allocation that large is itself the finding.
  v1::IntersectResponse response;
  server::resultToProto(result, response.mutable_result());
  for (const v1::OutputFormat f : v.formats) {
    io::OutputFormat format{};
    if (!server::ioFormat(f, &format)) __builtin_trap();  // validateRequest let an unsupported format through
    io::WriteOptions wo;
    wo.withSurfaces = v.withSurfaces;
    wo.withParameterPlanes = v.withParameterPlanes;
    wo.a = &v.a;
    wo.b = &v.b;
    wo.jsonIndent = -1;
    std::ostringstream os;
    io::write(result, format, wo, os);  // process() maps a throw to INTERNAL: a finding here
    response.add_files()->set_data(std::move(os).str());
  }
  return "ok: " + std::to_string(response.ByteSizeLong()) + " bytes";
}

}  // namespace zonotrace::fuzz

ZT_FUZZ_TARGET(request)
