// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace tet {

/// One HTTP request as the viewer sees it: the path without the query, and the query
/// parameters in the order given (a name may repeat; the handler decides).
struct HttpRequest {
  std::string method;
  std::string path;
  std::vector<std::pair<std::string, std::string>> params;
};

/// The reply to one request.
struct HttpResponse {
  int status = 200;
  std::string contentType = "text/plain; charset=utf-8";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  ///< extra response headers
};

/// Called for every request, from the server's worker threads (several at once).
using HttpHandler = std::function<HttpResponse(const HttpRequest&)>;

/// A small HTTP/1.1 server: cpp-httplib (Debian libcpp-httplib-dev) lives in http_server.cpp
/// only. Every request, whatever its method, goes to the one handler; request bodies are
/// refused (413) before it is called.
class HttpServer {
 public:
  explicit HttpServer(HttpHandler handler);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds `address` at `port` (0: a free port chosen by the system) and returns the port.
  /// Throws std::runtime_error naming the address and port when it cannot bind.
  int bind(const std::string& address, int port);
  /// Serves until stop() is called (from any thread). Returns false if serving failed.
  bool serve();
  /// Stops serve(); safe to call from another thread, and more than once.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace tet
