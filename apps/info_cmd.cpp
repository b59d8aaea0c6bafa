// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender info IMAGE`: the scene an image rendered by tetrender keeps in its metadata.
#include <iostream>
#include <stdexcept>

#include "apps/cli.h"
#include "apps/commands.h"
#include "tetrender/scene_file.h"

namespace tet {

int infoCommand(const std::vector<std::string>& words) {
  const std::vector<cli::OptionSpec> specs = {{"help", "", "show this help", ""}};
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender info IMAGE",
        "Prints the scene file that IMAGE keeps in its metadata (tetrender render stores it in\n"
        "every image it writes: a PNG text chunk, an EXR string attribute, the TIFF\n"
        "ImageDescription), as JSON on stdout, mesh paths absolute as they were resolved.\n"
        "`tetrender render --scene IMAGE` renders it again, bit for bit. The version of\n"
        "tetrender that rendered it goes to stderr. Exit 1 when IMAGE holds no scene.",
        specs);
    return 0;
  }
  if (args.positional().empty())
    throw std::runtime_error("info: no IMAGE given (tetrender info IMAGE)");
  const std::string path = args.positional()[0];
  const StoredScene stored = readImageScene(path);
  std::cerr << path << ": rendered by tetrender "
            << (stored.version.empty() ? "(version not recorded)" : stored.version) << "\n";
  std::cout << stored.json;
  if (stored.json.empty() || stored.json.back() != '\n') std::cout << "\n";
  return 0;
}

}  // namespace tet
