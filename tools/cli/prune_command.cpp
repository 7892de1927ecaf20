// `zonotrace prune CASE.json --bounder ia|aa-box|zonotope [--leaf-size W] [--budget N] --format json`
// Runs the box-pair search alone (no tracing) and prints its statistics and leaves.
#include <cmath>
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/search/box_pair_search.hpp"

namespace zonotrace::cli {

namespace {
struct PruneArgs {
  std::string casePath;
  std::string bounder = "zonotope";
  double leafSize = 1.0 / 64.0;
  std::uint64_t budget = SearchOptions{}.workBudget;
  std::string format = "json";
  bool stopAtRegular = false;
};
}  // namespace

void addPruneCommand(CLI::App& app, int& exitCode) {
  auto args = std::make_shared<PruneArgs>();
  CLI::App* cmd = app.add_subcommand("prune", "Run the certified box-pair search only; print statistics and leaves");
  cmd->add_option("case", args->casePath, "case file (JSON, tests/cases/FORMAT.md)")->required();
  cmd->add_option("--bounder", args->bounder, "ia | aa-box | zonotope (default zonotope)");
  cmd->add_option("--leaf-size", args->leafSize, "split surviving pairs until both boxes are at most W wide (default 1/64)");
  cmd->add_option("--budget", args->budget, "maximum number of box pairs tested")->check(countOption());
  cmd->add_option("--format", args->format, "output format: json (default)");
  cmd->add_flag("--stop-at-regular", args->stopAtRegular, "stop at pairs proven regular");
  cmd->callback([args, &exitCode]() {
    try {
      if (args->format != "json") throw std::invalid_argument("--format: only 'json' is supported, got '" + args->format + "'");
      if (!(args->leafSize > 0) || !(args->leafSize <= 1) || !std::isfinite(args->leafSize))
        throw std::invalid_argument("--leaf-size: must be in (0, 1], got " + std::to_string(args->leafSize));
      SearchOptions opt;
      opt.bounder = bounderFromString(args->bounder);
      opt.leafSize = args->leafSize;
      opt.workBudget = args->budget;
      opt.stopAtRegular = args->stopAtRegular;
      const IntersectionCase c = readCaseFile(args->casePath);
      opt.tolerance = c.tolerance;
      const SearchResult r = findCandidatePairs(c.a, c.b, opt);
      nlohmann::json out;
      out["stats"] = {{"box_pairs_tested", r.stats.boxPairsTested},
                      {"box_pairs_pruned", r.stats.boxPairsPruned},
                      {"leaves", r.stats.leaves},
                      {"seconds", r.stats.seconds}};
      out["complete"] = r.complete;
      nlohmann::json leaves = nlohmann::json::array();
      for (const Leaf& l : r.leaves)
        leaves.push_back({{"a", {l.pair.a.u0, l.pair.a.u1, l.pair.a.v0, l.pair.a.v1}},
                          {"b", {l.pair.b.u0, l.pair.b.u1, l.pair.b.v0, l.pair.b.v1}},
                          {"kind", toString(l.kind)}});
      out["leaves"] = std::move(leaves);
      std::cout << out.dump() << "\n";
      exitCode = 0;
    } catch (const std::exception& e) {
      std::cerr << "zonotrace: error: " << e.what() << "\n";
      exitCode = 1;
    }
  });
}

}  // namespace zonotrace::cli
