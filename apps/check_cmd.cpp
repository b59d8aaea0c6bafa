// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender check`: read a mesh, check it (mesh/mesh_check.h), print the report, exit
// 0 when valid, 1 when not, 2 when the input cannot be read.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/scene.h"
#include "io/gmsh_files.h"
#include "io/mesh_reader.h"
#include "io/mesh_writer.h"
#include "mesh/mesh_check.h"
#include "tetrender/default_scene.h"
#include "tetrender/reports.h"

namespace tet {
namespace {

std::vector<cli::OptionSpec> checkOptionSpecs() {
  std::vector<cli::OptionSpec> specs = {
      {"json", "FILE", "also write the report as JSON to FILE ('-': standard output only)", ""},
      {"tolerance", "T", "vertices closer than T (world units) are near duplicates; 0: exact only",
       "1e-9 x bounding-box diagonal"},
      {"fix", "OUT.node",
       "write a repaired mesh (reoriented, flat and duplicate tets dropped, "
       "duplicate vertices merged, unused vertices dropped)",
       ""},
      {"examples", "N", "how many example indices to list per defect", "10"},
  };
  for (auto& spec : readerOptionSpecs()) specs.push_back(std::move(spec));
  specs.push_back({"help", "", "show this help", ""});
  return specs;
}

}  // namespace

int checkCommand(const std::vector<std::string>& words) {
  const auto specs = checkOptionSpecs();
  std::string label;
  TetMesh mesh;
  CheckOptions options;
  std::optional<std::string> jsonPath, fixPath;
  std::vector<MeshRegion> regions;  // .msh / .mesh: physical volumes (Medit references)
  // Bad arguments and unreadable input: one line, exit 2 (1 means "read, and invalid").
  try {
    const cli::Args args(words, specs, 1);
    if (args.has("help")) {
      std::cout << cli::helpText(
          "tetrender check [MESH] [options]",
          "Checks a tetrahedral mesh with exact predicates (CGAL): orientation of every tet\n"
          "as read, zero-volume kinds, shape quality, duplicate and unused vertices,\n"
          "duplicate tets, faces in more than two tets, non-conforming faces, boundary\n"
          "closed and 2-manifold, connected components, non-finite scalars. A Gmsh .msh or\n"
          "Medit .mesh file also gets its regions listed (physical volumes, references).\n"
          "Exit 0 when valid, 1 when not (with --fix: whether the repaired mesh is valid),\n"
          "2 when MESH cannot be read. Without MESH it checks the default scene.",
          specs);
      return 0;
    }
    jsonPath = args.get("json");
    fixPath = args.get("fix");
    if (auto t = args.getDouble("tolerance")) {
      if (*t < 0.0) throw std::runtime_error("--tolerance: must be >= 0");
      options.tolerance = *t;
    }
    if (auto n = args.getInt("examples", 0, 1000000)) options.maxExamples = size_t(*n);
    if (args.positional().empty()) {
      label = kDefaultSceneLabel;
      mesh = defaultSceneMesh();
    } else {
      label = args.positional()[0];
      if (isGmshOrMeditPath(label) && std::filesystem::exists(label)) {
        GmshMesh file = readGmshFile(label);
        regions = meshRegions(file);
        mesh = gmshToTetMesh(std::move(file), meshReadOptions(args).field, label);
      } else {
        mesh = readMesh(label, meshReadOptions(args));
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "tetrender: " << e.what() << "\n";
    return 2;
  }

  const MeshReport report = checkMesh(mesh, options);
  const bool jsonOnly = jsonPath && *jsonPath == "-";
  nlohmann::json j = meshReportJson(label, report);
  if (!jsonOnly) printMeshReport(std::cout, label, report);
  if (!regions.empty()) {
    if (!jsonOnly) std::cout << "regions (Gmsh physical volumes / Medit references), by tag\n";
    nlohmann::json list = nlohmann::json::array();
    for (const MeshRegion& r : regions) {
      if (!jsonOnly)
        std::cout << "  " << r.tag << (r.name.empty() ? "" : " '" + r.name + "'") << ": " << r.tets
                  << " tets, volume " << r.volume << "\n";
      list.push_back({{"tag", r.tag}, {"name", r.name}, {"tets", r.tets}, {"volume", r.volume}});
    }
    j["regions"] = list;
  }

  bool valid = report.valid();
  if (fixPath) {
    const FixResult fixed = fixMesh(mesh, options);
    writeMesh(*fixPath, fixed.mesh);
    const MeshReport after = checkMesh(fixed.mesh, options);
    const FixSummary& s = fixed.summary;
    if (!jsonOnly) {
      std::cout << "fix: wrote " << *fixPath << " (" << fixed.mesh.vertexCount() << " vertices, "
                << fixed.mesh.tetCount() << " tets): merged " << s.mergedVertices
                << " vertices, reoriented " << s.reorientedTets << " tets, dropped "
                << s.droppedZeroVolumeTets << " zero-volume and " << s.droppedDuplicateTets
                << " duplicate tets and " << s.droppedUnusedVertices << " unused vertices\n";
      std::cout << "after fix: "
                << (after.valid() ? std::string("VALID")
                                  : "INVALID: " + std::to_string(after.defectCount()) +
                                        " defects remain (not repairable: faces in more than "
                                        "two tets, non-conforming faces, boundary, components, "
                                        "non-finite scalars)")
                << "\n";
    }
    j["fix"] = {{"path", *fixPath},
                {"merged_vertices", s.mergedVertices},
                {"reoriented_tets", s.reorientedTets},
                {"dropped_zero_volume_tets", s.droppedZeroVolumeTets},
                {"dropped_duplicate_tets", s.droppedDuplicateTets},
                {"dropped_unused_vertices", s.droppedUnusedVertices},
                {"after", meshReportJson(*fixPath, after)}};
    valid = after.valid();
  }
  if (jsonPath) {
    if (jsonOnly) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::ofstream out(*jsonPath);
      if (!out) throw std::runtime_error(*jsonPath + ": cannot write");
      out << j.dump(2) << "\n";
      if (!out) throw std::runtime_error(*jsonPath + ": write failed");
    }
  }
  return valid ? 0 : 1;
}

}  // namespace tet
