// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender view`: an interactive viewer in the browser. The page (apps/web/, embedded in
// the binary) asks this server for frames, pixel inspections and the reproducing command
// line; the server holds the one mesh it was started with and its per-mesh structures.

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "apps/commands.h"
#include "apps/http_server.h"
#include "apps/scene.h"
#include "apps/web_assets.h"
#include "mesh/mesh_check.h"
#include "render/crossing_checks.h"
#include "render/image.h"
#include "render/renderer.h"
#include "tetrender/legend.h"
#include "tetrender/prepared_scene.h"
#include "tetrender/reports.h"
#include "tetrender/scene_file.h"
#include "tetrender/settings.h"

namespace tet {
namespace {

/// The largest image side a request may ask for (and --size may give).
constexpr int kMaxViewSide = 4096;
/// Transfer-function knots a request may carry, per list.
constexpr size_t kMaxKnots = 256;
/// Clients (page loads) tracked at once for "one render in flight per client".
constexpr size_t kMaxClients = 64;
/// Renders (frames and pixel inspections) in flight at once, over every client: more would
/// only share the same cores and hold more frames in memory. Beyond it: 503.
constexpr int kMaxRenders = 4;
constexpr int kHistogramBins = 64;

std::vector<cli::OptionSpec> viewOptionSpecs() {
  auto specs = sceneOptionSpecs();
  specs.push_back({"port", "N", "TCP port to listen on; 0: a free port chosen by the system", "0"});
  specs.push_back({"listen", "ADDR",
                   "address to listen on; anything but 127.0.0.1 is reachable from elsewhere "
                   "(a warning is printed; the token is then all that guards the viewer)",
                   "127.0.0.1"});
  specs.push_back({"help", "", "show this help", ""});
  return specs;
}

/// A request the viewer refuses: 400 with this one-line reason.
struct BadRequest {
  std::string reason;
};

/// A request the viewer cannot take now (renders in flight, memory): 503 with this reason.
struct Busy {
  std::string reason;
};

/// One of the kMaxRenders places for a render in flight, held for the render's duration.
class RenderSlot {
 public:
  explicit RenderSlot(std::atomic<int>& inFlight) : m_inFlight(inFlight), m_count(++inFlight) {
    if (m_count > kMaxRenders) {
      --m_inFlight;
      throw Busy{"busy: " + std::to_string(kMaxRenders) +
                 " renders in flight, the viewer's limit; try again"};
    }
  }
  ~RenderSlot() { --m_inFlight; }
  RenderSlot(const RenderSlot&) = delete;
  RenderSlot& operator=(const RenderSlot&) = delete;
  /// Renders in flight when this one started, itself included.
  int count() const { return m_count; }

