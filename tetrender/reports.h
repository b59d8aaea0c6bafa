// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "mesh/mesh_check.h"
#include "render/cull_mask.h"
#include "render/renderer.h"
#include "tetrender/compare.h"
#include "tetrender/render.h"
#include "tetrender/scene.h"

// The one writer of each report that tetrender gives (docs/conventions.md §8): the command
// line, the viewer and the Python module call these and add nothing but their own framing,
// so a report reads the same whichever front end wrote it.

namespace tet {

/// The report of `tetrender check` as text: orientation, quality, topology, scalars, and
/// VALID or INVALID with the defect count. `label` names the mesh.
void printMeshReport(std::ostream& out, const std::string& label, const MeshReport& report);

/// The same as JSON, as `check --json` writes it and the Python module's `Mesh.check()`
/// returns it.
nlohmann::json meshReportJson(const std::string& label, const MeshReport& report);

/// The check's headline figures (validity, defect count, the worst angles, the topology
/// verdicts), as the viewer's /api/info gives them under "check".
nlohmann::json meshSummaryJson(const MeshReport& report);

/// One disagreement of a pixel's ray, `backends` naming the bits of its `foundBy` and the
/// entries of its `lengths`: the tet, who found it, each length, the exact verdict and its
/// class. Without the pixel, which the caller knows (comparisonJson() adds "x" and "y").
nlohmann::json disagreementJson(const SegmentDisagreement& d,
                                const std::vector<std::string>& backends);

/// The segment-set comparison, as compare's report gives it under "segment_sets": counts,
/// per-backend missed and spurious segments, the summary line, and the listed
/// disagreements with their pixels.
nlohmann::json comparisonJson(const SegmentComparison& c);

/// The exhaustive exact reference check, as compare's report gives it under
/// "exact_reference"; `backends` names its per-backend entries.
nlohmann::json referenceCheckJson(const ReferenceCheck& r,
                                  const std::vector<std::string>& backends);

/// The report of `tetrender compare`, as `compare --json` writes it and the Python module's
/// `compare()` returns it: the scene, each backend's times and counts, the image
/// differences, the pixel or the exact reference, the segment sets and the verdict.
/// `mesh` is the one compared (the scene's own, or one held elsewhere).
nlohmann::json compareReportJson(const Scene& scene, const TetMesh& mesh,
                                 const CompareResult& result);

/// What a backend's structure holds and what building it culled, in the keys of `--stats`:
/// build_s, tets_kept, tets_culled_{opacity,view,degenerate} and structure_mb.
nlohmann::json sourceStatsJson(const SourceStats& s);

/// What a process holds besides the render's arrays: its anonymous memory before it read the
/// mesh (heap, runtime), and the pages of the program and its libraries resident after the
/// render (code runs in later, as the render first reaches it).
struct ProcessMemory {
  uint64_t atStart = 0;
  uint64_t codeAndLibraries = 0;
};
/// The `--stats` JSON of a render, without peak memory (the caller knows what its process
/// holds).
/// With `"memory"`: every array the render held by name (the mesh's, the backend's, the
/// image) and the process's own (`process_at_start`, `code_and_libraries`), so that
/// `"memory_mb"`, their sum, accounts for the peak RSS.
nlohmann::json renderStatsJson(const Scene& scene, const RenderResult& result,
                               const ProcessMemory& process = {});

/// One pixel's trace as the viewer's pixel inspector shows it: every segment (tet, t and s
/// at entry and exit, opacity, colour, T in front of it, what it added to C, whether it was
/// composited), and the pixel's colour over `background` with its alpha.
nlohmann::json pixelTraceJson(const PixelTrace& trace, const glm::dvec3& background);

}  // namespace tet
