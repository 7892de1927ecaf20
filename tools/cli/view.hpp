#pragma once
// `zonotrace view`: a result (.json, .glb/.gltf) or a batch scene (.glb/.gltf) as one
// self-contained HTML page (three.js and the viewer's script inlined, see viewer/).
//
//   view_model.cpp — reads the input into the page's data (one JSON object, layout below)
//   view_page.cpp  — the page template (generated at build time from viewer/, see tools/CMakeLists.txt)
//                    and the substitution of the data into it
//   view_serve.cpp — a minimal HTTP/1.0 server on 127.0.0.1 for --serve
//
// Page data (what viewer/src/data.js reads; positions are float32-exact numbers relative to
// "origin", so the page keeps float32 precision for any model placement):
//   {"source", "kind": "result"|"scene", "status", "status_reason", "tolerance", "origin": [x,y,z],
//    "size" (largest bounding-box extent),
//    "curves":   [{"pair", "kind": "transversal"|"tangential"|"closed", "closed", "tangential", "ends",
//                  "length" (3D, model units), "xyz": [x,y,z,...], "uv": [u,v,...], "st": [s,t,...]}],
//    "points":   [{"pair", "xyz": [x,y,z], "uv": [u,v], "st": [s,t]}],
//    "overlaps": [{"pair", "uv": [...], "st": [...], "xyz": [...] (empty without patch A)}],
//    "unresolved": [{"pair", "a": [u0,u1,v0,v1], "b": [s0,s1,t0,t1], "reason", "xyz": [...]}],
//    "surfaces": [{"name", "group": "a"|"b"|model name, "face", "color": [r,g,b,a], "xyz", "index"}],
//    "pairs":    [{"name", "face_a", "face_b", "status", "curves": [i...], "points": [i...]}],
//    "counts":   {"curves", "points", "overlaps", "unresolved", "pairs"}  (what the input says it holds)}
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace zonotrace::cli::view {

/// The page template, generated at build time (viewer/build.mjs, or a stub when viewer/node_modules is
/// missing: kPageBuilt false). It holds the marker <!--ZT-DATA--> where the data goes.
extern const unsigned char kPageTemplate[];
extern const std::size_t kPageTemplateSize;
extern const bool kPageBuilt;

/// Reads `path` (.json result, .glb/.gltf result or batch scene). `casePath`, when set, is the case
/// file the result came from: its patches are drawn as surfaces (and map overlap and unresolved
/// regions into 3D). Throws std::runtime_error / std::invalid_argument naming the file.
nlohmann::json readViewData(const std::string& path, const std::optional<std::string>& casePath);

/// The whole page: the template with `data` inlined. Throws std::runtime_error when this binary
/// was built without the viewer bundle (viewer/node_modules missing at build time).
std::string renderPage(const nlohmann::json& data);

/// Serves `page` at http://127.0.0.1:port/ until the process is stopped; port 0 picks a free one.
/// Prints the URL (one line, flushed) to `announce` once listening.
[[noreturn]] void serve(const std::string& page, int port, std::ostream& announce);

}  // namespace zonotrace::cli::view
