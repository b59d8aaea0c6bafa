// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "io/pvd.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/segment_source.h"
#include "tetrender/prepared_scene.h"
#include "tetrender/scene.h"

// Animations: an orbit around the target (`--orbit N`) and a time series (a ParaView
// `.pvd`), each frame rendered over the prepared scene's longer-lived parts
// (tetrender/prepared_scene.h) — an orbit builds its per-mesh and per-look parts once and a
// view per frame; a time series a mesh part and a look per step, the camera and transfer
// function the same for every step.

namespace tet {

/// The cameras of an orbit of `frames` frames: frame k is `first` with its eye turned by
/// 360°·k/frames about the axis through `first.target` along `first.up`, right-handed
/// (counter-clockwise seen from the tip of up); target, up and the rest unchanged. Frame 0
/// is `first` itself.
std::vector<CameraSpec> orbitCameras(const CameraSpec& first, int frames);

/// One frame as rendered, handed to the caller to write before the next is traced.
struct AnimationFrame {
  int index = 0;  ///< from 0
  Image image;    ///< premultiplied C and A, with the legend drawn when the scene asks
  CameraSpec camera;
  TraceStats trace;
  SourceStats source;
  std::string backend;
  double prepareSeconds = 0.0;    ///< what this frame built (AnimationStats::framePrepareSeconds)
  const PvdStep* step = nullptr;  ///< a time series: the step (its files)
  const TetMesh* mesh = nullptr;  ///< the mesh rendered (valid during the call)
};

/// What an animation did, for the summary line and `--stats`.
struct AnimationStats {
  int frames = 0;
  double loadSeconds = 0.0;     ///< reading meshes (a time series: every step's)
  double prepareSeconds = 0.0;  ///< the sum of framePrepareSeconds
  std::vector<double> frameTraceSeconds;
  /// What each frame built: an orbit's frame 0 all three parts, its other frames their
  /// per-view part; a time series' every frame all three (each step is a new mesh).
  std::vector<double> framePrepareSeconds;
  uint64_t rays = 0, segments = 0;
};

/// Called with each frame in order; `progress(done, total)` over every frame's pixels.
using FrameSink = std::function<void(const AnimationFrame&)>;
using FrameProgress = std::function<void(size_t, size_t)>;

/// Renders `frames` frames of an orbit of `scene` around orbitCameras(scene.camera,
/// frames), with at most `scene.threads` threads. `mesh` is the one the scene was resolved
/// for (its own, or one held elsewhere: resolveSceneFor()).
AnimationStats renderOrbit(const Scene& scene, const TetMesh& mesh, int frames,
                           const FrameSink& sink, const FrameProgress& progress = nullptr);

/// A time series resolved: its steps (readPvd()) and one scene for all of them — the camera
/// and unit distance around the union of the steps' bounds, the default ramp over the union
/// of their scalar ranges (unless `spec` gives a transfer function) — read in one pass that
/// keeps the meshes it can hold in memory for the render.
struct TimeSeries {
  std::vector<PvdStep> steps;
  Scene scene;                ///< resolved for the whole series; its mesh empty
  std::vector<TetMesh> kept;  ///< per step: the mesh read in the first pass, or empty
  double loadSeconds = 0.0;
};

/// Reads `spec.mesh` (a `.pvd`) and every step for its extent. Throws std::runtime_error
/// naming the file at fault, or OptionError for a setting.
TimeSeries loadTimeSeries(const SceneSpec& spec);

/// Renders one frame per step of `series`, each step's mesh prepared anew (a mesh kept by
/// loadTimeSeries() is rendered from memory, any other read again and released after).
AnimationStats renderTimeSeries(TimeSeries& series, const SceneSpec& spec, const FrameSink& sink,
                                const FrameProgress& progress = nullptr);

/// True when `path` names a ParaView collection (.pvd).
bool isTimeSeriesPath(const std::string& path);

}  // namespace tet
