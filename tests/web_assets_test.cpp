// SPDX-License-Identifier: AGPL-3.0-or-later
// The viewer's page as compiled into the binary (cmake/embed_files.cmake): byte for byte the
// files of apps/view/web/, every one of them, and nothing reachable by a path.
#include "apps/view/assets.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "test_paths.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

TEST(WebAssets, EmbeddedBytesAreTheFilesOfAppsWeb) {
  const fs::path dir = fs::path(TET_SOURCE_DIR) / "apps" / "view" / "web";
  std::set<std::string> onDisk, embedded;
  for (const auto& entry : fs::directory_iterator(dir)) onDisk.insert(entry.path().filename());
  for (const WebAsset& a : webAssets()) {
    embedded.insert(std::string(a.name));
    std::ifstream in(dir / std::string(a.name), std::ios::binary);
    ASSERT_TRUE(in) << a.name;
    std::ostringstream bytes;
    bytes << in.rdbuf();
    EXPECT_EQ(bytes.str(), std::string(a.bytes)) << a.name << " differs from its embedded copy";
    EXPECT_FALSE(a.contentType.empty()) << a.name;
  }
  EXPECT_EQ(onDisk, embedded) << "every file of apps/view/web/ is embedded (TET_WEB_FILES)";
  ASSERT_TRUE(findWebAsset("index.html"));
  EXPECT_NE(findWebAsset("index.html")->bytes.find("__TOKEN__"), std::string_view::npos);
}

TEST(WebAssets, NamesAreLookedUpNotOpened) {
  for (const char* name : {"", "/", "../CMakeLists.txt", "web/index.html", "./index.html",
                           "/index.html", "index.html/", "INDEX.HTML", "/etc/passwd"})
    EXPECT_FALSE(findWebAsset(name)) << name;
}

}  // namespace
}  // namespace tet
