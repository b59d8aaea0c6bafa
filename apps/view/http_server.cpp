// SPDX-License-Identifier: AGPL-3.0-or-later
// The one file that includes cpp-httplib. httplib parses requests and writes responses;
// connections are ours: one thread (the lobby) polls every connection until a whole request
// head has arrived, and only then does a worker take it. A connection that sends nothing,
// or one byte at a time, costs a file descriptor and never a worker, so that no number of
// idle sockets can keep the workers from the clients that have asked something.
#include "apps/view/http_server.h"

#include <fcntl.h>
#include <httplib.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace tet {
namespace {

using Clock = std::chrono::steady_clock;

/// Threads that answer requests (a render holds one for its duration).
constexpr size_t kWorkers = 16;
/// Connections the lobby holds at once; beyond, the one waiting longest is closed.
constexpr size_t kMaxWaiting = 256;
/// A connection must deliver a whole request head this long after it was accepted, or
/// after its last response.
constexpr auto kRequestTimeout = std::chrono::seconds(5);
/// A response that makes no progress for this long is abandoned (the client is not reading).
constexpr auto kWriteTimeout = std::chrono::seconds(10);
/// A request head larger than this goes to httplib as it is, which refuses it.
constexpr size_t kMaxHead = 16384;

int msUntil(Clock::time_point deadline) {
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return int(std::clamp<long long>(ms, 0, 60000));
}

/// One accepted connection: its socket, the bytes received and not yet parsed, and when it
/// is given up if no request head has arrived.
struct Connection {
  int fd = -1;
  std::string pending;
  Clock::time_point deadline;

  bool hasHead() const {
    return pending.find("\r\n\r\n") != std::string::npos || pending.size() >= kMaxHead;
  }
};

void closeConnection(const Connection& c) {
  ::shutdown(c.fd, SHUT_RDWR);
  ::close(c.fd);
}

/// Waits for `events` on `fd` until `deadline`; true when they came.
bool waitFor(int fd, short events, Clock::time_point deadline) {
  pollfd p{fd, events, 0};
  for (;;) {
    const int n = ::poll(&p, 1, msUntil(deadline));
    if (n > 0) return true;
    if (n == 0 || errno != EINTR) return false;
  }
}

/// httplib's view of a connection: reads come from what the lobby received (and the socket,
/// up to the request's deadline); writes give up after kWriteTimeout without progress.
class ConnectionStream : public httplib::Stream {
 public:
  explicit ConnectionStream(Connection& c) : m_c(c) {}

  bool is_readable() const override {
    return !m_c.pending.empty() || waitFor(m_c.fd, POLLIN, m_c.deadline);
  }
  bool is_writable() const override {
    return waitFor(m_c.fd, POLLOUT, Clock::now() + kWriteTimeout);
  }
  ssize_t read(char* ptr, size_t size) override {
    if (m_c.pending.empty()) {
      if (!waitFor(m_c.fd, POLLIN, m_c.deadline)) return -1;
      char buf[4096];
      const ssize_t n = ::recv(m_c.fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n <= 0) return n;
      m_c.pending.assign(buf, size_t(n));
    }
    const size_t n = std::min(size, m_c.pending.size());
    std::copy_n(m_c.pending.data(), n, ptr);
    m_c.pending.erase(0, n);
    return ssize_t(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    for (;;) {
      if (!is_writable()) return -1;
      const ssize_t n = ::send(m_c.fd, ptr, size, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n >= 0 || (errno != EAGAIN && errno != EINTR)) return n;
    }
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    address(::getpeername, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    address(::getsockname, ip, port);
  }
  socket_t socket() const override { return m_c.fd; }

 private:
  template <class Query>
  void address(Query query, std::string& ip, int& port) const {
    sockaddr_storage addr{};
    socklen_t length = sizeof addr;
    if (query(m_c.fd, reinterpret_cast<sockaddr*>(&addr), &length) != 0) return;
    char host[NI_MAXHOST] = "", service[NI_MAXSERV] = "";
    if (::getnameinfo(reinterpret_cast<sockaddr*>(&addr), length, host, sizeof host, service,
                      sizeof service, NI_NUMERICHOST | NI_NUMERICSERV) != 0)
      return;
    ip = host;
    port = std::atoi(service);
  }

  Connection& m_c;
};

/// httplib's accept loop hands each socket to its task queue; this one runs the task at
/// once, in the accept thread, and the task (process_and_close_socket) only registers the
/// socket with the lobby.
class Immediately : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> fn) override { fn(); }
  void shutdown() override {}
};

class LobbyServer : public httplib::Server {
 public:
  LobbyServer() {
    new_task_queue = [] { return new Immediately; };
    // Non-blocking: when the pipe is full, the lobby is awake already.
    if (::pipe2(m_wake, O_NONBLOCK | O_CLOEXEC) != 0)
      throw std::runtime_error("cannot create the HTTP server's pipe");
    m_threads.emplace_back([this] { lobby(); });
    for (size_t i = 0; i < kWorkers; ++i) m_threads.emplace_back([this] { work(); });
  }
  ~LobbyServer() override {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_stopping = true;
    }
    m_ready.notify_all();
    wake();
    for (auto& t : m_threads) t.join();
    for (const auto* list : {&m_incoming, &m_queue})
      for (const Connection& c : *list) closeConnection(c);
    ::close(m_wake[0]);
    ::close(m_wake[1]);
  }

