// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mesh/tet_mesh.h"
#include "render/camera.h"
#include "render/segment_checks.h"
#include "render/image.h"
#include "render/image_metrics.h"
#include "render/segment_source.h"
#include "tetrender/scene.h"

namespace tet {

/// How compareBackends() runs.
struct CompareOptions {
  size_t maxListed = 20;  ///< disagreements listed in the report
  /// Set: compare this one pixel (every backend's segments, the exhaustive exact reference
  /// over all contributing tets) and render no images.
  std::optional<std::pair<int, int>> pixel;
  /// Every backend against the exhaustive exact reference on every stride-th pixel in x
  /// and y; 0: off. Not with `pixel`.
  int referenceStride = 16;
  /// Called while a backend traces: (backend name, tiles done, tiles in all).
  std::function<void(const char*, size_t, size_t)> progress;
};

/// One backend's part in a comparison.
struct BackendRun {
  std::shared_ptr<const SegmentSource> source;
  double prepareSeconds = 0.0;
  TraceStats trace;
  Image image;  ///< empty when comparing one pixel
};

/// CompareOptions::pixel compared: the pixel's ray, every backend's segments of it, and the
/// exhaustive exact reference over all contributing tets.
struct PixelComparison {
  int x = 0, y = 0;
  Ray ray;
  std::vector<size_t> segments;  ///< per run: the segments it reported
  std::vector<double> length;    ///< per run: their total length
  size_t exactSegments = 0;      ///< segments of positive length the reference found
  double exactLength = 0.0;
};

/// What `tetrender compare` reports: every backend there is on one view.
struct CompareResult {
  std::vector<BackendRun> runs;          ///< the backends that could run, in kAllBackends order
  std::vector<std::string> unavailable;  ///< "name: why" for those that could not
  int threads = 0;                       ///< worker threads used
  /// Per run after the first: its image against the first run's (empty for one pixel).
  std::vector<ImageError> imageDifference;
  SegmentComparison segments;
  double compareSeconds = 0.0;  ///< time to compare the segment sets
  std::optional<PixelComparison> pixel;
  std::optional<ReferenceCheck> reference;
  /// The report, as `compare --json` writes it and the Python module returns it
  /// (docs/conventions.md §8; written by compareReportJson(), tetrender/reports.h).
  nlohmann::json report;
  /// True when every backend agrees up to zero-length touches, with each other and with the
  /// exact reference.
  bool agrees() const;
};

/// Builds every backend for the scene's view, renders with each (or traces the one pixel),
/// compares their segment sets pixel by pixel with every disagreement settled exactly,
/// the images against the first backend, and samples the exhaustive exact reference.
/// Throws OptionError("pixel") for a pixel outside the image.
CompareResult compareBackends(const Scene& scene, const CompareOptions& options);

/// The same for a mesh held elsewhere (a Scene from resolveSceneFor()).
CompareResult compareBackends(const Scene& scene, const TetMesh& mesh,
                              const CompareOptions& options);

}  // namespace tet
