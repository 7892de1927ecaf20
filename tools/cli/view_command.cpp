// `zonotrace view`: a result or batch scene as one self-contained HTML page (issue 17).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "view.hpp"

namespace zonotrace::cli {
namespace {

struct ViewArgs {
  std::string input;
  std::string output;
  std::string casePath;
  bool serve = false;
  int port = 8017;
};

void writePage(const std::string& page, const std::string& path) {
  // A temporary first, renamed over `path` when complete: a failure leaves no truncated page.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(page.data(), static_cast<std::streamsize>(page.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp);
      throw std::runtime_error("cannot write '" + path + "'");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot write '" + path + "': " + ec.message());
  }
}

void runView(const ViewArgs& args) {
  const std::optional<std::string> casePath = args.casePath.empty() ? std::nullopt : std::optional(args.casePath);
  const std::string page = view::renderPage(view::readViewData(args.input, casePath));
  if (!args.output.empty()) writePage(page, args.output);
  if (args.serve) view::serve(page, args.port, std::cout);
  if (args.output.empty()) {
    std::cout << page;
    std::cout.flush();
    if (!std::cout) throw std::runtime_error("writing to standard output failed");
  }
}

}  // namespace

void addViewCommand(CLI::App& app, int& exitCode) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* cmd = app.add_subcommand(
      "view",
      "Write a result as one self-contained HTML page: opened by double-click, works offline\n"
      "(three.js and the viewer are inlined, nothing is fetched).\n"
      "\n"
      "Input: a result .json (zonotrace intersect -o r.json), a result .glb/.gltf (-o r.glb, with\n"
      "--with-surfaces to see the patches) or a batch scene .glb/.gltf (zonotrace batch -o s.glb).\n"
      "\n"
      "The page: the 3D view (drag to orbit, wheel to zoom, right-drag to pan, F or the button to fit)\n"
      "with the surfaces see-through and the curves coloured by kind (transversal, tangential,\n"
      "closed, isolated points, overlap regions, unresolved boxes); beside it patch A's (u,v) and\n"
      "patch B's (s,t) parameter planes [0,1]^2 with the same curves. Hovering or clicking a curve\n"
      "in any view highlights it in all three and shows its length, vertex count, ends and status;\n"
      "the list toggles curves on and off (for a batch scene also isolates one face pair).\n"
      "\n"
      "Exit status: 0 when the page was written; 1 with 'zonotrace: error: ...' on bad input.\n"
      "With --serve it runs until stopped (Ctrl-C).");
  cmd->add_option("input", args->input, "RESULT.json, RESULT.glb / .gltf, or a batch SCENE.glb / .gltf")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output,
                  "write the page to this file (default: standard output, unless --serve)");
  cmd->add_option("--case", args->casePath,
                  "the case file the .json result came from: draws both patches as surfaces and the\n"
                  "overlap regions and unresolved boxes in 3D too")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--serve", args->serve,
                "also serve the page at http://127.0.0.1:PORT/ (loopback only) until stopped");
  cmd->add_option("--port", args->port, "port for --serve; 0 picks a free one (printed)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->callback([args, &exitCode]() {
    try {
      runView(*args);
      exitCode = 0;
    } catch (const std::exception& e) {
      std::cerr << "zonotrace: error: " << e.what() << "\n";
      exitCode = 1;
    }
  });
}

}  // namespace zonotrace::cli
