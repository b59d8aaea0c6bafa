// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>
#include <vector>

namespace tet {

/// One time step of a ParaView collection (`.pvd`): its time and the files of its parts.
struct PvdStep {
  double time = 0.0;
  std::vector<std::string> files;  ///< resolved against the `.pvd`'s folder; one per part
  int line = 0;                    ///< the line of the step's first DataSet in the `.pvd`
};

/// The time steps a ParaView collection lists —
///   <VTKFile type="Collection"><Collection>
///     <DataSet timestep="0.5" part="0" file="piece_0.vtu"/> …
/// — in increasing time, as ParaView plays them; DataSets of the same timestep are the
/// parts of one step, in their order in the file. A DataSet without `timestep` is step 0
/// (ParaView's default). Reads only the index, not the files, but checks that every file
/// exists. Throws std::runtime_error naming the `.pvd`, the line and the value at fault
/// (bad XML, not a Collection, no DataSet, no `file`, a timestep that is not a number, a
/// file that does not exist).
std::vector<PvdStep> readPvd(const std::string& path);

}  // namespace tet
