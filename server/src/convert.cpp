#include "convert.hpp"

#include "zonotrace/trace/intersect.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstddef>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace zonotrace::server {
namespace {

[[noreturn]] void fail(grpc::StatusCode code, const std::string& field, const std::string& why) {
  throw RequestError{code, field, field + ": " + why};
}

/// "a.weights[3]: weight must be > 0" -> "a.weights[3]".
std::string fieldOf(const std::string& message, const std::string& fallback) {
  const auto colon = message.find(": ");
  if (colon == std::string::npos || colon == 0) return fallback;
  return message.substr(0, colon);
}

BezierPatch patchFromProto(const v1::IntersectRequest& request, bool isA, const Limits& limits) {
  const std::string name = isA ? "a" : "b";
  if (isA ? !request.has_a() : !request.has_b()) fail(grpc::StatusCode::INVALID_ARGUMENT, name, "patch is required");
  const v1::Patch& p = isA ? request.a() : request.b();
  if (p.degree_u() == 0 && p.degree_v() == 0 && p.points_size() == 0)
    fail(grpc::StatusCode::INVALID_ARGUMENT, name, "patch is empty (degrees 0, no points)");
  const auto checkDegree = [&](std::uint32_t d, const char* which) {
    const std::string field = name + "." + which;
    if (d < 1) fail(grpc::StatusCode::INVALID_ARGUMENT, field, "degree must be >= 1, got 0");
    if (d > static_cast<std::uint32_t>(limits.maxDegree))
      fail(grpc::StatusCode::RESOURCE_EXHAUSTED, field,
           "degree " + std::to_string(d) + " exceeds this server's limit of " + std::to_string(limits.maxDegree) +
               " (--max-degree)");
  };
  checkDegree(p.degree_u(), "degree_u");
  checkDegree(p.degree_v(), "degree_v");
  const std::size_t count = static_cast<std::size_t>(p.degree_u() + 1) * (p.degree_v() + 1);
  if (static_cast<std::size_t>(p.points_size()) != 3 * count)
    fail(grpc::StatusCode::INVALID_ARGUMENT, name + ".points",
         "degree " + std::to_string(p.degree_u()) + "x" + std::to_string(p.degree_v()) + " needs " +
             std::to_string(count) + " control points = " + std::to_string(3 * count) +
             " numbers (flat x,y,z), got " + std::to_string(p.points_size()));
  if (p.weights_size() != 0 && static_cast<std::size_t>(p.weights_size()) != count)
    fail(grpc::StatusCode::INVALID_ARGUMENT, name + ".weights",
         "needs 0 (polynomial) or " + std::to_string(count) + " weights (one per control point), got " +
             std::to_string(p.weights_size()));
  std::vector<Vec3> points(count);
  for (std::size_t k = 0; k < count; ++k)
    points[k] = {p.points(static_cast<int>(3 * k)), p.points(static_cast<int>(3 * k + 1)),
                 p.points(static_cast<int>(3 * k + 2))};
  std::vector<double> weights(p.weights().begin(), p.weights().end());
  try {
    // Validates finiteness, magnitudes and weight signs; messages name the field ("a.points[7]: ...",
    // where [k] is the control point, i.e. numbers 3k..3k+2 of the flat array).
    return BezierPatch(static_cast<int>(p.degree_u()), static_cast<int>(p.degree_v()), std::move(points),
                       std::move(weights), name);
  } catch (const PatchError& e) {
    throw RequestError{grpc::StatusCode::INVALID_ARGUMENT, fieldOf(e.what(), name), e.what()};
  }
}

void putPoints3(const std::vector<Point3>& pts, google::protobuf::RepeatedField<double>* out) {
  out->Reserve(static_cast<int>(3 * pts.size()));
  for (const auto& q : pts) out->Add(q.begin(), q.end());
}
void putPoints2(const std::vector<Point2>& pts, google::protobuf::RepeatedField<double>* out) {
  out->Reserve(static_cast<int>(2 * pts.size()));
  for (const auto& q : pts) out->Add(q.begin(), q.end());
}

}  // namespace