  /// httplib listens with a backlog of 5: a burst of connections beyond it waits for the
  /// client's SYN to be sent again, a second later. listen() again sets the kernel's limit.
  void widenBacklog() { ::listen(svr_sock_, SOMAXCONN); }

 private:
  bool process_and_close_socket(socket_t sock) override {
    Connection c;
    c.fd = sock;
    c.deadline = Clock::now() + kRequestTimeout;
    toLobby(std::move(c));
    return true;
  }

  void toLobby(Connection c) {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_incoming.push_back(std::move(c));
    }
    wake();
  }
  void wake() {
    const char byte = 0;
    [[maybe_unused]] const ssize_t n = ::write(m_wake[1], &byte, 1);
  }

  /// Polls the waiting connections; a whole request head sends a connection to the
  /// workers, silence past its deadline or a hang-up closes it.
  void lobby() {
    std::deque<Connection> waiting;
    std::vector<pollfd> fds;
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_stopping) break;
        for (Connection& c : m_incoming) waiting.push_back(std::move(c));
        m_incoming.clear();
      }
      while (waiting.size() > kMaxWaiting) {
        closeConnection(waiting.front());
        waiting.pop_front();
      }
      fds.assign(1, pollfd{m_wake[0], POLLIN, 0});
      auto next = Clock::now() + std::chrono::seconds(60);
      for (const Connection& c : waiting) {
        fds.push_back({c.fd, short(c.hasHead() ? 0 : POLLIN), 0});
        next = std::min(next, c.hasHead() ? Clock::now() : c.deadline);
      }
      if (::poll(fds.data(), fds.size(), msUntil(next)) < 0 && errno != EINTR) break;
      if (fds[0].revents) {
        char drain[256];
        [[maybe_unused]] const ssize_t n = ::read(m_wake[0], drain, sizeof drain);
      }
      std::deque<Connection> still;
      for (size_t i = 0; i < waiting.size(); ++i) {
        Connection& c = waiting[i];
        if (!c.hasHead() && (fds[i + 1].revents & (POLLIN | POLLHUP | POLLERR)) && !receive(c))
          closeConnection(c);
        else if (c.hasHead())
          toWorkers(std::move(c));
        else if (Clock::now() >= c.deadline)
          closeConnection(c);
        else
          still.push_back(std::move(c));
      }
      waiting.swap(still);
    }
    for (const Connection& c : waiting) closeConnection(c);
  }

  /// Reads what has arrived; false when the peer has gone.
  static bool receive(Connection& c) {
    char buf[4096];
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) c.pending.append(buf, size_t(n));
    return n > 0 || (n < 0 && (errno == EAGAIN || errno == EINTR));
  }

  void toWorkers(Connection c) {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_queue.push_back(std::move(c));
    }
    m_ready.notify_one();
  }

  /// Answers one request at a time; a connection kept alive goes back to the lobby.
  void work() {
    for (;;) {
      Connection c;
      {
        std::unique_lock<std::mutex> lock(m_mutex);
        m_ready.wait(lock, [this] { return m_stopping || !m_queue.empty(); });
        if (m_stopping) return;
        c = std::move(m_queue.front());
        m_queue.pop_front();
      }
      ConnectionStream stream(c);
      bool closed = false;
      const bool ok = process_request(stream, false, closed, nullptr);
      c.deadline = Clock::now() + kRequestTimeout;
      if (ok && !closed)
        toLobby(std::move(c));
      else
        closeConnection(c);
    }
  }

  int m_wake[2] = {-1, -1};  ///< a byte written to [1] wakes the lobby's poll
  std::mutex m_mutex;
  std::condition_variable m_ready;
  bool m_stopping = false;
  std::deque<Connection> m_incoming;  ///< for the lobby: new, or back from a response
  std::deque<Connection> m_queue;     ///< for the workers: a request head has arrived
  std::vector<std::thread> m_threads;
};

}  // namespace

struct HttpServer::Impl {
  LobbyServer server;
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
  server.widenBacklog();
  return bound;
}

bool HttpServer::serve() { return m_impl->server.listen_after_bind(); }

void HttpServer::stop() {
  if (m_impl) m_impl->server.stop();
}

}  // namespace tet
