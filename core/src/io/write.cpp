// write()/writeFile() dispatch, format names, JSON, and the atomic file write.
#include "zonotrace/io/write.hpp"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <system_error>

#include "file_output.hpp"
#include "zonotrace/io/format_writers.hpp"

namespace zonotrace::io {
namespace fs = std::filesystem;

const char* toString(OutputFormat format) {
  switch (format) {
    case OutputFormat::Json: return "json";
    case OutputFormat::Gltf: return "gltf";
    case OutputFormat::Glb: return "glb";
    case OutputFormat::Vtp: return "vtp";
    case OutputFormat::Vtm: return "vtm";
  }
  return "unknown";
}

const char* extension(OutputFormat format) {
  switch (format) {
    case OutputFormat::Json: return ".json";
    case OutputFormat::Gltf: return ".gltf";
    case OutputFormat::Glb: return ".glb";
    case OutputFormat::Vtp: return ".vtp";
    case OutputFormat::Vtm: return ".vtm";
  }
  return "";
}

OutputFormat formatFromString(std::string_view name) {
  std::string lower(name);
  for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (OutputFormat f : {OutputFormat::Json, OutputFormat::Gltf, OutputFormat::Glb, OutputFormat::Vtp, OutputFormat::Vtm})
    if (lower == toString(f)) return f;
  throw std::invalid_argument("unknown output format '" + std::string(name) + "' (choose json, gltf, glb, vtp or vtm)");
}

OutputFormat formatFromExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (ext.size() < 2)
    throw std::invalid_argument("cannot tell the output format of '" + path +
                                "': no extension (use .json, .gltf, .glb, .vtp or .vtm)");
  try {
    return formatFromString(ext.substr(1));
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("cannot tell the output format of '" + path + "': unknown extension '" + ext +
                                "' (use .json, .gltf, .glb, .vtp or .vtm)");
  }
}

void writeJson(const IntersectionResult& result, const WriteOptions& options, std::ostream& out) {
  out << toJson(result).dump(options.jsonIndent) << '\n';
}

void write(const IntersectionResult& result, OutputFormat format, const WriteOptions& options, std::ostream& out) {
  switch (format) {
    case OutputFormat::Json: writeJson(result, options, out); break;
    case OutputFormat::Gltf: writeGltf(result, options, false, out); break;
    case OutputFormat::Glb: writeGltf(result, options, true, out); break;
    case OutputFormat::Vtp: writeVtp(result, options, out); break;
    case OutputFormat::Vtm:
      throw WriteError(
          "vtm needs a file path: a .vtm references a folder of .vtp pieces, so it cannot go to a stream "
          "(use writeFile, or write vtp)");
  }
  out.flush();
  if (!out) throw WriteError(std::string("writing ") + toString(format) + " failed: the output stream reported an error");
}

