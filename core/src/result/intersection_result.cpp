#include "zonotrace/result/intersection_result.hpp"

#include <nlohmann/json.hpp>

namespace zonotrace {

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
  }
  return r;
}

}  // namespace zonotrace
