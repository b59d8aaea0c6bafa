// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender view`: an interactive viewer in the browser. The page (apps/view/web/, embedded
// in the binary) asks this server for frames, pixel inspections and the reproducing command
// line; the server holds the one mesh it was started with and its per-mesh structures.
#include "apps/view/server.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <thread>

#include "apps/commands.h"
#include "apps/scene.h"
#include "apps/view/assets.h"
#include "render/renderer.h"
#include "tetrender/legend.h"

namespace tet {
namespace {

/// Clients (page loads) tracked at once for "one render in flight per client".
constexpr size_t kMaxClients = 64;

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

/// The image, its render buffers and the response body, or 503 before any of them.
void requireFrameMemory(int width, int height) {
  try {
    requireMemory(uint64_t(width) * uint64_t(height) * (kRenderBytesPerPixel + 16),
                  "frame " + std::to_string(width) + "x" + std::to_string(height));
  } catch (const std::runtime_error& e) {
    throw Busy{e.what()};
  }
}

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

volatile std::sig_atomic_t g_stopSignal = 0;
extern "C" void onStopSignal(int sig) { g_stopSignal = sig; }

HttpResponse json(const nlohmann::json& j) { return {200, "application/json", j.dump(), {}}; }

HttpResponse text(int status, const std::string& line,
                  std::vector<std::pair<std::string, std::string>> headers = {}) {
  return {status, "text/plain; charset=utf-8", line + "\n", std::move(headers)};
}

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

}  // namespace

ViewServer::ViewServer(Scene scene, SceneSpec spec, std::vector<std::string> readerArgs,
                       std::string meshPath)
    : m_scene(std::move(scene)),
      m_spec(std::move(spec)),
      m_readerArgs(std::move(readerArgs)),
      m_meshPath(std::move(meshPath)),
      m_token(randomToken()),
      // Refused at the start (memory), not mid-session.
      m_prepared(
          std::make_shared<const PreparedMesh>(m_scene.mesh, m_scene.meshLabel, m_scene.source)) {
  try {
    m_prepared->sourceOptions(BackendKind::kWalk);  // the walk's per-mesh part, now
  } catch (const std::invalid_argument& e) {
    m_walkUnavailable = e.what();
  }
  m_summary = summariseMesh(m_scene.mesh);
}

HttpResponse ViewServer::handle(const HttpRequest& request) {
  // The token first: without it, nothing, not even whether a path exists.
  std::string given;
  for (const auto& [name, value] : request.params)
    if (name == "token") given = value;
  if (!sameToken(given, m_token)) return text(403, "missing or wrong token");
  if (request.method != "GET" && request.method != "HEAD")
    return text(405, "only GET is served", {{"Allow", "GET, HEAD"}});
  try {
    if (request.path == "/" || request.path == "/index.html") {
      const Query onlyToken(request.params, {"token"});
      return {200, "text/html; charset=utf-8", pageWithToken(m_token), pageHeaders()};
    }
    if (request.path == "/api/info") {
      const Query onlyToken(request.params, {"token"});
      return json(infoJson(m_scene, m_summary, m_walkUnavailable));
    }
    if (request.path == "/api/render")
      return frame(parseViewRequest(request.params, m_scene, false));
    if (request.path == "/api/pixel")
      return json(inspect(parseViewRequest(request.params, m_scene, true)));
    if (request.path == "/api/scene")
      return json(sceneCommandJson(parseViewRequest(request.params, m_scene, false), m_scene,
                                   m_spec, m_meshPath, m_readerArgs));
    if (request.path.size() > 1) {
      if (auto asset = findWebAsset(request.path.substr(1))) {
        const Query onlyToken(request.params, {"token"});
        return {200, std::string(asset->contentType), std::string(asset->bytes), {}};
      }
    }
    return text(404, "no such page: " + request.path);
  } catch (const BadRequest& e) {
    return text(400, e.reason);
  } catch (const Busy& e) {
    return text(503, e.reason, {{"Retry-After", "1"}});
  }
}

/// Raises the flag of the client's request in flight, waits for it to end, and returns
/// the slot (locked) with this request's own flag.
ViewServer::Turn ViewServer::takeTurn(const std::string& client) {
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
PreparedScene ViewServer::prepareRequest(BackendKind kind, const CameraSpec& camera,
                                         const TransferFunction& tf,
                                         const IntegratorSettings& integrator) {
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

HttpResponse ViewServer::frame(const ViewRequest& r) {
  const Turn turn = takeTurn(r.client);
  const auto start = std::chrono::steady_clock::now();
  if (turn.cancel->load()) return text(409, "superseded");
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
  if (stats.cancelled) return text(409, "superseded by a newer request");
  if (r.legend) drawLegend(image, r.tf, m_scene.fieldName, r.background);
  const SourceStats& s = source->stats();
  HttpResponse res{200, "application/octet-stream", frameBytes(image, r.background), {}};
  res.headers = {{"X-Width", std::to_string(image.width)},
                 {"X-Renders-In-Flight", std::to_string(slot.count())},
                 {"X-Height", std::to_string(image.height)},
                 {"X-Frame-Ms", viewNumber(msSince(start))},
                 {"X-Prepare-Ms", viewNumber(prepareMs)},
                 {"X-Trace-Ms", viewNumber(stats.traceSeconds * 1e3)},
                 {"X-Segments", std::to_string(stats.segments)},
                 {"X-Segments-Integrated", std::to_string(stats.integrated)},
                 // The old names, for one release (docs/conventions.md §8).
                 {"X-Crossings", std::to_string(stats.segments)},
                 {"X-Crossings-Integrated", std::to_string(stats.integrated)},
                 {"X-Tets-Kept", std::to_string(s.tetsKept)},
                 {"X-Culled-Opacity", std::to_string(s.tetsCulledOpacity)},
                 {"X-Culled-View", std::to_string(s.tetsCulledView)},
                 {"X-Culled-Degenerate", std::to_string(s.tetsCulledDegenerate)},
                 {"X-Backend", source->name()}};
  return res;
}

nlohmann::json ViewServer::inspect(const ViewRequest& r) {
  const Turn turn = takeTurn(r.client);
  const RenderSlot slot(m_rendersInFlight);
  return pixelInspectionJson(m_scene.mesh, r, [&](BackendKind kind) {
    return prepareRequest(kind, r.camera, r.tf, r.integrator);
  });
}

int viewCommand(const std::vector<std::string>& words) {
  const auto specs = viewOptionSpecs();
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender view [MESH] [render options] [--port N] [--listen ADDR]",
        "Serves an interactive viewer of MESH (or the default scene) to a web browser: orbit,\n"
        "pan and zoom with the mouse (a coarse frame while dragging, full size when still),\n"
        "a transfer-function editor over the field's histogram, backend and integrator\n"
        "choice, and a pixel inspector that lists the segments of a pixel's ray for every\n"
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
    if (auto v = args.get(option.name))
      readerArgs.insert(readerArgs.end(), {"--" + option.name, *v});
  if (args.has("no-cull")) readerArgs.push_back("--no-cull");

  const SceneSpec spec = sceneSpec(args);
  Scene scene = loadScene(args);
  const ThreadLimit limit(scene.threads);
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
