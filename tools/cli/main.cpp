// zonotrace — certified surface/surface intersection of Bézier patches.
#include <cstdio>
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "zonotrace: surface/surface intersection of Bezier patches (polynomial or rational).\n"
      "Affine-arithmetic zonotope bounds prove where two patches cannot meet, so no loop is missed;\n"
      "the curves are traced in 3D and in both parameter planes, matched vertex by vertex."};
  app.set_version_flag("--version", std::string("zonotrace ") + ZT_VERSION);
  app.require_subcommand(1);
  int exitCode = 0;
  zonotrace::cli::addIntersectCommand(app, exitCode);
  zonotrace::cli::addPruneCommand(app, exitCode);
  zonotrace::cli::addAaDemoCommand(app, exitCode);
  zonotrace::cli::addBatchCommand(app, exitCode);
  zonotrace::cli::addBenchCommand(app, exitCode);
  zonotrace::cli::addViewCommand(app, exitCode);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every command-line error exits 1, as --help says.
    return app.exit(e) == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "zonotrace: error: " << e.what() << "\n";
    return 1;
  }
  return exitCode;
}
