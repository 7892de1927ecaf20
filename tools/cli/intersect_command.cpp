// `zonotrace intersect`: parse and validate the command line, read the input, call the core.
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "zonotrace/io/write.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zonotrace::cli {
namespace {

struct IntersectArgs {
  std::vector<std::string> inputs;
  std::optional<double> tolerance;
  std::uint64_t budget = IntersectOptions{}.workBudget;
  double timeLimit = 0;
  std::string format;  // empty: from the -o extension, else json
  std::string output;
  bool withSurfaces = false;
  bool withParameterPlanes = false;
  bool splines = false;
  int splineSamples = 16;
};

void runIntersect(const IntersectArgs& args) {
  BezierPatch a, b;
  double tolerance = kDefaultTolerance;
  if (args.inputs.size() == 1) {
    const IntersectionCase c = readCaseFile(args.inputs[0]);
    a = c.a;
    b = c.b;
    tolerance = c.tolerance;
  } else if (args.inputs.size() == 2) {
    a = readPatchFile(args.inputs[0], "a");
    b = readPatchFile(args.inputs[1], "b");
  } else {
    throw std::invalid_argument("intersect takes one case file or two patch files (got " +
                                std::to_string(args.inputs.size()) + " inputs)");
  }
  if (args.tolerance) tolerance = *args.tolerance;
  if (!std::isfinite(tolerance) || !(tolerance > 0))
    throw std::invalid_argument("--tolerance: must be a finite number > 0");
  if (args.budget == 0) throw std::invalid_argument("--budget: must be at least 1");
  IntersectOptions opt;
  opt.tolerance = tolerance;
  opt.workBudget = args.budget;
  opt.timeLimit = args.timeLimit;
  opt.splines = args.splines;
  const IntersectionResult r = intersect(a, b, opt);

  const io::OutputFormat format = !args.format.empty() ? io::formatFromString(args.format)
                                  : !args.output.empty() ? io::formatFromExtension(args.output)
                                                         : io::OutputFormat::Json;
  io::WriteOptions wo;
  wo.a = &a;
  wo.b = &b;
  wo.withSurfaces = args.withSurfaces;
  wo.withParameterPlanes = args.withParameterPlanes;
  wo.splineSamples = args.splineSamples;
  wo.jsonIndent = 1;
  if (format == io::OutputFormat::Vtm) {
    // The picture of what the pruning kept: the search's leaves at its default leaf size.
    SearchOptions so;
    so.tolerance = tolerance;
    so.workBudget = args.budget;
    for (const Leaf& leaf : findCandidatePairs(a, b, so).leaves) wo.searchLeaves.push_back(leaf.pair);
  }
  if (args.output.empty()) {
    if (format == io::OutputFormat::Vtm) throw std::invalid_argument("--format vtm: needs a file (-o OUT.vtm)");
    io::write(r, format, wo, std::cout);
    if (format == io::OutputFormat::Json) std::cout << "\n";
    std::cout.flush();
    if (!std::cout) throw std::runtime_error("writing to standard output failed");
  } else {
    io::writeFile(r, format, wo, args.output);
  }
}

}  // namespace

void addIntersectCommand(CLI::App& app, int& exitCode) {
  auto args = std::make_shared<IntersectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "intersect",
      "Intersect two Bezier patches: every intersection curve in 3D and in both parameter planes.\n"
      "\n"
      "Input: one case file (tests/cases/FORMAT.md: patches \"a\" and \"b\", optional \"tolerance\"),\n"
      "or two files each holding one PATCH object {\"degree\":[p,q],\"points\":[[x,y,z],...],\"weights\":[...]}.\n"
      "Patch A is parametrised by (u,v), patch B by (s,t), each over [0,1]x[0,1]; control points are\n"
      "row-major with the u (or s) index outer.\n"
      "\n"
      "Output (JSON): curves with matched vertices points[k] (3D, model units), uv_a[k] (on A) and\n"
      "st_b[k] (on B); open curves name the edge each end lies on (a:u=0, b:t=1, ..., or 'branch'\n"
      "where curves meet at a singular point); isolated touching points; overlap regions (where the\n"
      "surfaces coincide) as boundary polygons in both parameter planes; search statistics.\n"
      "\n"
      "Exit status: 0 when a result was written, also when its status is 'incomplete' (work budget\n"
      "exhausted or a region left undecided; then 'unresolved' lists the parameter boxes);\n"
      "1 with 'zonotrace: error: ...' on bad input.");
  cmd->add_option("inputs", args->inputs, "CASE.json, or A.json B.json (two patch files)")->required()->expected(1, 2);
  cmd->add_option("--tolerance", args->tolerance,
                  "absolute 3D distance in model units: every output vertex lies within it of both surfaces\n"
                  "and chord midpoints deviate from the true curve by at most it. Precedence: this option,\n"
                  "else the case file's \"tolerance\", else 1e-6");
  cmd->add_option("--budget", args->budget, "maximum number of box pairs the certified search may test (default 4000000)")->check(countOption());
  cmd->add_option("--time-limit", args->timeLimit,
                  "wall-clock seconds for the request (0, the default: no limit); on expiry the result is\n"
                  "'incomplete' (\"time limit\") with the undecided boxes in 'unresolved'. The work budget\n"
                  "bounds the work deterministically; this bounds the time on a loaded machine")
      ->check(secondsOption());
  cmd->add_option("--format", args->format,
                  "json (the result format), gltf or glb (glTF 2.0 line strips; positions float32 about a\n"
                  "node translation), vtp (VTK PolyData for ParaView) or vtm (VTK multiblock: curves, surfaces,\n"
                  "parameter planes, search leaves; needs -o). Default: from the -o extension, else json")
      ->check(CLI::IsMember({"json", "gltf", "glb", "vtp", "vtm"}));
  cmd->add_option("-o,--output", args->output, "write the result to this file instead of standard output");
  cmd->add_flag("--splines", args->splines,
                "also give every curve as a certified spline (JSON key \"spline\": a C1 cubic Hermite spline in 3D\n"
                "and both parameter planes, proven within the tolerance of both surfaces for every parameter;\n"
                "a few per cent as many segments as vertices; adds 9-170 % to the time at 1e-6)");
  cmd->add_option("--spline-samples", args->splineSamples,
                  "glTF / vtm: points per spline segment drawn (0: glTF draws no spline; default 16)")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--with-surfaces", args->withSurfaces, "glTF: include both patches as triangle meshes");
  cmd->add_flag("--with-parameter-planes", args->withParameterPlanes,
                "glTF: draw both parameter planes with their curves beside the model");
  cmd->callback([args, &exitCode]() {
    try {
      runIntersect(*args);
      exitCode = 0;
    } catch (const std::exception& e) {
      std::cerr << "zonotrace: error: " << e.what() << "\n";
      exitCode = 1;
    }
  });
}

}  // namespace zonotrace::cli
