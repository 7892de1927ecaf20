// The data inlined into the page template (viewer/build.mjs writes the template; the C++ side only
// substitutes one marker, so the page's markup and script live in viewer/ alone).
#include <stdexcept>
#include <string>

#include "view.hpp"

namespace zonotrace::cli::view {

std::string renderPage(const nlohmann::json& data) {
  if (!kPageBuilt)
    throw std::runtime_error(
        "this zonotrace was built without the viewer page (viewer/node_modules was missing): "
        "run `npm ci --prefix viewer` (scripts/setup does) and rebuild");
  const std::string page(reinterpret_cast<const char*>(kPageTemplate), kPageTemplateSize);
  static constexpr std::string_view marker = "<!--ZT-DATA-->";
  const std::size_t at = page.find(marker);
  if (at == std::string::npos) throw std::runtime_error("the viewer page template has no data marker");
  // The data sits in <script type="application/json">: no "<" may reach the HTML parser, or a
  // "</script>" or "<!--" inside a string (a file name, a reason) would end or break the element.
  // '<' can only occur inside JSON strings, where \u003c means the same character.
  std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string escaped;
  escaped.reserve(json.size());
  for (char ch : json) {
    if (ch == '<')
      escaped += "\\u003c";
    else
      escaped += ch;
  }
  return page.substr(0, at) + escaped + page.substr(at + marker.size());
}

}  // namespace zonotrace::cli::view
