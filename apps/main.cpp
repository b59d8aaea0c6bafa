// SPDX-License-Identifier: AGPL-3.0-or-later
// tetrender: direct volume rendering of tetrahedral meshes. Dispatches to subcommands.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/scene.h"
#include "mesh/option_error.h"

namespace tet {

const std::vector<CommandEntry>& commands() {
  static const std::vector<CommandEntry> kCommands = {
      {"render", renderCommand, "ray-cast a tetrahedral mesh to an image"},
      {"compare", compareCommand, "every backend on one view, disagreements settled exactly"},
      {"check", checkCommand, "check a mesh: orientation, quality, topology (exit 0 valid)"},
      {"mesh", meshCommand, "tetrahedralise a closed surface with TetGen, with a field"},
      {"view", viewCommand, "interactive viewer in a web browser, with a pixel inspector"},
      {"bench", benchCommand, "speed against error of every integrator on one scene"},
      {"partition", partitionCommand, "write a mesh as K pieces of a ParaView .pvtu"},
      {"info", infoCommand, "print the scene an image rendered by tetrender keeps"},
  };
  return kCommands;
}

}  // namespace tet

namespace {

void printUsage() {
  std::cout << "Usage: tetrender COMMAND [options]\n\n"
               "Direct volume rendering of unstructured tetrahedral meshes.\n\nCommands:\n";
  for (const auto& c : tet::commands()) {
    std::string name = c.name;
    std::cout << "  " << name << std::string(name.size() < 10 ? 10 - name.size() : 1, ' ')
              << c.summary << "\n";
  }
  std::cout << "\n'tetrender COMMAND --help' describes each command's options.\n"
               "'tetrender' alone renders the default scene to tetrender.png.\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> words(argv + 1, argv + argc);
  try {
    const std::string name = words.empty() ? "" : words[0];
    // No command, or options only: `tetrender [--size 256x256 ...]` renders.
    if (name.empty() || (name.rfind("--", 0) == 0 && name != "--help"))
      return tet::renderCommand(words);
    if (name == "--help" || name == "-h" || name == "help") {
      printUsage();
      return 0;
    }
    for (const auto& c : tet::commands()) {
      if (name == c.name) return c.run(std::vector<std::string>(words.begin() + 1, words.end()));
    }
    std::cerr << "tetrender: unknown command '" << name << "' (see tetrender --help)\n";
    return 2;
  } catch (const tet::OptionError& e) {
    // A library setting out of range: named by the flag that sets it.
    std::cerr << "tetrender: " << tet::flagForSetting(e.option()) << ": " << e.message() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "tetrender: " << e.what() << "\n";
    return 1;
  }
}
