#include "zonotrace/result/intersection_result.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace zonotrace {

namespace {
// The Hermite basis at x in [0,1] (the formula in intersection_result.hpp).
struct Hermite {
  double h00, h10, h01, h11;
  explicit Hermite(double x) {
    const double x2 = x * x, x3 = x2 * x;
    h00 = 2 * x3 - 3 * x2 + 1;
    h10 = x3 - 2 * x2 + x;
    h01 = -2 * x3 + 3 * x2;
    h11 = x3 - x2;
  }
  template <std::size_t N>
  std::array<double, N> at(const std::array<double, N>& f0, const std::array<double, N>& d0,
                           const std::array<double, N>& f1, const std::array<double, N>& d1, double h) const {
    std::array<double, N> r{};
    for (std::size_t c = 0; c < N; ++c) r[c] = h00 * f0[c] + h10 * h * d0[c] + h01 * f1[c] + h11 * h * d1[c];
    return r;
  }
};

SplinePoint onSegment(const CurveSpline& s, std::size_t i, double x) {
  const double h = s.tau[i + 1] - s.tau[i];
  const Hermite H(x);
  return {H.at(s.points[i], s.tangents[i], s.points[i + 1], s.tangents[i + 1], h),
          H.at(s.uvA[i], s.uvATangents[i], s.uvA[i + 1], s.uvATangents[i + 1], h),
          H.at(s.stB[i], s.stBTangents[i], s.stB[i + 1], s.stBTangents[i + 1], h)};
}
}  // namespace

SplinePoint evaluateSpline(const CurveSpline& s, double tau) {
  if (s.tau.size() == 1) return {s.points[0], s.uvA[0], s.stB[0]};
  tau = std::clamp(tau, s.tau.front(), s.tau.back());
  // The segment holding tau: the last knot <= tau (the last segment for tau = tau_n).
  const auto it = std::upper_bound(s.tau.begin(), s.tau.end(), tau);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(it - s.tau.begin()), s.tau.size() - 1) - 1;
  const double x = std::clamp((tau - s.tau[i]) / (s.tau[i + 1] - s.tau[i]), 0.0, 1.0);
  return onSegment(s, i, x);
}

std::vector<SplinePoint> sampleSpline(const CurveSpline& s, int perSegment) {
  std::vector<SplinePoint> out;
  if (s.empty()) return out;
  perSegment = std::max(perSegment, 1);
  for (std::size_t i = 0; i + 1 < s.tau.size(); ++i)
    for (int k = 0; k < perSegment; ++k) out.push_back(onSegment(s, i, static_cast<double>(k) / perSegment));
  const std::size_t n = s.tau.size() - 1;
  out.push_back({s.points[n], s.uvA[n], s.stB[n]});
  return out;
}

const char* toString(ResultStatus status) {
  return status == ResultStatus::Complete ? "complete" : "incomplete";
}

nlohmann::json toJson(const IntersectionResult& r) {
  using nlohmann::json;
  json curves = json::array();
  for (const auto& c : r.curves) {
    curves.push_back({{"closed", c.closed},
                      {"tangential", c.tangential},
                      {"points", c.points},
                      {"uv_a", c.uvA},
                      {"st_b", c.stB},
                      {"ends", c.ends}});
    if (!c.spline.empty()) {
      const CurveSpline& sp = c.spline;
      curves.back()["spline"] = {{"tau", sp.tau},           {"points", sp.points}, {"tangents", sp.tangents},
                                 {"uv_a", sp.uvA},          {"uv_a_tangents", sp.uvATangents},
                                 {"st_b", sp.stB},          {"st_b_tangents", sp.stBTangents},
                                 {"vertex", sp.vertex},     {"bound", sp.bound}};
    }
    if (!c.splineError.empty()) curves.back()["spline_error"] = c.splineError;
  }
  json iso = json::array();
  for (const auto& p : r.isolatedPoints) iso.push_back({{"point", p.point}, {"uv_a", p.uvA}, {"st_b", p.stB}});
  json ovl = json::array();
  for (const auto& o : r.overlaps) ovl.push_back({{"uv_a", o.uvA}, {"st_b", o.stB}});
  json out = {{"status", toString(r.status)},
              {"tolerance", r.tolerance},
              {"curves", curves},
              {"isolated_points", iso},
              {"overlaps", ovl},
              {"stats",
               {{"box_pairs_tested", r.stats.boxPairsTested},
                {"box_pairs_pruned", r.stats.boxPairsPruned},
                {"leaves", r.stats.leaves},
                {"seconds", r.stats.seconds}}}};
  if (r.stats.splineSeconds > 0 || r.stats.splineSegments > 0) {
    out["stats"]["spline_seconds"] = r.stats.splineSeconds;
    out["stats"]["spline_segments"] = r.stats.splineSegments;
  }
  if (!r.statusReason.empty()) out["status_reason"] = r.statusReason;
  if (!r.unresolved.empty()) {
    json un = json::array();
    for (const auto& u : r.unresolved) un.push_back({{"a", u.a}, {"b", u.b}, {"reason", u.reason}});
    out["unresolved"] = un;
  }
  return out;
}

