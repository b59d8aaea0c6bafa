// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

// The viewer's requests in the library's terms and its answers back: a query becomes the
// settings of a view (through the settings table, tetrender/settings.h), and what the
// library gives back becomes JSON or frame bytes. Nothing here holds state or renders: the
// server (apps/view/server.h) prepares and renders, through tetrender/.

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "render/image.h"
#include "tetrender/prepared_scene.h"
#include "tetrender/scene.h"
#include "tetrender/scene_file.h"

namespace tet {

/// The largest image side a request may ask for (and --size may give).
constexpr int kMaxViewSide = 4096;
/// Transfer-function knots a request may carry, per list.
constexpr size_t kMaxKnots = 256;
/// Renders (frames and pixel inspections) in flight at once, over every client: more would
/// only share the same cores and hold more frames in memory. Beyond it: 503.
constexpr int kMaxRenders = 4;

/// A request the viewer refuses: 400 with this one-line reason.
struct BadRequest {
  std::string reason;
};

/// A request the viewer cannot take now (renders in flight, memory): 503 with this reason.
struct Busy {
  std::string reason;
};

/// A request's query parameters in the order given (a name may repeat: refused by Query).
using QueryParams = std::vector<std::pair<std::string, std::string>>;

/// The query of one request, each name at most once and only from the names allowed.
class Query {
 public:
  Query(const QueryParams& params, const std::set<std::string>& allowed);
  const std::map<std::string, std::string>& values() const { return m_values; }
  std::optional<std::string> text(const std::string& name) const;
  std::optional<double> number(const std::string& name, double lo, double hi) const;
  std::optional<int> integer(const std::string& name, int lo, int hi) const;

 private:
  std::map<std::string, std::string> m_values;
};

/// Everything one frame, pixel or scene request asks for.
struct ViewRequest {
  CameraSpec camera;
  BackendKind backend = BackendKind::kWalk;
  IntegratorSettings integrator;
  double termination = 0.0;
  bool legend = false;
  glm::dvec3 background{0.0};
  TransferFunction tf = TransferFunction::ramp(0.0, 1.0);
  std::string client;  ///< the page load asking; empty: none given
  int x = -1, y = -1;  ///< the pixel of a pixel request
};

/// The request `params` make over the view of `scene`: the settings the viewer takes (each
/// under its key in the settings table), the viewer's own (client, color, opacity; x and y
/// when `pixel`), and the old names `unit` (unit_distance) and `ortho` (ortho_height, where
/// 0 is a perspective camera). Throws BadRequest naming the parameter at fault.
ViewRequest parseViewRequest(const QueryParams& params, const Scene& scene, bool pixel);

/// What the viewer knows of its mesh from the start: the check's headline figures and the
/// histogram of the field over its range.
struct MeshSummary {
  nlohmann::json check;
  std::vector<uint64_t> histogram;
};

/// Checks the mesh and bins its field (64 bins over [min, max]).
MeshSummary summariseMesh(const TetMesh& mesh);

/// /api/info: the mesh, its summary, the limits and settings' ranges the page checks its
/// inputs against, the starting view, and the backends (the walk with `walkUnavailable` as
/// its reason when that is not empty).
nlohmann::json infoJson(const Scene& scene, const MeshSummary& summary,
                        const std::string& walkUnavailable);

/// /api/scene: the `tetrender render` command line that reproduces the view (the transfer
/// function goes to a file beside it, named in --tf) and the view's scene file. `meshPath`
/// and `readerArgs` are how the viewer was started; `spec` its scene as given.
nlohmann::json sceneCommandJson(const ViewRequest& r, const Scene& scene, const SceneSpec& spec,
                                const std::string& meshPath,
                                const std::vector<std::string>& readerArgs);

/// /api/pixel: the pixel's trace with every backend (each prepared by `prepareFor`, which
/// throws BadRequest for a backend that cannot take the mesh: listed as unavailable), and
/// their segment sets compared, every disagreement settled by the exact test.
nlohmann::json pixelInspectionJson(const TetMesh& mesh, const ViewRequest& r,
                                   const std::function<PreparedScene(BackendKind)>& prepareFor);

/// A frame's bytes: RGBA8, C + T·background as the PNG that `render` writes (linear values,
/// clamped), rows top to bottom.
std::string frameBytes(const Image& image, const glm::dvec3& background);

/// A number as the viewer writes it, exactly (%.17g).
std::string viewNumber(double v);

}  // namespace tet
