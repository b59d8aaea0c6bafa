// SPDX-License-Identifier: AGPL-3.0-or-later
// The viewer's requests read into the library's terms, and its answers written back.
#include "apps/view/requests.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "apps/cli.h"
#include "apps/scene.h"
#include "mesh/mesh_check.h"
#include "render/renderer.h"
#include "render/segment_checks.h"
#include "tetrender/reports.h"
#include "tetrender/settings.h"

namespace tet {
namespace {

constexpr int kHistogramBins = 64;

std::string vec3Text(const glm::dvec3& v) {
  return viewNumber(v.x) + "," + viewNumber(v.y) + "," + viewNumber(v.z);
}

std::vector<double> numberList(const std::string& name, const std::string& text, size_t maxCount) {
  std::vector<double> values;
  size_t start = 0;
  if (text.empty()) throw BadRequest{"parameter '" + name + "' is empty"};
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const auto v = cli::parseDouble(text.substr(start, comma - start));
    if (!v)
      throw BadRequest{"parameter '" + name + "': '" + text.substr(start, comma - start) +
                       "' is not a finite number"};
    values.push_back(*v);
    if (values.size() > maxCount)
      throw BadRequest{"parameter '" + name + "': more than " + std::to_string(maxCount) +
                       " numbers"};
    start = comma + 1;
  }
  return values;
}

/// The parameters of a frame or pixel request: the settings the viewer takes (each under
/// its key in the settings table), the viewer's own, and the old names `unit` (for
/// unit_distance) and `ortho` (ortho_height, where 0 is a perspective camera).
const std::set<std::string>& viewParams() {
  static const std::set<std::string> names = [] {
    std::set<std::string> n = {"token", "client", "color", "opacity", "unit", "ortho"};
    for (const Setting& s : settings())
      if (s.places & kInViewer) n.emplace(s.key);
    return n;
  }();
  return names;
}

nlohmann::json tfJson(const TransferFunction& tf) {
  std::vector<double> rgb, points;
  for (const auto& k : tf.colorKnots()) rgb.insert(rgb.end(), {k.s, k.rgb.r, k.rgb.g, k.rgb.b});
  for (const auto& k : tf.opacityKnots()) points.insert(points.end(), {k.s, k.alpha, 0.5, 0.0});
  return nlohmann::json::array({{{"Name", "tetrender view"},
                                 {"ColorSpace", "RGB"},
                                 {"RGBPoints", rgb},
                                 {"Points", points}}});
}

/// The ranges and choices of the settings a request takes, from the settings table (the
/// page checks its inputs against them): key → {min, max} or {choices}.
nlohmann::json settingsJson() {
  nlohmann::json out = nlohmann::json::object();
  for (const Setting& s : settings()) {
    if (!(s.places & kInViewer)) continue;
    nlohmann::json entry = nlohmann::json::object();
    if (s.kind == SettingKind::kNumber || s.kind == SettingKind::kInteger ||
        s.kind == SettingKind::kSize) {
      entry["min"] = s.lo;
      entry["min_open"] = s.loOpen;
      if (std::isfinite(s.hi)) entry["max"] = s.hi;
      entry["max_open"] = s.hiOpen;
    }
    if (s.kind == SettingKind::kChoice) entry["choices"] = s.choices;
    out[std::string(s.key)] = entry;
  }
  return out;
}

}  // namespace