IntersectionResult resultFromJson(const nlohmann::json& j) {
  IntersectionResult r;
  r.status = j.at("status").get<std::string>() == "complete" ? ResultStatus::Complete : ResultStatus::Incomplete;
  r.statusReason = j.value("status_reason", std::string{});
  r.tolerance = j.value("tolerance", 1e-6);
  for (const auto& c : j.at("curves")) {
    IntersectionCurve curve;
    curve.closed = c.at("closed").get<bool>();
    curve.tangential = c.value("tangential", false);
    curve.points = c.at("points").get<std::vector<Point3>>();
    curve.uvA = c.at("uv_a").get<std::vector<Point2>>();
    curve.stB = c.at("st_b").get<std::vector<Point2>>();
    curve.ends = c.value("ends", std::vector<std::string>{});
    if (c.contains("spline")) {
      const auto& js = c.at("spline");
      CurveSpline& sp = curve.spline;
      sp.tau = js.at("tau").get<std::vector<double>>();
      sp.points = js.at("points").get<std::vector<Point3>>();
      sp.tangents = js.at("tangents").get<std::vector<Point3>>();
      sp.uvA = js.at("uv_a").get<std::vector<Point2>>();
      sp.uvATangents = js.at("uv_a_tangents").get<std::vector<Point2>>();
      sp.stB = js.at("st_b").get<std::vector<Point2>>();
      sp.stBTangents = js.at("st_b_tangents").get<std::vector<Point2>>();
      sp.vertex = js.value("vertex", std::vector<long long>(sp.tau.size(), -1));
      sp.bound = js.value("bound", 0.0);
      const std::size_t n = sp.tau.size();
      if (n == 0 || sp.points.size() != n || sp.tangents.size() != n || sp.uvA.size() != n ||
          sp.uvATangents.size() != n || sp.stB.size() != n || sp.stBTangents.size() != n || sp.vertex.size() != n)
        throw std::invalid_argument("curve spline: every array must have one entry per knot");
      for (std::size_t i = 0; i + 1 < n; ++i)
        if (!(sp.tau[i] < sp.tau[i + 1])) throw std::invalid_argument("curve spline: knots must increase");
    }
    curve.splineError = c.value("spline_error", std::string{});
    r.curves.push_back(std::move(curve));
  }
  for (const auto& p : j.value("isolated_points", nlohmann::json::array()))
    r.isolatedPoints.push_back({p.at("point").get<Point3>(), p.at("uv_a").get<Point2>(), p.at("st_b").get<Point2>()});
  for (const auto& o : j.value("overlaps", nlohmann::json::array()))
    r.overlaps.push_back({o.at("uv_a").get<std::vector<Point2>>(), o.at("st_b").get<std::vector<Point2>>()});
  for (const auto& u : j.value("unresolved", nlohmann::json::array()))
    r.unresolved.push_back({u.at("a").get<std::array<double, 4>>(), u.at("b").get<std::array<double, 4>>(),
                            u.value("reason", std::string())});
  if (j.contains("stats")) {
    const auto& s = j["stats"];
    r.stats.boxPairsTested = s.value("box_pairs_tested", std::uint64_t{0});
    r.stats.boxPairsPruned = s.value("box_pairs_pruned", std::uint64_t{0});
    r.stats.leaves = s.value("leaves", std::uint64_t{0});
    r.stats.seconds = s.value("seconds", 0.0);
    r.stats.splineSeconds = s.value("spline_seconds", 0.0);
    r.stats.splineSegments = s.value("spline_segments", std::uint64_t{0});
  }
  return r;
}

}  // namespace zonotrace
