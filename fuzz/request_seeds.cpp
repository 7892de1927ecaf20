// zt_fuzz_request_seeds OUT_DIR CASE.json...: one serialized IntersectRequest per case file (its
// patches and tolerance; every third with a small budget, formats and surfaces so the writers are
// in the corpus too). Regenerates fuzz/corpus/request/.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "convert.hpp"
#include "zonotrace/patch/case_file.hpp"

int main(int argc, char** argv) {
  using namespace zonotrace;
  if (argc < 3) {
    std::cerr << "usage: zt_fuzz_request_seeds OUT_DIR CASE.json...\n";
    return 1;
  }
  std::filesystem::create_directories(argv[1]);
  for (int i = 2; i < argc; ++i) {
    const IntersectionCase c = readCaseFile(argv[i]);
    v1::IntersectRequest req;
    server::patchToProto(c.a, req.mutable_a());
    server::patchToProto(c.b, req.mutable_b());
    req.mutable_options()->set_tolerance(c.tolerance);
    req.set_request_id(std::filesystem::path(argv[i]).stem().string());
    if (i % 3 == 0) {
      req.mutable_options()->set_work_budget(5000);
      req.mutable_options()->add_formats(v1::OUTPUT_FORMAT_JSON);
      req.mutable_options()->add_formats(i % 2 ? v1::OUTPUT_FORMAT_GLB : v1::OUTPUT_FORMAT_VTP);
      req.mutable_options()->set_with_surfaces(true);
      req.mutable_options()->set_with_parameter_planes(true);
    }
    std::ofstream out(std::string(argv[1]) + "/" + std::filesystem::path(argv[i]).stem().string() + ".bin",
                      std::ios::binary);
    req.SerializeToOstream(&out);
  }
  return 0;
}
