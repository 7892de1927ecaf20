#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "targets.hpp"

namespace zonotrace::fuzz {

TempFile::TempFile(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  static std::atomic<unsigned> counter{0};
  const char* dir = std::getenv("TMPDIR");
  path_ = std::string(dir && *dir ? dir : "/tmp") + "/zt-fuzz-" + std::to_string(::getpid()) + "-" +
          std::to_string(counter++) + ext;
  std::ofstream out(path_, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw std::runtime_error("fuzz: cannot write " + path_);  // the harness, not the input
}

TempFile::~TempFile() {
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

}  // namespace zonotrace::fuzz
