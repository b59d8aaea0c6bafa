// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>
#include <vector>

namespace tet {

/// A subcommand of `tetrender`: takes its arguments (after the subcommand's name) and
/// returns the process exit code. Throws on bad input; main() prints the one line.
using Command = int (*)(const std::vector<std::string>& args);

struct CommandEntry {
  const char* name;
  Command run;
  const char* summary;
};

int renderCommand(const std::vector<std::string>& args);
/// `tetrender compare`: every backend on one view, segment sets settled by exact geometry.
int compareCommand(const std::vector<std::string>& args);
/// `tetrender check`: exit 0 when the mesh is valid, 1 when not, 2 when unreadable.
int checkCommand(const std::vector<std::string>& args);
/// `tetrender mesh`: tetrahedralise a surface with TetGen (apps/mesh_cmd.cpp).
int meshCommand(const std::vector<std::string>& args);
/// `tetrender bench`: speed against error of every integrator on one scene
/// (docs/conventions.md §7).
int benchCommand(const std::vector<std::string>& args);

/// `tetrender view`: an interactive viewer served to a web browser (apps/view/server.cpp).
int viewCommand(const std::vector<std::string>& args);
/// `tetrender partition`: a mesh as K spatially coherent pieces of a .pvtu
/// (apps/partition_cmd.cpp).
int partitionCommand(const std::vector<std::string>& args);

/// `tetrender info`: the scene an image keeps in its metadata (apps/info_cmd.cpp).
int infoCommand(const std::vector<std::string>& args);

/// Every subcommand, in the order `tetrender --help` lists them.
const std::vector<CommandEntry>& commands();

}  // namespace tet
