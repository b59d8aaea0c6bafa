// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender partition`: any mesh tetrender reads, written as K spatially coherent pieces of
// a ParaView parallel unstructured grid (.pvtu), for `tetrender-mpi` to read in parallel.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/scene.h"
#include "io/mesh_reader.h"
#include "io/pvtu.h"
#include "mesh/kd_partition.h"
#include "tetrender/default_scene.h"

namespace tet {
namespace {

std::vector<cli::OptionSpec> partitionOptionSpecs() {
  std::vector<cli::OptionSpec> specs = {
      {"pieces", "K", "number of pieces (1 … 65536)", ""},
      {"out", "DIR/NAME.pvtu", "the index; the pieces go to DIR/NAME/NAME_k.vtu", ""}};
  for (auto& spec : readerOptionSpecs()) specs.push_back(std::move(spec));
  specs.push_back({"quiet", "", "print nothing but errors", ""});
  specs.push_back({"help", "", "show this help", ""});
  return specs;
}

}  // namespace

int partitionCommand(const std::vector<std::string>& words) {
  const auto specs = partitionOptionSpecs();
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender partition [MESH] --pieces K --out DIR/NAME.pvtu",
        "Writes MESH (any format `tetrender render` reads; none: the default scene) as K\n"
        "pieces of a ParaView parallel unstructured grid. The pieces are the regions of a\n"
        "k-d split of the bounding box balanced by tet count; each tet goes whole to the\n"
        "region of its centroid, so the pieces hold exactly the mesh's tets, points and\n"
        "scalar. ParaView opens the .pvtu; `mpirun -n N tetrender-mpi render NAME.pvtu`\n"
        "reads it with every process reading only its share of the pieces.",
        specs);
    return 0;
  }
  const auto pieces = args.getInt("pieces", 1, 65536);
  if (!pieces) throw std::runtime_error("partition: --pieces K is required");
  const auto out = args.get("out");
  if (!out) throw std::runtime_error("partition: --out DIR/NAME.pvtu is required");
  const std::filesystem::path outPath(*out);
  if (outPath.extension() != ".pvtu")
    throw std::runtime_error("--out: '" + *out + "' does not end in .pvtu");
  if (!outPath.parent_path().empty() && !std::filesystem::is_directory(outPath.parent_path()))
    throw std::runtime_error("--out: folder '" + outPath.parent_path().string() +
                             "' does not exist");
  const auto start = std::chrono::steady_clock::now();
  const TetMesh mesh = args.positional().empty()
                           ? defaultSceneMesh()
                           : readMesh(args.positional()[0], meshReadOptions(args));
  if (mesh.cellData())
    throw std::runtime_error(args.positional()[0] + ": '" + mesh.scalarName() +
                             "' is cell data, which partition does not write; add --cell-to-point");
  const KdPartition kd(mesh.bounds(), sampleCentroids(mesh, 1), *pieces);
  const std::vector<TetMesh> parts = kd.pieces(mesh);
  writePvtu(*out, parts);
  if (!args.has("quiet")) {
    size_t largest = 0;
    for (const TetMesh& p : parts) largest = std::max(largest, p.tetCount());
    std::printf("wrote %s: %zu tets in %d pieces (largest %zu tets), %.3f s\n",
                std::filesystem::absolute(*out).lexically_normal().c_str(), mesh.tetCount(),
                *pieces, largest,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return 0;
}

}  // namespace tet
