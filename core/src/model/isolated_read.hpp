#pragma once
// Third-party readers (OCCT's STEP reader, OpenMesh's OBJ/OFF readers) run in a forked child
// process: a crash, an abort (Debian's OpenMesh is built with assertions on: "f /7" aborts in
// OBJReader.cc), or a hang there becomes a ModelError naming the file, never the end of the caller.
//
// Assumptions: models are loaded before the caller starts other threads (fork copies only the
// calling thread; a lock another thread held would stay held in the child; the batch loads its
// models first), and glibc's malloc, which stays usable in a forked child.
#include <functional>
#include <string>

namespace zonotrace::model {

/// Runs `read` in a child and returns what it returned. `read` returns 'O' + payload (then the
/// payload is returned here) or 'E' + a ModelError message (thrown here). The child is killed
/// after ZT_READER_TIMEOUT seconds (default 600). `reader` names it in errors ("OpenCASCADE's STEP
/// reader"). Throws ModelError naming `path` for a crash (with the signal), a timeout, an exit
/// without an answer. ZT_READER_IN_PROCESS=1 runs `read` in this process instead (to debug a
/// reader under gdb, or to compare: the answer is the same bytes).
std::string readInChildProcess(const std::string& path, const std::string& reader, const std::function<std::string()>& read);

}  // namespace zonotrace::model
