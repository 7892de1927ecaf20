#pragma once
// Each subcommand of `zonotrace` registers itself on the app; its callback sets `exitCode`.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

namespace zonotrace::cli {

/// Validator of a count option (a work budget): a decimal integer in 1..2^64-1, checked on the
/// text before CLI11 converts it (the conversion alone would wrap "-5" and 2^64 silently).
inline CLI::Validator countOption() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc() || ptr != end || v == 0)  // also out of range
          return "must be an integer in 1..18446744073709551615, got '" + text + "'";
        return "";
      },
      "INT in 1..2^64-1");
}

/// Validator of a duration in seconds: a finite decimal number >= 0 (0: no limit), the whole text.
inline CLI::Validator secondsOption() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(v) || v < 0)
          return "must be a finite number of seconds >= 0, got '" + text + "'";
        return "";
      },
      "SECONDS >= 0");
}

void addPruneCommand(CLI::App& app, int& exitCode);
void addIntersectCommand(CLI::App& app, int& exitCode);
void addAaDemoCommand(CLI::App& app, int& exitCode);
void addBatchCommand(CLI::App& app, int& exitCode);
void addBenchCommand(CLI::App& app, int& exitCode);
void addViewCommand(CLI::App& app, int& exitCode);

}  // namespace zonotrace::cli