std::string logSafe(const std::string& text, std::size_t maxBytes, bool escapeSpaces) {
  std::string out;
  const std::size_t n = std::min(text.size(), maxBytes);
  out.reserve(n + 16);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\' && !(escapeSpaces && c == ' ')) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (text.size() > maxBytes) out += "...(" + std::to_string(text.size()) + " bytes)";
  return out;
}

ValidatedRequest validateRequest(const v1::IntersectRequest& request, const Limits& limits) {
  ValidatedRequest v;
  const std::string& id = request.request_id();
  if (id.size() > limits.maxRequestIdBytes)
    fail(grpc::StatusCode::INVALID_ARGUMENT, "request_id",
         "at most " + std::to_string(limits.maxRequestIdBytes) + " bytes, got " + std::to_string(id.size()));
  for (std::size_t i = 0; i < id.size(); ++i) {
    const auto c = static_cast<unsigned char>(id[i]);
    if (c <= 0x20 || c >= 0x7f)
      fail(grpc::StatusCode::INVALID_ARGUMENT, "request_id",
           "printable ASCII without spaces only; byte " + std::to_string(i) + " is 0x" +
               std::string(1, "0123456789abcdef"[c >> 4]) + std::string(1, "0123456789abcdef"[c & 15]));
  }
  v.a = patchFromProto(request, true, limits);
  v.b = patchFromProto(request, false, limits);
  const v1::IntersectOptions& o = request.options();
  if (!std::isfinite(o.tolerance()) || o.tolerance() < 0)
    fail(grpc::StatusCode::INVALID_ARGUMENT, "options.tolerance",
         "must be a finite distance > 0 (or 0 for the default " + std::to_string(limits.defaultTolerance) + "), got " +
             std::to_string(o.tolerance()));
  v.tolerance = o.tolerance() == 0 ? limits.defaultTolerance : o.tolerance();
  if (const double floor = minimumTolerance(v.a, v.b); v.tolerance < floor) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "%.3g is below the floor %.3g (1e-13 x the patches' size): double precision cannot certify it",
                  v.tolerance, floor);
    fail(grpc::StatusCode::INVALID_ARGUMENT, "options.tolerance", msg);
  }
  v.workBudget = o.work_budget() == 0 ? limits.defaultWorkBudget : o.work_budget();
  if (v.workBudget > limits.maxWorkBudget)
    fail(grpc::StatusCode::RESOURCE_EXHAUSTED, "options.work_budget",
         std::to_string(v.workBudget) + " box pairs exceeds this server's limit of " +
             std::to_string(limits.maxWorkBudget));
  for (int i = 0; i < o.formats_size(); ++i) {
    const auto f = static_cast<v1::OutputFormat>(o.formats(i));
    const std::string field = "options.formats[" + std::to_string(i) + "]";
    if (f == v1::OUTPUT_FORMAT_UNSPECIFIED || !v1::OutputFormat_IsValid(o.formats(i)))
      fail(grpc::StatusCode::INVALID_ARGUMENT, field, "unknown output format " + std::to_string(o.formats(i)));
    io::OutputFormat unused{};
    if (!ioFormat(f, &unused))
      fail(grpc::StatusCode::UNIMPLEMENTED, field, v1::OutputFormat_Name(f) + " is not supported by this server");
    if (std::find(v.formats.begin(), v.formats.end(), f) == v.formats.end()) v.formats.push_back(f);
  }
  v.withSurfaces = o.with_surfaces();
  v.withParameterPlanes = o.with_parameter_planes();
  v.splines = o.splines();
  if (o.spline_samples() > 256)
    fail(grpc::StatusCode::INVALID_ARGUMENT, "options.spline_samples",
         "at most 256 points per segment, got " + std::to_string(o.spline_samples()));
  if (o.spline_samples() > 0) v.splineSamples = static_cast<int>(o.spline_samples());
  return v;
}

void patchToProto(const BezierPatch& patch, v1::Patch* out) {
  out->Clear();
  out->set_degree_u(static_cast<std::uint32_t>(patch.degreeU()));
  out->set_degree_v(static_cast<std::uint32_t>(patch.degreeV()));
  putPoints3(patch.points(), out->mutable_points());
  out->mutable_weights()->Add(patch.weights().begin(), patch.weights().end());
}

