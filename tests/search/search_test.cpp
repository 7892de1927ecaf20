// Box-pair search: soundness against independent sampling of the true intersection
// (tests/support/oracle.hpp, long double, no engine code), the hard cases, budget and
// cancellation, determinism, and the `zonotrace prune` command line.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "support/case_files.hpp"
#include "support/oracle.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/search/box_pair_search.hpp"

namespace zonotrace {
namespace {

using testing::OracleSample;

struct CaseData {
  IntersectionCase c;
  std::vector<OracleSample> truth;
};

const CaseData& caseData(const std::string& name) {
  static std::map<std::string, CaseData> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  const std::string path = std::string(ZT_CASES_DIR) + "/" + name + ".json";
  const nlohmann::json j = testing::loadJson(path);
  CaseData d{readCaseFile(path), {}};
  d.truth = testing::sampleIntersection(testing::OraclePatch::fromJson(j.at("a")),
                                        testing::OraclePatch::fromJson(j.at("b")),
                                        name == "dome-tiny-loop-1e-3" ? 96 : 12);  // the loop is ~3% wide
  return cache.emplace(name, std::move(d)).first->second;
}

bool inside(const ParamBox& b, const std::array<double, 2>& x, double slack) {
  return x[0] >= b.u0 - slack && x[0] <= b.u1 + slack && x[1] >= b.v0 - slack && x[1] <= b.v1 + slack;
}

class SoundnessOnCase : public ::testing::TestWithParam<std::string> {};

// Every sampled point of the true intersection lies in some kept leaf, for all three bounders.
TEST_P(SoundnessOnCase, TruthPointsInsideLeaves) {
  const CaseData& d = caseData(GetParam());
  if (d.c.expect && (d.c.expect->closedLoops + d.c.expect->openCurves + d.c.expect->isolatedPoints > 0 ||
                     d.c.expect->overlap)) {
    EXPECT_FALSE(d.truth.empty()) << "the oracle found no intersection points";
  }
  for (BounderKind k : {BounderKind::IA, BounderKind::AABox, BounderKind::Zonotope}) {
    SearchOptions opt;
    opt.bounder = k;
    opt.leafSize = 1.0 / 32;
    opt.tolerance = d.c.tolerance;
    // aa-box (op-by-op AA on the de Casteljau tree) prunes poorly; cap its work to keep the
    // suite fast: Unresolved leaves must cover the truth points just the same.
    if (k == BounderKind::AABox) opt.workBudget = 20000;
    const SearchResult r = findCandidatePairs(d.c.a, d.c.b, opt);
    if (k != BounderKind::AABox) {
      ASSERT_TRUE(r.complete) << toString(k);
    }
    EXPECT_EQ(r.stats.leaves, r.leaves.size());
    int missed = 0;
    for (const OracleSample& s : d.truth) {
      // tangential roots are accurate to ~sqrt(residual) in the parameters only
      const double slack = s.tangential ? 1e-4 : 1e-9;
      bool found = false;
      for (const Leaf& l : r.leaves)
        if (inside(l.pair.a, s.uv, slack) && inside(l.pair.b, s.st, slack)) {
          found = true;
          break;
        }
      if (!found && ++missed <= 3)
        ADD_FAILURE() << toString(k) << ": truth point uv=(" << s.uv[0] << "," << s.uv[1] << ") st=(" << s.st[0]
                      << "," << s.st[1] << ") residual " << s.residual << " not in any leaf";
    }
    EXPECT_EQ(missed, 0) << toString(k) << " of " << d.truth.size() << " truth points";
  }
}

INSTANTIATE_TEST_SUITE_P(AllCases, SoundnessOnCase, ::testing::ValuesIn(testing::caseNames(ZT_CASES_DIR)),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

// The close-but-disjoint case is proven empty: searched to a fine leaf size (not stopping at
// Regular pairs, which the normal cones may prove near the gap) the search discards every pair.
TEST(Search, DisjointGapProvenEmpty) {
  const IntersectionCase c = readCaseFile(std::string(ZT_CASES_DIR) + "/disjoint-gap-1e-6.json");
  SearchOptions opt;
  opt.tolerance = c.tolerance;
  opt.stopAtRegular = false;
  opt.leafSize = std::ldexp(1.0, -12);
  const SearchResult r = findCandidatePairs(c.a, c.b, opt);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.leaves.size(), 0u) << "tested " << r.stats.boxPairsTested;
}

// The coincident case ends as Overlap leaves, fast, within the default budget.
TEST(Search, OverlapSubpatchGivesOverlapLeaves) {
  const IntersectionCase c = readCaseFile(std::string(ZT_CASES_DIR) + "/overlap-subpatch.json");
  SearchOptions opt;
  opt.tolerance = c.tolerance;
  const SearchResult r = findCandidatePairs(c.a, c.b, opt);
  EXPECT_TRUE(r.complete);
  ASSERT_FALSE(r.leaves.empty());
  std::size_t overlap = 0;
  for (const Leaf& l : r.leaves) overlap += l.kind == LeafKind::Overlap;
  EXPECT_EQ(overlap, r.leaves.size());
  EXPECT_LT(r.stats.seconds, 0.5);
}

// Tangential contacts are not mistaken for overlaps.
TEST(Search, NoOverlapOnTangentialCases) {
  for (const char* name : {"cylinder-plane-tangent-line", "dome-apex-tangent", "near-tangent-small-angle",
                           "shared-boundary-edge", "steinmetz-cylinders"}) {
    const IntersectionCase c = readCaseFile(std::string(ZT_CASES_DIR) + "/" + name + ".json");
    SearchOptions opt;
    opt.tolerance = c.tolerance;
    const SearchResult r = findCandidatePairs(c.a, c.b, opt);
    for (const Leaf& l : r.leaves) ASSERT_NE(l.kind, LeafKind::Overlap) << name;
  }
}

TEST(Search, BudgetExhaustionGivesUnresolvedLeaves) {
  const IntersectionCase c = readCaseFile(std::string(ZT_CASES_DIR) + "/egg-crate-loops.json");
  SearchOptions opt;
  opt.workBudget = 50;
  const SearchResult r = findCandidatePairs(c.a, c.b, opt);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.stats.boxPairsTested, 50u);
  std::size_t unresolved = 0;
  for (const Leaf& l : r.leaves) unresolved += l.kind == LeafKind::Unresolved;
  EXPECT_GT(unresolved, 0u);
}

TEST(Search, CancellationStopsTheSearch) {
  const IntersectionCase c = readCaseFile(std::string(ZT_CASES_DIR) + "/egg-crate-loops.json");
  CancellationToken token;
  token.cancel();
  SearchOptions opt;
  opt.cancel = &token;
  opt.leafSize = 1.0 / 256;
  const SearchResult r = findCandidatePairs(c.a, c.b, opt);
  EXPECT_FALSE(r.complete);
  EXPECT_LE(r.stats.boxPairsTested, 1000u);
}

TEST(Search, DeterministicAndRegularLeavesWithStopAtRegular) {
  const IntersectionCase c = readCaseFile(std::string(ZT_CASES_DIR) + "/transversal-quadlin-vs-bicubic.json");
  SearchOptions opt;
  opt.stopAtRegular = true;
  const SearchResult r1 = findCandidatePairs(c.a, c.b, opt);
  const SearchResult r2 = findCandidatePairs(c.a, c.b, opt);
  ASSERT_EQ(r1.leaves.size(), r2.leaves.size());
  for (std::size_t k = 0; k < r1.leaves.size(); ++k) {
    EXPECT_EQ(r1.leaves[k].kind, r2.leaves[k].kind);
    EXPECT_EQ(r1.leaves[k].pair.a.u0, r2.leaves[k].pair.a.u0);
    EXPECT_EQ(r1.leaves[k].pair.b.v1, r2.leaves[k].pair.b.v1);
  }
  std::size_t regular = 0;
  for (const Leaf& l : r1.leaves) regular += l.kind == LeafKind::Regular;
  EXPECT_EQ(regular, r1.leaves.size());
}

TEST(Search, RootBoxPairIsRespected) {
  const IntersectionCase c = readCaseFile(std::string(ZT_CASES_DIR) + "/egg-crate-loops.json");
  SearchOptions opt;
  const BoxPair root{{0.25, 0.5, 0.25, 0.5}, {0, 1, 0, 1}};
  const SearchResult r = findCandidatePairs(c.a, c.b, opt, root);
  for (const Leaf& l : r.leaves) {
    EXPECT_GE(l.pair.a.u0, 0.25);
    EXPECT_LE(l.pair.a.u1, 0.5);
    EXPECT_GE(l.pair.a.v0, 0.25);
    EXPECT_LE(l.pair.a.v1, 0.5);
  }
}

// ---- command line ----
int runCli(const std::string& args, std::string* out = nullptr) {
  const std::string tmp = ::testing::TempDir() + "/prune_out.txt";
  const std::string cmd = std::string(ZT_CLI_PATH) + " prune " + args + " > " + tmp + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (out) {
    std::ifstream in(tmp);
    out->assign(std::istreambuf_iterator<char>(in), {});
  }
  return rc;
}

TEST(PruneCli, PrintsStatsAndLeaves) {
  std::string out;
  ASSERT_EQ(runCli(std::string(ZT_CASES_DIR) + "/transversal-quadlin-vs-bicubic.json --bounder ia --leaf-size 0.125 --format json", &out), 0)
      << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_GT(j.at("stats").at("box_pairs_tested").get<int>(), 0);
  EXPECT_EQ(j.at("stats").at("leaves").get<std::size_t>(), j.at("leaves").size());
  ASSERT_FALSE(j.at("leaves").empty());
  EXPECT_EQ(j["leaves"][0]["a"].size(), 4u);
  EXPECT_TRUE(j["leaves"][0]["kind"].is_string());
}

TEST(PruneCli, BadInputExitsNonzeroWithOneLineError) {
  std::string out;
  EXPECT_NE(runCli("/nonexistent/case.json --format json", &out), 0);
  EXPECT_NE(out.find("zonotrace: error:"), std::string::npos) << out;
  const std::string bad = ::testing::TempDir() + "/bad_case.json";
  {
    std::ofstream f(bad);
    f << R"({"name":"x","tolerance":1e-6,"a":{"degree":[1,1],"points":[[0,0,0],[1,0,0],[0,1,0]]},"b":{"degree":[1,1],"points":[[0,0,0],[1,0,0],[0,1,0],[1,1,0]]}})";
  }
  EXPECT_NE(runCli(bad + " --format json", &out), 0);
  EXPECT_NE(out.find("zonotrace: error:"), std::string::npos) << out;
  EXPECT_NE(out.find("a.points"), std::string::npos) << out;
  {
    std::ofstream f(bad);
    f << "{not json";
  }
  EXPECT_NE(runCli(bad + " --format json", &out), 0);
  EXPECT_NE(runCli(std::string(ZT_CASES_DIR) + "/transversal-quadlin-vs-bicubic.json --bounder octree", &out), 0);
  EXPECT_NE(out.find("zonotrace: error:"), std::string::npos) << out;
  EXPECT_NE(runCli(std::string(ZT_CASES_DIR) + "/transversal-quadlin-vs-bicubic.json --leaf-size -1", &out), 0);
}

}  // namespace
}  // namespace zonotrace