namespace {

std::string temporarySuffix() {
  static std::atomic<unsigned> counter{0};
  return ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

[[noreturn]] void fail(OutputFormat format, const std::string& path, const std::string& reason) {
  throw WriteError(std::string("cannot write ") + toString(format) + " to '" + path + "': " + reason);
}

fs::path parentOf(const std::string& path) {
  fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

void checkTarget(OutputFormat format, const std::string& path) {
  if (path.empty()) fail(format, path, "empty path");
  std::error_code ec;
  const fs::path parent = parentOf(path);
  if (!fs::is_directory(parent, ec)) fail(format, path, "folder '" + parent.string() + "' does not exist");
  if (fs::is_directory(fs::path(path), ec)) fail(format, path, "it is a directory");
}

}  // namespace

namespace detail {

void writeVtmAtomically(const std::string& path, const std::function<void(const std::string&)>& direct) {
  constexpr OutputFormat format = OutputFormat::Vtm;
  checkTarget(format, path);
  const fs::path target(path);
  const fs::path parent = parentOf(path);
  const std::string stem = target.stem().string();
  const fs::path tmpDir = parent / ("." + stem + ".vtm" + temporarySuffix());
  std::error_code ec;
  if (!fs::create_directory(tmpDir, ec) || ec)
    fail(format, path, "cannot create a temporary folder in '" + parent.string() + "': " +
                           (ec ? ec.message() : std::string("already exists")));
  try {
    direct((tmpDir / target.filename()).string());
    // Move the pieces folder: into an existing folder piece by piece (replacing old pieces of the
    // same name), else as a whole; then the .vtm itself, last, so it never references missing pieces.
    const fs::path newPieces = tmpDir / stem;
    const fs::path pieces = parent / stem;
    if (fs::exists(newPieces)) {
      if (fs::exists(pieces)) {
        if (!fs::is_directory(pieces)) fail(format, path, "'" + pieces.string() + "' exists and is not a folder");
        for (const auto& entry : fs::directory_iterator(newPieces)) {
          fs::rename(entry.path(), pieces / entry.path().filename(), ec);
          if (ec) fail(format, path, "cannot move piece into '" + pieces.string() + "': " + ec.message());
        }
      } else {
        fs::rename(newPieces, pieces, ec);
        if (ec) fail(format, path, "cannot create '" + pieces.string() + "': " + ec.message());
      }
    }
    fs::rename(tmpDir / target.filename(), target, ec);
    if (ec) fail(format, path, ec.message());
  } catch (const WriteError& e) {
    fs::remove_all(tmpDir, ec);
    const std::string what = e.what();
    if (what.rfind("cannot write ", 0) == 0) throw;
    fail(format, path, what);
  } catch (const std::exception& e) {
    fs::remove_all(tmpDir, ec);
    fail(format, path, e.what());
  }
  fs::remove_all(tmpDir, ec);
}

void writeStreamAtomically(OutputFormat format, const std::string& path, const std::function<void(std::ostream&)>& body) {
  checkTarget(format, path);
  // An existing non-regular target (/dev/stdout, a fifo) is written in place: renaming a
  // temporary over it would replace the device. Everything else goes through a temporary.
  std::error_code stc;
  const auto st = fs::status(fs::path(path), stc);
  if (!stc && fs::exists(st) && !fs::is_regular_file(st)) {
    std::ofstream direct(path, std::ios::binary);
    if (!direct) {
      const int err = errno;
      fail(format, path, err ? std::strerror(err) : "cannot open the file");
    }
    try {
      body(direct);
      direct.close();
      if (!direct) fail(format, path, "error while closing the file (disk full?)");
    } catch (const WriteError& e) {
      const std::string what = e.what();
      if (what.rfind("cannot write ", 0) == 0) throw;
      fail(format, path, what);
    } catch (const std::exception& e) {
      fail(format, path, e.what());
    }
    return;
  }
  const std::string tmp = path + temporarySuffix();
  std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
  if (!file) {
    const int err = errno;
    fail(format, path, err ? std::strerror(err) : "cannot open the file");
  }
  std::error_code ec;
  try {
    body(file);
    file.close();
    if (!file) fail(format, path, "error while closing the file (disk full?)");
  } catch (const WriteError& e) {
    file.close();
    fs::remove(tmp, ec);
    const std::string what = e.what();
    if (what.rfind("cannot write ", 0) == 0) throw;
    fail(format, path, what);
  } catch (const std::exception& e) {
    file.close();
    fs::remove(tmp, ec);
    fail(format, path, e.what());
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    fail(format, path, ec.message());
  }
}

}  // namespace detail

void writeFile(const IntersectionResult& result, OutputFormat format, const WriteOptions& options,
               const std::string& path) {
  if (format == OutputFormat::Vtm)
    detail::writeVtmAtomically(path, [&](const std::string& p) { writeVtmDirect(result, options, p); });
  else
    detail::writeStreamAtomically(format, path, [&](std::ostream& o) { write(result, format, options, o); });
}

void writeFile(const IntersectionResult& result, const WriteOptions& options, const std::string& path) {
  OutputFormat format;
  try {
    format = formatFromExtension(path);
  } catch (const std::invalid_argument& e) {
    throw WriteError(e.what());
  }
  writeFile(result, format, options, path);
}

}  // namespace zonotrace::io
