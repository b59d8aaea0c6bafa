// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

// `tetrender view`'s server: the token, the routing of requests to their answers, one
// request in flight per client (a newer one cancels the older), the limit on renders in
// flight, and the looks kept between requests. What a request means and what an answer
// says are apps/view/requests.h; how a scene is prepared and rendered is tetrender/.

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "apps/view/http_server.h"
#include "apps/view/requests.h"
#include "tetrender/prepared_scene.h"
#include "tetrender/scene.h"
#include "tetrender/scene_file.h"

namespace tet {

/// The viewer of one mesh: answers every request of the page, from several threads at once.
class ViewServer {
 public:
  /// `spec` is the scene as given, `meshPath` and `readerArgs` how the mesh was named and
  /// read (for the reproducing command line). Builds the per-mesh part now, so that a mesh
  /// too large is refused at the start rather than mid-session.
  ViewServer(Scene scene, SceneSpec spec, std::vector<std::string> readerArgs,
             std::string meshPath);

  /// The random token every request must carry (`token=`).
  const std::string& token() const { return m_token; }

  /// The answer to one request: 403 without the token, then the page, its assets and the
  /// API (/api/info, /api/render, /api/pixel, /api/scene); 400 for a request refused,
  /// 409 for one superseded by a newer of the same client, 503 when busy.
  HttpResponse handle(const HttpRequest& request);

 private:
  /// One client's requests: a newer one raises the older one's flag and waits for it.
  struct ClientSlot {
    std::mutex inFlight;
    std::mutex flagMutex;
    std::shared_ptr<std::atomic<bool>> current;
  };
  /// A client's turn: its slot (locked) and this request's own cancel flag.
  struct Turn {
    std::shared_ptr<ClientSlot> slot;
    std::unique_lock<std::mutex> lock;
    std::shared_ptr<std::atomic<bool>> cancel;
  };
  Turn takeTurn(const std::string& client);
  PreparedScene prepareRequest(BackendKind kind, const CameraSpec& camera,
                               const TransferFunction& tf, const IntegratorSettings& integrator);
  HttpResponse frame(const ViewRequest& r);
  nlohmann::json inspect(const ViewRequest& r);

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

}  // namespace tet