std::string viewNumber(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

Query::Query(const QueryParams& params, const std::set<std::string>& allowed) {
  for (const auto& [name, value] : params) {
    if (!allowed.count(name)) throw BadRequest{"unknown parameter '" + name + "'"};
    if (!m_values.emplace(name, value).second)
      throw BadRequest{"parameter '" + name + "' given twice"};
  }
}

std::optional<std::string> Query::text(const std::string& name) const {
  auto it = m_values.find(name);
  if (it == m_values.end()) return std::nullopt;
  return it->second;
}

std::optional<double> Query::number(const std::string& name, double lo, double hi) const {
  auto t = text(name);
  if (!t) return std::nullopt;
  const auto v = cli::parseDouble(*t);
  if (!v || *v < lo || *v > hi)
    throw BadRequest{"parameter '" + name + "': '" + *t + "' is not a number in [" +
                     viewNumber(lo) + ", " + viewNumber(hi) + "]"};
  return v;
}

std::optional<int> Query::integer(const std::string& name, int lo, int hi) const {
  auto t = text(name);
  if (!t) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(t->c_str(), &end, 10);
  if (t->empty() || *end != '\0' || errno != 0 || v < lo || v > hi)
    throw BadRequest{"parameter '" + name + "': '" + *t + "' is not an integer in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]"};
  return int(v);
}

ViewRequest parseViewRequest(const QueryParams& params, const Scene& scene, bool pixel) {
  std::set<std::string> allowed = viewParams();
  if (pixel) allowed.insert({"x", "y"});
  const Query q(params, allowed);
  ViewRequest r;
  r.camera = scene.camera;
  r.backend = scene.backend;
  r.integrator = scene.integrator;
  r.termination = scene.render.termination;
  r.background = scene.background;
  r.tf = scene.tf;
  r.legend = scene.legend;
  if (auto c = q.text("client")) {
    const bool ok =
        !c->empty() && c->size() <= 40 && std::all_of(c->begin(), c->end(), [](char ch) {
          return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_';
        });
    if (!ok) throw BadRequest{"parameter 'client': '" + *c + "' is not 1 to 40 of [A-Za-z0-9_-]"};
    r.client = *c;
  }
  // The settings, read and checked by the settings table, then put into the request.
  std::set<std::string> set;
  SceneSpec given;
  try {
    given = querySettings(q.values(), set);
  } catch (const std::invalid_argument& e) {
    throw BadRequest{e.what()};
  }
  if (given.eye) r.camera.eye = *given.eye;
  if (given.target) r.camera.target = *given.target;
  if (given.up) r.camera.up = *given.up;
  if (set.count("fov")) r.camera.fovDeg = given.fovDeg;
  if (given.orthoHeight) {
    r.camera.orthographic = true;
    r.camera.heightWorld = *given.orthoHeight;
  } else if (auto v = q.number("ortho", 0.0, 1e300)) {
    r.camera.orthographic = *v > 0.0;
    if (*v > 0.0) r.camera.heightWorld = *v;
  }
  if (set.count("size")) {
    // The server's own bound on a frame, below the setting's range.
    if (given.width > kMaxViewSide || given.height > kMaxViewSide)
      throw BadRequest{"parameter 'size': " + *q.text("size") + " is larger than the limit of " +
                       std::to_string(kMaxViewSide) + "x" + std::to_string(kMaxViewSide)};
    r.camera.width = given.width;
    r.camera.height = given.height;
  }
  try {
    Camera check(r.camera);
  } catch (const std::invalid_argument& e) {
    throw BadRequest{std::string("camera: ") + e.what()};
  }
  if (set.count("backend")) r.backend = given.backend;
  if (set.count("integrator")) r.integrator.kind = given.integrator;
  if (set.count("samples")) r.integrator.samples = given.samples;
  if (set.count("table_size")) r.integrator.tableSize = given.tableSize;
  if (given.unitDistance) r.integrator.unitDistance = *given.unitDistance;
  if (set.count("termination")) r.termination = given.termination;
  if (set.count("legend")) r.legend = given.legend;
  const auto color = q.text("color"), opacity = q.text("opacity");
  if (color || opacity) {
    std::vector<ColorKnot> colorKnots = r.tf.colorKnots();
    std::vector<OpacityKnot> opacityKnots = r.tf.opacityKnots();
    if (color) {
      const auto v = numberList("color", *color, 4 * kMaxKnots);
      if (v.size() % 4 != 0) throw BadRequest{"parameter 'color': not a list of s,r,g,b knots"};
      colorKnots.clear();
      for (size_t k = 0; k < v.size(); k += 4)
        colorKnots.push_back({v[k], {v[k + 1], v[k + 2], v[k + 3]}});
    }
    if (opacity) {
      const auto v = numberList("opacity", *opacity, 2 * kMaxKnots);
      if (v.size() % 2 != 0) throw BadRequest{"parameter 'opacity': not a list of s,alpha knots"};
      opacityKnots.clear();
      for (size_t k = 0; k < v.size(); k += 2) opacityKnots.push_back({v[k], v[k + 1]});
    }
    try {
      r.tf = TransferFunction(std::move(colorKnots), std::move(opacityKnots));
    } catch (const std::invalid_argument& e) {
      throw BadRequest{std::string("transfer function: ") + e.what()};
    }
  }
  if (pixel) {
    const auto x = q.integer("x", 0, r.camera.width - 1);
    const auto y = q.integer("y", 0, r.camera.height - 1);
    if (!x || !y) throw BadRequest{"parameters 'x' and 'y' are needed"};
    r.x = *x;
    r.y = *y;
  }
  return r;
}

MeshSummary summariseMesh(const TetMesh& mesh) {
  MeshSummary summary;
  summary.check = meshSummaryJson(checkMesh(mesh));
  summary.histogram.assign(kHistogramBins, 0);
  const double lo = mesh.scalarMin(), hi = mesh.scalarMax();
  for (double s : mesh.fieldValues()) {  // per tet for cell data
    if (!std::isfinite(s)) continue;
    const int bin = hi > lo ? int((s - lo) / (hi - lo) * kHistogramBins) : 0;
    ++summary.histogram[std::clamp(bin, 0, kHistogramBins - 1)];
  }
  return summary;
}

nlohmann::json infoJson(const Scene& scene, const MeshSummary& summary,
                        const std::string& walkUnavailable) {
  const CameraSpec& c = scene.camera;
  const Bounds& b = scene.mesh.bounds();
  nlohmann::json backends = nlohmann::json::array();
  for (BackendKind k : kAllBackends) {
    nlohmann::json entry = {{"name", backendName(k)}, {"available", true}};
    if (k == BackendKind::kWalk && !walkUnavailable.empty())
      entry = {{"name", backendName(k)}, {"available", false}, {"reason", walkUnavailable}};
    backends.push_back(entry);
  }
  return {{"mesh", scene.meshLabel},
          {"vertices", scene.mesh.vertexCount()},
          {"tets", scene.mesh.tetCount()},
          {"field", scene.mesh.scalarName()},
          {"bounds_min", {b.lo.x, b.lo.y, b.lo.z}},
          {"bounds_max", {b.hi.x, b.hi.y, b.hi.z}},
          {"scalar_min", scene.mesh.scalarMin()},
          {"scalar_max", scene.mesh.scalarMax()},
          {"histogram", summary.histogram},
          {"check", summary.check},
          {"max_side", kMaxViewSide},
          {"settings", settingsJson()},
          {"max_renders", kMaxRenders},
          {"camera",
           {{"eye", {c.eye.x, c.eye.y, c.eye.z}},
            {"target", {c.target.x, c.target.y, c.target.z}},
            {"up", {c.up.x, c.up.y, c.up.z}},
            {"fov", c.fovDeg},
            {"ortho", c.orthographic ? c.heightWorld : 0.0},
            {"width", c.width},
            {"height", c.height}}},
          {"backend", backendName(scene.backend)},
          {"backends", backends},
          {"integrator", integratorName(scene.integrator.kind)},
          {"samples", scene.integrator.samples},
          {"unit_distance", scene.integrator.unitDistance},
          {"termination", scene.render.termination},
          {"legend", scene.legend},
          {"background", {scene.background.r, scene.background.g, scene.background.b}},
          {"transfer_function", tfJson(scene.tf)}};
}

nlohmann::json sceneCommandJson(const ViewRequest& r, const Scene& scene, const SceneSpec& spec,
                                const std::string& meshPath,
                                const std::vector<std::string>& readerArgs) {
  const std::string tfFile = "tetrender-view-tf.json";
  std::vector<std::string> args = {"render"};
  if (!meshPath.empty()) args.push_back(meshPath);
  args.insert(args.end(), readerArgs.begin(), readerArgs.end());
  const CameraSpec& c = r.camera;
  args.insert(args.end(),
              {"--eye", vec3Text(c.eye), "--target", vec3Text(c.target), "--up", vec3Text(c.up)});
  if (c.orthographic)
    args.insert(args.end(), {"--ortho-height", viewNumber(c.heightWorld)});
  else
    args.insert(args.end(), {"--fov", viewNumber(c.fovDeg)});
  args.insert(
      args.end(),
      {"--size", std::to_string(c.width) + "x" + std::to_string(c.height), "--backend",
       backendName(r.backend), "--integrator", integratorName(r.integrator.kind), "--samples",
       std::to_string(r.integrator.samples), "--table-size", std::to_string(r.integrator.tableSize),
       "--unit-distance", viewNumber(r.integrator.unitDistance), "--termination",
       viewNumber(r.termination), "--background", vec3Text(r.background), "--tf", tfFile});
  if (r.legend) args.push_back("--legend");
  std::string line = "tetrender";
  for (const auto& a : args)
    line += " " + (a.find_first_of(" '\"$\\") == std::string::npos ? a : "'" + a + "'");
  // The scene file of the view (tetrender render --scene FILE), mesh path absolute so
  // that it works wherever the browser saves it.
  Scene view;
  view.camera = r.camera;
  view.tf = r.tf;
  view.backend = r.backend;
  view.integrator = r.integrator;
  view.background = r.background;
  view.render.termination = r.termination;
  view.source.cull = scene.source.cull;
  view.legend = r.legend;
  return {{"args", args},
          {"command", line},
          {"scene", nlohmann::json::parse(sceneJson(spec, view, ""))},
          {"transfer_function_file", tfFile},
          {"transfer_function", tfJson(r.tf)}};
}

nlohmann::json pixelInspectionJson(const TetMesh& mesh, const ViewRequest& r,
                                   const std::function<PreparedScene(BackendKind)>& prepareFor) {
  const Camera camera(r.camera);
  RenderSettings settings;
  settings.termination = r.termination;
  std::vector<std::shared_ptr<const SegmentSource>> sources;
  nlohmann::json backends = nlohmann::json::array(), unavailable = nlohmann::json::array();
  for (BackendKind kind : kAllBackends) {
    std::shared_ptr<const SegmentSource> source;
    std::shared_ptr<const PreparedLook> look;
    try {
      const PreparedScene prepared = prepareFor(kind);
      source = prepared.source;
      look = prepared.look;
    } catch (const BadRequest& e) {  // the walk, on a mesh it cannot take
      unavailable.push_back(e.reason);
      continue;
    }
    const PixelTrace trace = tracePixel(*source, look->integrator(), settings, r.x, r.y);
    nlohmann::json traced = pixelTraceJson(trace, r.background);
    traced["backend"] = source->name();
    backends.push_back(std::move(traced));
    sources.push_back(std::move(source));
  }
  std::vector<const SegmentSource*> pointers;
  for (const auto& s : sources) pointers.push_back(s.get());
  const SegmentComparison cmp =
      compareSegments(mesh, camera, pointers, 1 << 16, TileRect{r.x, r.y, r.x + 1, r.y + 1});
  nlohmann::json disagreements = nlohmann::json::array();
  for (const SegmentDisagreement& d : cmp.listed)
    disagreements.push_back(disagreementJson(d, cmp.backends));
  const Ray ray = camera.pixelRay(r.x, r.y);
  return {{"x", r.x},
          {"y", r.y},
          {"ray_origin", {ray.origin.x, ray.origin.y, ray.origin.z}},
          {"ray_dir", {ray.dir.x, ray.dir.y, ray.dir.z}},
          {"backends", backends},
          {"unavailable", unavailable},
          {"disagreements", disagreements},
          {"agree", cmp.agrees()},
          {"summary", cmp.summary()}};
}

std::string frameBytes(const Image& image, const glm::dvec3& background) {
  const std::vector<float> rgb = image.composited(background);
  std::string body(size_t(image.width) * image.height * 4, '\xff');
  for (size_t i = 0; i < size_t(image.width) * image.height; ++i)
    for (int c = 0; c < 3; ++c)
      body[i * 4 + c] = char(std::lround(std::clamp(rgb[i * 3 + c], 0.0f, 1.0f) * 255.0f));
  return body;
}

}  // namespace tet