void resultToProto(const IntersectionResult& r, v1::Result* out) {
  out->Clear();
  out->set_status(toString(r.status));
  out->set_status_reason(r.statusReason);
  out->set_tolerance(r.tolerance);
  for (const auto& c : r.curves) {
    v1::Curve* m = out->add_curves();
    m->set_closed(c.closed);
    m->set_tangential(c.tangential);
    putPoints3(c.points, m->mutable_points());
    putPoints2(c.uvA, m->mutable_uv_a());
    putPoints2(c.stB, m->mutable_st_b());
    for (const auto& e : c.ends) m->add_ends(e);
    if (!c.spline.empty()) {
      const CurveSpline& sp = c.spline;
      v1::CurveSpline* ms = m->mutable_spline();
      ms->mutable_tau()->Add(sp.tau.begin(), sp.tau.end());
      putPoints3(sp.points, ms->mutable_points());
      putPoints3(sp.tangents, ms->mutable_tangents());
      putPoints2(sp.uvA, ms->mutable_uv_a());
      putPoints2(sp.uvATangents, ms->mutable_uv_a_tangents());
      putPoints2(sp.stB, ms->mutable_st_b());
      putPoints2(sp.stBTangents, ms->mutable_st_b_tangents());
      for (long long k : sp.vertex) ms->add_vertex(k);
      ms->set_bound(sp.bound);
    }
    m->set_spline_error(c.splineError);
  }
  for (const auto& p : r.isolatedPoints) {
    v1::IsolatedPoint* m = out->add_isolated_points();
    m->mutable_point()->Add(p.point.begin(), p.point.end());
    m->mutable_uv_a()->Add(p.uvA.begin(), p.uvA.end());
    m->mutable_st_b()->Add(p.stB.begin(), p.stB.end());
  }
  for (const auto& o : r.overlaps) {
    v1::Overlap* m = out->add_overlaps();
    putPoints2(o.uvA, m->mutable_uv_a());
    putPoints2(o.stB, m->mutable_st_b());
  }
  for (const auto& u : r.unresolved) {
    v1::UnresolvedPair* m = out->add_unresolved();
    m->mutable_a()->Add(u.a.begin(), u.a.end());
    m->mutable_b()->Add(u.b.begin(), u.b.end());
    m->set_reason(u.reason);
  }
  v1::Stats* s = out->mutable_stats();
  s->set_box_pairs_tested(r.stats.boxPairsTested);
  s->set_box_pairs_pruned(r.stats.boxPairsPruned);
  s->set_leaves(r.stats.leaves);
  s->set_seconds(r.stats.seconds);
  s->set_spline_seconds(r.stats.splineSeconds);
  s->set_spline_segments(r.stats.splineSegments);
}

bool ioFormat(v1::OutputFormat format, io::OutputFormat* out) {
  switch (format) {
    case v1::OUTPUT_FORMAT_GLTF: *out = io::OutputFormat::Gltf; return true;
    case v1::OUTPUT_FORMAT_GLB: *out = io::OutputFormat::Glb; return true;
    case v1::OUTPUT_FORMAT_VTP: *out = io::OutputFormat::Vtp; return true;
    case v1::OUTPUT_FORMAT_JSON: *out = io::OutputFormat::Json; return true;
    default: return false;
  }
}

std::vector<v1::OutputFormat> supportedFormats() {
  return {v1::OUTPUT_FORMAT_GLTF, v1::OUTPUT_FORMAT_GLB, v1::OUTPUT_FORMAT_VTP, v1::OUTPUT_FORMAT_JSON};
}

grpc::Status toStatus(const RequestError& error) {
  google::rpc::BadRequest bad;
  auto* v = bad.add_field_violations();
  v->set_field(error.field);
  v->set_description(error.message);
  google::rpc::Status st;
  st.set_code(static_cast<int>(error.code));
  st.set_message(error.message);
  st.add_details()->PackFrom(bad);
  return grpc::Status(error.code, error.message, st.SerializeAsString());
}

}  // namespace zonotrace::server
