#pragma once
// Private to zonotrace::io: the all-or-nothing file writes behind writeFile() and writeSceneFile().
// Both check the target first (non-empty path, existing folder, not a directory) and throw
// WriteError "cannot write <format> to '<path>': <reason>".
#include <functional>
#include <iosfwd>
#include <string>

#include "zonotrace/io/write.hpp"

namespace zonotrace::io::detail {

/// `body` writes the whole file to a stream: into a temporary in the same folder, renamed over
/// `path` when complete (an existing non-regular target such as /dev/stdout is written in place).
void writeStreamAtomically(OutputFormat format, const std::string& path, const std::function<void(std::ostream&)>& body);

/// `direct(p)` writes a .vtm at p with its folder of pieces (VTK's layout) into a temporary folder;
/// the pieces are then moved next to `path` and the .vtm last, so it never names missing pieces.
void writeVtmAtomically(const std::string& path, const std::function<void(const std::string&)>& direct);

}  // namespace zonotrace::io::detail