 private:
  std::atomic<int>& m_inFlight;
  const int m_count;
};

std::string randomToken() {
  unsigned char bytes[24];
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  if (!urandom.read(reinterpret_cast<char*>(bytes), sizeof bytes))
    throw std::runtime_error("/dev/urandom: cannot read the access token's random bytes");
  static const char* kHex = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  return token;
}

/// Compares in time that depends on the lengths only, not on where the texts differ.
bool sameToken(const std::string& given, const std::string& token) {
  if (given.size() != token.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < token.size(); ++i) diff |= static_cast<unsigned char>(given[i] ^ token[i]);
  return diff == 0;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec3Text(const glm::dvec3& v) { return num(v.x) + "," + num(v.y) + "," + num(v.z); }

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

/// The query of one request, each name at most once and only from the names allowed.
class Query {
 public:
  Query(const std::vector<std::pair<std::string, std::string>>& params,
        const std::set<std::string>& allowed) {
    for (const auto& [name, value] : params) {
      if (!allowed.count(name)) throw BadRequest{"unknown parameter '" + name + "'"};
      if (!m_values.emplace(name, value).second)
        throw BadRequest{"parameter '" + name + "' given twice"};
    }
  }
  const std::map<std::string, std::string>& values() const { return m_values; }
  std::optional<std::string> text(const std::string& name) const {
    auto it = m_values.find(name);
    if (it == m_values.end()) return std::nullopt;
    return it->second;
  }
  std::optional<double> number(const std::string& name, double lo, double hi) const {
    auto t = text(name);
    if (!t) return std::nullopt;
    const auto v = cli::parseDouble(*t);
    if (!v || *v < lo || *v > hi)
      throw BadRequest{"parameter '" + name + "': '" + *t + "' is not a number in [" + num(lo) +
                       ", " + num(hi) + "]"};
    return v;
  }
  std::optional<int> integer(const std::string& name, int lo, int hi) const {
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
  std::optional<glm::dvec3> vec3(const std::string& name) const {
    auto t = text(name);
    if (!t) return std::nullopt;
    const auto v = numberList(name, *t, 3);
    if (v.size() != 3) throw BadRequest{"parameter '" + name + "': '" + *t + "' is not X,Y,Z"};
    return glm::dvec3(v[0], v[1], v[2]);
  }

 private:
  std::map<std::string, std::string> m_values;
};

/// Everything one frame or pixel request asks for.
struct ViewRequest {
  CameraSpec camera;
  BackendKind backend = BackendKind::kWalk;
  IntegratorSettings integrator;
  double termination = 0.0;
  glm::dvec3 background{0.0};
  TransferFunction tf = TransferFunction::ramp(0.0, 1.0);
  bool legend = false;
  std::string client;
  int x = -1, y = -1;
};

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

/// One client's requests: a newer one raises the older one's flag and waits for it.
struct ClientSlot {
  std::mutex inFlight;
  std::mutex flagMutex;
  std::shared_ptr<std::atomic<bool>> current;
};

struct MeshSummary {
  nlohmann::json check;
  std::vector<uint64_t> histogram;
};

class ViewServer {
 public:
  ViewServer(Scene scene, SceneSpec spec, std::vector<std::string> readerArgs, std::string meshPath)
      : m_scene(std::move(scene)),
        m_spec(std::move(spec)),
        m_readerArgs(std::move(readerArgs)),
        m_meshPath(std::move(meshPath)),
        m_token(randomToken()),
        // Refused at the start (memory), not mid-session.
        m_prepared(std::make_shared<const PreparedMesh>(m_scene.mesh, m_scene.meshLabel,
                                                        m_scene.source)) {
    try {
      m_prepared->sourceOptions(BackendKind::kWalk);  // the walk's per-mesh part, now
    } catch (const std::invalid_argument& e) {
      m_walkUnavailable = e.what();
    }
    summarise();
  }

  const std::string& token() const { return m_token; }

  HttpResponse handle(const HttpRequest& request) {
    // The token first: without it, nothing, not even whether a path exists.
    std::string given;
    for (const auto& [name, value] : request.params)
      if (name == "token") given = value;
    if (!sameToken(given, m_token))
      return {403, "text/plain; charset=utf-8", "missing or wrong token\n", {}};
    if (request.method != "GET" && request.method != "HEAD")
      return {405, "text/plain; charset=utf-8", "only GET is served\n", {{"Allow", "GET, HEAD"}}};
    try {
      if (request.path == "/" || request.path == "/index.html") {
        const Query onlyToken(request.params, {"token"});
        return page();
      }
      if (request.path == "/api/info") return json(info(Query(request.params, {"token"})));
      if (request.path == "/api/render") return frame(parseView(request.params, false));
      if (request.path == "/api/pixel") return json(inspect(parseView(request.params, true)));
      if (request.path == "/api/scene") return json(sceneCommand(parseView(request.params, false)));
      if (request.path.size() > 1) {
        if (auto asset = findWebAsset(request.path.substr(1))) {
          const Query onlyToken(request.params, {"token"});
          return {200, std::string(asset->contentType), std::string(asset->bytes), {}};
        }
      }
      return {404, "text/plain; charset=utf-8", "no such page: " + request.path + "\n", {}};
    } catch (const BadRequest& e) {
      return {400, "text/plain; charset=utf-8", e.reason + "\n", {}};
    } catch (const Busy& e) {
      return {503, "text/plain; charset=utf-8", e.reason + "\n", {{"Retry-After", "1"}}};
    }
  }

 private:
  static HttpResponse json(const nlohmann::json& j) {
    return {200, "application/json", j.dump(), {}};
  }

  HttpResponse page() const {
    auto asset = findWebAsset("index.html");
    std::string html(asset->bytes);
    for (size_t at; (at = html.find("__TOKEN__")) != std::string::npos;)
      html.replace(at, 9, m_token);
    HttpResponse r{200, "text/html; charset=utf-8", std::move(html), {}};
    r.headers = {{"Content-Security-Policy",
                  "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; "
                  "script-src 'self'; connect-src 'self'"},
                 {"Referrer-Policy", "no-referrer"}};
    return r;
  }

  void summarise() {
    m_summary.check = meshSummaryJson(checkMesh(m_scene.mesh));
    m_summary.histogram.assign(kHistogramBins, 0);
    const double lo = m_scene.mesh.scalarMin(), hi = m_scene.mesh.scalarMax();
    for (double s : m_scene.mesh.scalars()) {
      if (!std::isfinite(s)) continue;
      const int bin = hi > lo ? int((s - lo) / (hi - lo) * kHistogramBins) : 0;
      ++m_summary.histogram[std::clamp(bin, 0, kHistogramBins - 1)];
    }
  }

  static nlohmann::json tfJson(const TransferFunction& tf) {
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
  static nlohmann::json settingsJson() {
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

  nlohmann::json info(const Query&) const {
    const CameraSpec& c = m_scene.camera;
    const Bounds& b = m_scene.mesh.bounds();
    nlohmann::json backends = nlohmann::json::array();
    for (BackendKind k : kAllBackends) {
      nlohmann::json entry = {{"name", backendName(k)}, {"available", true}};
      if (k == BackendKind::kWalk && !m_walkUnavailable.empty())
        entry = {{"name", backendName(k)}, {"available", false}, {"reason", m_walkUnavailable}};
      backends.push_back(entry);
    }
    return {{"mesh", m_scene.meshLabel},
            {"vertices", m_scene.mesh.vertexCount()},
            {"tets", m_scene.mesh.tetCount()},
            {"field", m_scene.mesh.scalarName()},
            {"bounds_min", {b.lo.x, b.lo.y, b.lo.z}},
            {"bounds_max", {b.hi.x, b.hi.y, b.hi.z}},
            {"scalar_min", m_scene.mesh.scalarMin()},
            {"scalar_max", m_scene.mesh.scalarMax()},
            {"histogram", m_summary.histogram},
            {"check", m_summary.check},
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
            {"backend", backendName(m_scene.backend)},
            {"backends", backends},
            {"integrator", integratorName(m_scene.integrator.kind)},
            {"samples", m_scene.integrator.samples},
            {"unit_distance", m_scene.integrator.unitDistance},
            {"termination", m_scene.render.termination},
            {"legend", m_scene.legend},
            {"background", {m_scene.background.r, m_scene.background.g, m_scene.background.b}},
            {"transfer_function", tfJson(m_scene.tf)}};
  }

  ViewRequest parseView(const std::vector<std::pair<std::string, std::string>>& params,
                        bool pixel) const {
    std::set<std::string> allowed = viewParams();
    if (pixel) allowed.insert({"x", "y"});
    const Query q(params, allowed);
    ViewRequest r;
    r.camera = m_scene.camera;
    r.backend = m_scene.backend;
    r.integrator = m_scene.integrator;
    r.termination = m_scene.render.termination;
    r.background = m_scene.background;
    r.tf = m_scene.tf;
    r.legend = m_scene.legend;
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

  /// Raises the flag of the client's request in flight, waits for it to end, and returns
  /// the slot (locked) with this request's own flag.
  struct Turn {
    std::shared_ptr<ClientSlot> slot;
    std::unique_lock<std::mutex> lock;
    std::shared_ptr<std::atomic<bool>> cancel;
  };
  Turn takeTurn(const std::string& client) {
    Turn turn;
    turn.cancel = std::make_shared<std::atomic<bool>>(false);
    if (client.empty()) return turn;  // no client id: nothing to cancel or wait for
    {
      std::lock_guard<std::mutex> lock(m_clientsMutex);
      auto it = m_clients.find(client);
      if (it == m_clients.end()) {
        if (m_clients.size() >= kMaxClients) {
          for (auto i = m_clients.begin(); i != m_clients.end();)
            i = i->second.use_count() == 1 ? m_clients.erase(i) : std::next(i);
        }
        if (m_clients.size() >= kMaxClients) throw BadRequest{"too many clients at once"};
        it = m_clients.emplace(client, std::make_shared<ClientSlot>()).first;
      }
      turn.slot = it->second;
    }
    {
      std::lock_guard<std::mutex> lock(turn.slot->flagMutex);
      if (turn.slot->current) turn.slot->current->store(true);
      turn.slot->current = turn.cancel;
    }
    turn.lock = std::unique_lock<std::mutex>(turn.slot->inFlight);
    return turn;
  }



  /// The scene prepared for one request. The looks (backend, transfer function,
  /// integrator) of the latest requests are kept, one per backend, so that a camera move
  /// builds only the per-view part and a transfer-function edit keeps the per-mesh part.
  PreparedScene prepareRequest(BackendKind kind, const CameraSpec& camera,
                               const TransferFunction& tf, const IntegratorSettings& integrator) {
    if (kind == BackendKind::kWalk && !m_walkUnavailable.empty())
      throw BadRequest{"backend walk: " + m_walkUnavailable};
    std::shared_ptr<const PreparedLook> look;
    {
      std::lock_guard<std::mutex> lock(m_looksMutex);
      for (const auto& l : m_looks)
        if (l->same(kind, tf, integrator)) look = l;
    }
    if (look) return prepareView(std::move(look), camera);
    PreparedScene fresh = prepare(m_prepared, kind, tf, integrator, camera);
    std::lock_guard<std::mutex> lock(m_looksMutex);
    std::erase_if(m_looks, [kind](const auto& l) { return l->backend() == kind; });
    m_looks.push_back(fresh.look);
    return fresh;
  }

  /// The image, its render buffers and the response body, or 503 before any of them.
  static void requireFrameMemory(int width, int height) {
    try {
      requireMemory(uint64_t(width) * uint64_t(height) * (kRenderBytesPerPixel + 16),
                    "frame " + std::to_string(width) + "x" + std::to_string(height));
    } catch (const std::runtime_error& e) {
      throw Busy{e.what()};
    }
  }

  static double msSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
  }

  HttpResponse frame(const ViewRequest& r) {
    const Turn turn = takeTurn(r.client);
    const auto start = std::chrono::steady_clock::now();
    if (turn.cancel->load()) return {409, "text/plain; charset=utf-8", "superseded\n", {}};
    const RenderSlot slot(m_rendersInFlight);
    requireFrameMemory(r.camera.width, r.camera.height);
    const PreparedScene prepared = prepareRequest(r.backend, r.camera, r.tf, r.integrator);
    const auto& source = prepared.source;
    const double prepareMs = msSince(start);
    RenderSettings settings;
    settings.termination = r.termination;
    settings.cancel = turn.cancel.get();
    TraceStats stats;
    Image image = render(prepared.camera, *source, prepared.integrator(), settings, &stats);
    if (stats.cancelled)
      return {409, "text/plain; charset=utf-8", "superseded by a newer request\n", {}};
    if (r.legend) drawLegend(image, r.tf, m_scene.fieldName, r.background);
    // RGBA8, C + T·background as the PNG that `render` writes (linear values, clamped).
    const std::vector<float> rgb = image.composited(r.background);
    std::string body(size_t(image.width) * image.height * 4, '\xff');
    for (size_t i = 0; i < size_t(image.width) * image.height; ++i)
      for (int c = 0; c < 3; ++c)
        body[i * 4 + c] = char(std::lround(std::clamp(rgb[i * 3 + c], 0.0f, 1.0f) * 255.0f));
    const SourceStats& s = source->stats();
    HttpResponse res{200, "application/octet-stream", std::move(body), {}};
    res.headers = {{"X-Width", std::to_string(image.width)},
                   {"X-Renders-In-Flight", std::to_string(slot.count())},
                   {"X-Height", std::to_string(image.height)},
                   {"X-Frame-Ms", num(msSince(start))},
                   {"X-Prepare-Ms", num(prepareMs)},
                   {"X-Trace-Ms", num(stats.traceSeconds * 1e3)},
                   {"X-Crossings", std::to_string(stats.segments)},
                   {"X-Crossings-Integrated", std::to_string(stats.integrated)},
                   {"X-Tets-Kept", std::to_string(s.tetsKept)},
                   {"X-Culled-Opacity", std::to_string(s.tetsCulledOpacity)},
                   {"X-Culled-View", std::to_string(s.tetsCulledView)},
                   {"X-Culled-Degenerate", std::to_string(s.tetsCulledDegenerate)},
                   {"X-Backend", source->name()}};
    return res;
  }

  nlohmann::json inspect(const ViewRequest& r) {
    const Turn turn = takeTurn(r.client);
    const RenderSlot slot(m_rendersInFlight);
    const Camera camera(r.camera);
    RenderSettings settings;
    settings.termination = r.termination;
    std::vector<std::shared_ptr<const SegmentSource>> sources;
    nlohmann::json backends = nlohmann::json::array(), unavailable = nlohmann::json::array();
    for (BackendKind kind : kAllBackends) {
      std::shared_ptr<const SegmentSource> source;
      std::shared_ptr<const PreparedLook> look;
      try {
        const PreparedScene prepared = prepareRequest(kind, r.camera, r.tf, r.integrator);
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
    const CrossingComparison cmp = compareCrossings(m_scene.mesh, camera, pointers, 1 << 16,
                                                    TileRect{r.x, r.y, r.x + 1, r.y + 1});
    nlohmann::json disagreements = nlohmann::json::array();
    for (const CrossingDisagreement& d : cmp.listed)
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

  /// The `tetrender render` command line that reproduces the view (the transfer function
  /// goes to a file beside it, named in --tf).
  nlohmann::json sceneCommand(const ViewRequest& r) const {
    const std::string tfFile = "tetrender-view-tf.json";
    std::vector<std::string> args = {"render"};
    if (!m_meshPath.empty()) args.push_back(m_meshPath);
    args.insert(args.end(), m_readerArgs.begin(), m_readerArgs.end());
    const CameraSpec& c = r.camera;
    args.insert(args.end(),
                {"--eye", vec3Text(c.eye), "--target", vec3Text(c.target), "--up", vec3Text(c.up)});
    if (c.orthographic)
      args.insert(args.end(), {"--ortho-height", num(c.heightWorld)});
    else
      args.insert(args.end(), {"--fov", num(c.fovDeg)});
    args.insert(args.end(),
                {"--size", std::to_string(c.width) + "x" + std::to_string(c.height), "--backend",
                 backendName(r.backend), "--integrator", integratorName(r.integrator.kind),
                 "--samples", std::to_string(r.integrator.samples), "--table-size",
                 std::to_string(r.integrator.tableSize), "--unit-distance",
                 num(r.integrator.unitDistance), "--termination", num(r.termination),
                 "--background", vec3Text(r.background), "--tf", tfFile});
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
    view.source.cull = m_scene.source.cull;
    view.legend = r.legend;
    return {{"args", args},
            {"command", line},
            {"scene", nlohmann::json::parse(sceneJson(m_spec, view, ""))},
            {"transfer_function_file", tfFile},
            {"transfer_function", tfJson(r.tf)}};
  }

  Scene m_scene;
  SceneSpec m_spec;  ///< the scene as given (mesh path, reader settings)
  std::vector<std::string> m_readerArgs;
  std::string m_meshPath;
  std::string m_token;
  std::shared_ptr<const PreparedMesh> m_prepared;  ///< the scene's per-mesh part
  std::string m_walkUnavailable;
  MeshSummary m_summary;
  std::mutex m_looksMutex;
  std::vector<std::shared_ptr<const PreparedLook>> m_looks;
  std::mutex m_clientsMutex;
  std::map<std::string, std::shared_ptr<ClientSlot>> m_clients;
  std::atomic<int> m_rendersInFlight{0};
};

volatile std::sig_atomic_t g_stopSignal = 0;
extern "C" void onStopSignal(int sig) { g_stopSignal = sig; }

}  // namespace

int viewCommand(const std::vector<std::string>& words) {
  const auto specs = viewOptionSpecs();
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender view [MESH] [render options] [--port N] [--listen ADDR]",
        "Serves an interactive viewer of MESH (or the default scene) to a web browser: orbit,\n"
        "pan and zoom with the mouse (a coarse frame while dragging, full size when still),\n"
        "a transfer-function editor over the field's histogram, backend and integrator\n"
        "choice, and a pixel inspector that lists the crossings of a pixel's ray for every\n"
        "backend, disagreements settled by the exact test (as compare --pixel). Prints the\n"
        "URL to open, http://127.0.0.1:PORT/?token=..., on one line; every request needs that\n"
        "random token (403 otherwise). Listens on 127.0.0.1 only unless --listen is given;\n"
        "serves only its own page and this one mesh; frames larger than 4096x4096 are\n"
        "refused (400). Over SSH: ssh -L 8080:127.0.0.1:8080 HOST, run with --port 8080 there,\n"
        "open the URL here. SIGINT or SIGTERM (Ctrl-C) stops it.",
        specs);
    return 0;
  }
  if (auto size = args.getSize("size");
      size && (size->first > kMaxViewSide || size->second > kMaxViewSide))
    throw std::runtime_error("--size: " + *args.get("size") +
                             " is larger than the viewer's limit of " +
                             std::to_string(kMaxViewSide) + "x" + std::to_string(kMaxViewSide));
  const int port = args.getInt("port", 0, 65535).value_or(0);
  const std::string address = args.get("listen").value_or("127.0.0.1");

  std::vector<std::string> readerArgs;
  for (const auto& option : readerOptionSpecs())
    if (auto v = args.get(option.name)) readerArgs.insert(readerArgs.end(), {"--" + option.name, *v});
  if (args.has("no-cull")) readerArgs.push_back("--no-cull");

  const SceneSpec spec = sceneSpec(args);
  Scene scene = loadScene(args);
  const ThreadLimit limit(scene.threads);
  const int threads = limit.threads();
  const std::string meshPath = args.positional().empty() ? "" : args.positional()[0];
  std::cerr << "tetrender view: " << scene.meshLabel << ", " << scene.mesh.tetCount()
            << " tets; checking the mesh and building the walk\n";
  ViewServer viewer(std::move(scene), spec, readerArgs, meshPath);
  HttpServer server([&viewer](const HttpRequest& r) { return viewer.handle(r); });
  const int bound = server.bind(address, port);
  if (address != "127.0.0.1" && address != "localhost" && address != "::1")
    std::cerr << "tetrender view: warning: listening on " << address
              << ", reachable from other machines; anyone with the URL can use the viewer\n";
  const std::string host = address == "0.0.0.0" || address == "::" ? "127.0.0.1" : address;
  std::printf("http://%s:%d/?token=%s\n",
              host.find(':') != std::string::npos ? ("[" + host + "]").c_str() : host.c_str(),
              bound, viewer.token().c_str());
  std::fflush(stdout);

  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::atomic<bool> served{false};
  std::thread watcher([&server, &served] {
    while (!served.load() && g_stopSignal == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    server.stop();
  });
  const bool ok = server.serve();
  served = true;
  watcher.join();
  if (g_stopSignal != 0) {
    std::cerr << "tetrender view: stopped (" << strsignal(g_stopSignal) << ")\n";
    return 0;
  }
  if (!ok)
    throw std::runtime_error("the HTTP server on " + address + ":" + std::to_string(bound) +
                             " failed");
  return 0;
}

}  // namespace tet
