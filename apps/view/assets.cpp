// SPDX-License-Identifier: AGPL-3.0-or-later
// The viewer's page: the embedded files themselves are generated (cmake/embed_files.cmake).
#include "apps/view/assets.h"

namespace tet {

std::string pageWithToken(const std::string& token) {
  std::string html(findWebAsset("index.html")->bytes);
  static constexpr std::string_view kPlaceholder = "__TOKEN__";
  for (size_t at; (at = html.find(kPlaceholder)) != std::string::npos;)
    html.replace(at, kPlaceholder.size(), token);
  return html;
}

const std::vector<std::pair<std::string, std::string>>& pageHeaders() {
  static const std::vector<std::pair<std::string, std::string>> kHeaders = {
      {"Content-Security-Policy",
       "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; "
       "script-src 'self'; connect-src 'self'"},
      {"Referrer-Policy", "no-referrer"}};
  return kHeaders;
}

}  // namespace tet
