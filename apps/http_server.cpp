// SPDX-License-Identifier: AGPL-3.0-or-later
// The one file that includes cpp-httplib.
#include "apps/http_server.h"

#include <httplib.h>

#include <stdexcept>

namespace tet {

struct HttpServer::Impl {
  httplib::Server server;
  HttpHandler handler;
};

namespace {

void answer(const HttpHandler& handler, const httplib::Request& req, httplib::Response& res) {
  HttpRequest request;
  request.method = req.method;
  request.path = req.path;
  for (const auto& [name, value] : req.params) request.params.emplace_back(name, value);
  HttpResponse response;
  try {
    response = handler(request);
  } catch (const std::exception& e) {
    response = {500, "text/plain; charset=utf-8", std::string("internal error: ") + e.what(), {}};
  }
  res.status = response.status;
  for (const auto& [name, value] : response.headers) res.set_header(name, value);
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_content(std::move(response.body), response.contentType);
}

}  // namespace

HttpServer::HttpServer(HttpHandler handler) : m_impl(std::make_unique<Impl>()) {
  m_impl->handler = std::move(handler);
  auto& server = m_impl->server;
  server.set_payload_max_length(0);  // no request bodies: every input is a query parameter
  server.set_read_timeout(10, 0);
  server.set_write_timeout(30, 0);
  server.set_keep_alive_timeout(5);
  const HttpHandler* h = &m_impl->handler;
  server.Get(".*",
             [h](const httplib::Request& req, httplib::Response& res) { answer(*h, req, res); });
  // Every method reaches the handler, which answers the token first (403) and then refuses
  // what it does not serve (405).
  const auto any = [h](const httplib::Request& req, httplib::Response& res) {
    answer(*h, req, res);
  };
  server.Post(".*", any);
  server.Put(".*", any);
  server.Delete(".*", any);
  server.Patch(".*", any);
  server.Options(".*", any);
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::bind(const std::string& address, int port) {
  auto& server = m_impl->server;
  const int bound = port == 0                            ? server.bind_to_any_port(address)
                    : server.bind_to_port(address, port) ? port
                                                         : -1;
  if (bound <= 0)
    throw std::runtime_error("cannot listen on " + address + ":" + std::to_string(port) +
                             " (address not local, or port in use)");
  return bound;
}

bool HttpServer::serve() { return m_impl->server.listen_after_bind(); }

void HttpServer::stop() {
  if (m_impl) m_impl->server.stop();
}

}  // namespace tet
