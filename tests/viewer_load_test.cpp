// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender view` under load (issue 20), on 127.0.0.1 only: the real viewer started as the
// browser test starts it (--port 0, the URL read from its stdout), then, at once, 16
// clients of 100 mixed requests each (full and coarse frames, cancellations, pixel
// inspections, bad requests, wrong tokens), 64 connections that open and send nothing
// (reopened when the viewer drops them), one more silent connection watched alone, one
// client that sends its requests a byte at a time, and a watcher that asks /api/info every
// 200 ms and reads the server's /proc/PID/status. Then a burst of large frames from more
// clients than the viewer renders at once. Every request must be answered within
// kDeadline with 200, 400, 403, 409 or 503 (the last four with a one-line reason). And a
// frame too large for the viewer's memory (its address space lowered) is a 503 with bytes.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "address_limit.h"
#include "test_paths.h"

namespace tet {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

/// Every request is answered within this, under a full load on a shared 2-core machine and
/// in the sanitizer build.
constexpr auto kDeadline = std::chrono::seconds(15);
/// /api/info while the silent connections are open.
constexpr auto kInfoDeadline = std::chrono::seconds(1);
constexpr int kClients = 16;
constexpr int kRequestsPerClient = 100;
constexpr int kSilent = 64;
/// The server's threads: 16 workers, the lobby, the accept loop (main), the signal watcher,
/// oneTBB's for --threads 2, and a few that libraries start.
constexpr long kMaxThreads = 32;
constexpr int kFullSide = 64, kCoarseSide = 16, kLargeSide = 384;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

/// `tetrender view` on a free port, stopped with SIGTERM.
class Viewer {
 public:
  explicit Viewer(const std::vector<std::string>& args) {
    int out[2];
    if (::pipe(out) != 0) return;
    m_pid = ::fork();
    if (m_pid == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    m_url = firstLine(out[0], Clock::now() + std::chrono::seconds(120));
    ::close(out[0]);
    const size_t colon = m_url.rfind(':'), slash = m_url.find('/', colon),
                 token = m_url.find("token=");
    if (colon == std::string::npos || slash == std::string::npos || token == std::string::npos)
      return;
    m_port = std::atoi(m_url.substr(colon + 1, slash - colon - 1).c_str());
    m_token = m_url.substr(token + 6);
  }
  ~Viewer() {
    if (m_pid > 0 && !m_stopped) stop();
  }
  /// SIGTERM; the exit status (0: stopped cleanly).
  int stop() {
    m_stopped = true;
    ::kill(m_pid, SIGTERM);
    int status = 0;
    ::waitpid(m_pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  pid_t pid() const { return m_pid; }
  const std::string& url() const { return m_url; }
  int port() const { return m_port; }
  const std::string& token() const { return m_token; }
  /// A field of /proc/PID/status in its own unit (VmRSS: kB), or -1.
  long status(const std::string& key) const {
    std::ifstream in("/proc/" + std::to_string(m_pid) + "/status");
    for (std::string line; std::getline(in, line);)
      if (line.rfind(key + ":", 0) == 0) return std::atol(line.c_str() + key.size() + 1);
    return -1;
  }

 private:
  static std::string firstLine(int fd, Clock::time_point deadline) {
    std::string text;
    while (text.find('\n') == std::string::npos) {
      pollfd p{fd, POLLIN, 0};
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
      if (left.count() <= 0 || ::poll(&p, 1, int(left.count())) <= 0) return "";
      char buf[256];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n <= 0) return "";
      text.append(buf, size_t(n));
    }
    return text.substr(0, text.find('\n'));
  }

  pid_t m_pid = -1;
  bool m_stopped = false;
  std::string m_url, m_token;
  int m_port = 0;
};

int connectTo(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

struct Reply {
  int status = 0;  ///< 0: no answer by the deadline, or the connection was closed
  std::string head, body;
  double seconds = 0.0;
  std::string header(const std::string& name) const {
    const size_t at = head.find("\r\n" + name + ": ");
    if (at == std::string::npos) return "";
    const size_t start = at + name.size() + 4;
    return head.substr(start, head.find("\r\n", start) - start);
  }
};

/// Reads one response (head, then Content-Length bytes) from `fd` by `deadline`.
Reply readReply(int fd, Clock::time_point start, Clock::time_point deadline) {
  Reply r;
  std::string data;
  size_t bodyAt = std::string::npos, length = 0;
  while (bodyAt == std::string::npos || data.size() < bodyAt + length) {
    pollfd p{fd, POLLIN, 0};
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
    if (left.count() <= 0 || ::poll(&p, 1, int(left.count())) <= 0) return r;
    char buf[65536];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return r;
    data.append(buf, size_t(n));
    if (bodyAt == std::string::npos && (bodyAt = data.find("\r\n\r\n")) != std::string::npos) {
      r.head = data.substr(0, bodyAt + 2);
      bodyAt += 4;
      length = size_t(std::atol(r.header("Content-Length").c_str()));
    }
  }
  r.body = data.substr(bodyAt, length);
  r.status = std::atoi(r.head.c_str() + r.head.find(' ') + 1);
  r.seconds = seconds(Clock::now() - start);
  return r;
}

bool sendAll(int fd, const std::string& text) {
  for (size_t at = 0; at < text.size();) {
    const ssize_t n = ::send(fd, text.data() + at, text.size() - at, MSG_NOSIGNAL);
    if (n <= 0) return false;
    at += size_t(n);
  }
  return true;
}

std::string requestText(const std::string& target) {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
}

/// One client's connection, kept alive from request to request.
class Connection {
 public:
  explicit Connection(int port) : m_port(port) {}
  ~Connection() { drop(); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  void send(const std::string& target) {
    if (m_fd < 0) m_fd = connectTo(m_port);
    m_start = Clock::now();
    if (!sendAll(m_fd, requestText(target))) drop();
  }
  Reply receive() {
    Reply r = m_fd < 0 ? Reply{} : readReply(m_fd, m_start, m_start + kDeadline);
    if (r.status == 0 || r.header("Connection") == "close") drop();
    return r;
  }
  Reply get(const std::string& target) {
    send(target);
    return receive();
  }

 private:
  void drop() {
    if (m_fd >= 0) ::close(m_fd);
    m_fd = -1;
  }
  int m_port;
  int m_fd = -1;
  Clock::time_point m_start;
};

/// What every client saw, checked at the end.
struct Tally {
  std::mutex mutex;
  std::vector<std::string> failures;
  std::map<int, int> statuses;
  double slowest = 0.0;
  int maxRendersSeen = 0;

  /// Records one answer; false when it is a failure.
  bool note(const Reply& r, const std::string& what, std::initializer_list<int> allowed) {
    std::lock_guard<std::mutex> lock(mutex);
    const size_t before = failures.size();
    ++statuses[r.status];
    slowest = std::max(slowest, r.seconds);
    if (!r.header("X-Renders-In-Flight").empty())
      maxRendersSeen = std::max(maxRendersSeen, std::atoi(r.header("X-Renders-In-Flight").c_str()));
    const bool oneLine = !r.body.empty() && r.body.find('\n') == r.body.size() - 1;
    if (std::find(allowed.begin(), allowed.end(), r.status) == allowed.end())
      failures.push_back(what + ": status " + std::to_string(r.status) + " (" + r.body.substr(0, 80) +
                         ")");
    else if (r.status != 200 && !oneLine)
      failures.push_back(what + ": " + std::to_string(r.status) + " without a one-line reason");
    const bool ok = failures.size() == before;
    if (failures.size() > 20) failures.resize(20);
    return ok;
  }
};

const char* const kBadQueries[] = {"size=12x",       "fov=abc",        "eye=1,2",
                                   "size=5000x5000", "backend=gpu",    "nosuch=1",
                                   "opacity=0,0.5,1", "eye=1,2,3&eye=1,2,4"};

/// One client: kRequestsPerClient requests, cycling through every kind; it stops at its first
/// failure (a viewer that stalls fails the test in seconds, not after every deadline).
void runClient(const Viewer& viewer, int id, Tally& tally) {
  const std::string token = viewer.token(), client = "load" + std::to_string(id);
  const std::string frame = "/api/render?token=" + token + "&client=" + client;
  Connection main(viewer.port()), side(viewer.port());
  std::mt19937 random{uint32_t(id)};
  const auto eye = [&random] {
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    return "&eye=" + std::to_string(u(random)) + "," + std::to_string(u(random)) + ",4";
  };
  bool ok = true;
  for (int i = 0; i < kRequestsPerClient && ok; ++i) {
    const std::string full = "&size=" + std::to_string(kFullSide) + "x" + std::to_string(kFullSide),
                      coarse = "&size=" + std::to_string(kCoarseSide) + "x" +
                               std::to_string(kCoarseSide);
    switch (i % 8) {
      case 0:
        ok &= tally.note(main.get(frame + full + eye()), "full frame", {200, 503});
        break;
      case 1:
      case 2:
        ok &= tally.note(main.get(frame + coarse + eye()), "coarse frame", {200, 503});
        break;
      case 3: {
        // A large frame, then a newer one of the same client: the older is cancelled (409)
        // unless it ended first.
        side.send(frame + "&size=" + std::to_string(kLargeSide) + "x" + std::to_string(kLargeSide));
        std::this_thread::sleep_for(milliseconds(20));
        const Reply newer = main.get(frame + coarse + eye());
        ok &= tally.note(side.receive(), "cancelled frame", {200, 409, 503});
        ok &= tally.note(newer, "frame after a cancel", {200, 503});
        break;
      }
      case 4: {
        const std::string xy = "&x=" + std::to_string(random() % kFullSide) +
                               "&y=" + std::to_string(random() % kFullSide);
        ok &= tally.note(main.get("/api/pixel?token=" + token + "&client=" + client + full + xy),
                   "pixel", {200, 503});
        break;
      }
      case 5:
        ok &= tally.note(main.get(frame + "&" + kBadQueries[random() % std::size(kBadQueries)]),
                   "bad request", {400});
        break;
      case 6:
        ok &= tally.note(main.get("/api/info?token=" + token + "x"), "wrong token", {403});
        break;
      case 7:
        ok &= tally.note(main.get("/api/info?token=" + token), "info", {200});
        break;
    }
  }
}

/// Keeps kSilent connections open that never send a byte, reopening those the viewer drops;
/// `opened` counts the first kSilent that connected.
void holdSilent(int port, const std::atomic<bool>& done, std::atomic<int>& opened,
                std::atomic<int>& reopened) {
  std::vector<int> fds;
  for (int i = 0; i < kSilent; ++i) {
    fds.push_back(connectTo(port));
    if (fds.back() >= 0) ++opened;
  }
  while (!done) {
    std::vector<pollfd> polls;
    for (int fd : fds) polls.push_back({fd, POLLIN, 0});
    if (::poll(polls.data(), polls.size(), 100) <= 0) continue;
    for (size_t i = 0; i < fds.size(); ++i) {
      if (!polls[i].revents) continue;
      ::close(fds[i]);
      fds[i] = connectTo(port);
      ++reopened;
    }
  }
  for (int fd : fds) ::close(fd);
}

/// Sends requests a byte every 5 ms until `done`; each must be answered.
void sendByteByByte(const Viewer& viewer, const std::atomic<bool>& done, Tally& tally) {
  while (!done) {
    const int fd = connectTo(viewer.port());
    const std::string text = requestText("/api/info?token=" + viewer.token());
    const auto start = Clock::now();
    for (char c : text) {
      if (!sendAll(fd, std::string(1, c))) break;
      std::this_thread::sleep_for(milliseconds(5));
    }
    tally.note(readReply(fd, start, start + kDeadline), "request sent a byte at a time", {200});
    ::close(fd);
  }
}

TEST(ViewerLoad, ManyClientsSilentAndSlowConnectionsAreAllAnsweredInTime) {
  Viewer viewer({TET_BINARY, "view", std::string(TET_MESHES_DIR) + "/star.off", "--size",
                 "64x64", "--threads", "2", "--port", "0"});
  ASSERT_GT(viewer.port(), 0) << "no URL from tetrender view: '" << viewer.url() << "'";
  ASSERT_EQ(viewer.url().rfind("http://127.0.0.1:", 0), 0u) << viewer.url();
  Connection watch(viewer.port());
  const Reply info = watch.get("/api/info?token=" + viewer.token());
  ASSERT_EQ(info.status, 200) << info.body;
  const int maxRenders = nlohmann::json::parse(info.body).value("max_renders", 0);
  ASSERT_GT(maxRenders, 0);
  ASSERT_EQ(watch.get("/api/render?token=" + viewer.token() + "&size=64x64").status, 200);
  const long startRssKb = viewer.status("VmRSS");
  // Up to maxRenders large frames at once, their buffers and bodies, and 64 MB for the rest
  // (a sanitizer build's quarantine of freed blocks on top).
  const long rssBoundKb = startRssKb +
                          long(maxRenders) * kLargeSide * kLargeSide * 64 / 1024 +
                          TET_VIEWER_RSS_SLACK_MB * 1024L;

  // The lone silent connection: the viewer must close it (recv gives 0), not keep it.
  const int lone = connectTo(viewer.port());
  bool loneClosed = false;
  double loneSeconds = 0.0;
  std::thread loneWatch([&] {
    const auto start = Clock::now();
    pollfd p{lone, POLLIN, 0};
    loneClosed = ::poll(&p, 1, 15000) == 1 && ::recv(lone, nullptr, 0, 0) == 0;
    loneSeconds = seconds(Clock::now() - start);
  });
  // The 64 held open for the whole run.
  std::atomic<bool> done{false};
  std::atomic<int> opened{0}, reopened{0};
  Tally tally;
  std::thread silent(holdSilent, viewer.port(), std::cref(done), std::ref(opened),
                     std::ref(reopened));
  for (const auto start = Clock::now(); opened < kSilent && Clock::now() - start < kDeadline;)
    std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(opened, kSilent) << "silent connections that could connect";

  // /api/info every 200 ms, and the server's threads and memory.
  double slowestInfo = 0.0;
  long maxThreads = 0, maxRssKb = 0;
  std::thread watcher([&] {
    while (!done) {
      const Reply r = watch.get("/api/info?token=" + viewer.token());
      slowestInfo = std::max(slowestInfo, r.status == 200 ? r.seconds : 1e9);
      maxThreads = std::max(maxThreads, viewer.status("Threads"));
      maxRssKb = std::max(maxRssKb, viewer.status("VmRSS"));
      std::this_thread::sleep_for(milliseconds(200));
    }
  });
  std::thread slow(sendByteByByte, std::cref(viewer), std::cref(done), std::ref(tally));

  const auto loadStart = Clock::now();
  std::vector<std::thread> clients;
  for (int id = 0; id < kClients; ++id)
    clients.emplace_back(runClient, std::cref(viewer), id, std::ref(tally));
  for (auto& c : clients) c.join();
  const double loadSeconds = seconds(Clock::now() - loadStart);

  // A burst of large frames from twice as many clients as the viewer renders at once.
  std::vector<std::unique_ptr<Connection>> burst;
  for (int i = 0; i < 2 * maxRenders; ++i) {
    burst.push_back(std::make_unique<Connection>(viewer.port()));
    burst.back()->send("/api/render?token=" + viewer.token() + "&client=burst" +
                       std::to_string(i) + "&size=" + std::to_string(kLargeSide) + "x" +
                       std::to_string(kLargeSide));
  }
  for (auto& c : burst) tally.note(c->receive(), "burst frame", {200, 503});

  loneWatch.join();
  ::close(lone);
  done = true;
  silent.join();
  watcher.join();
  slow.join();

  std::printf("viewer under load: %d x %d requests in %.1f s; slowest answer %.2f s, slowest "
              "/api/info %.3f s; statuses:",
              kClients, kRequestsPerClient, loadSeconds, tally.slowest, slowestInfo);
  for (const auto& [status, count] : tally.statuses) std::printf(" %d x%d", status, count);
  std::printf("; threads <= %ld, RSS %ld -> max %ld kB (bound %ld); silent connections "
              "dropped and reopened %d times, the lone one after %.1f s\n",
              maxThreads, startRssKb, maxRssKb, rssBoundKb, reopened.load(), loneSeconds);
  for (const auto& f : tally.failures) ADD_FAILURE() << f;
  EXPECT_LE(tally.slowest, seconds(kDeadline));
  EXPECT_LE(slowestInfo, seconds(kInfoDeadline)) << "/api/info with 64 silent connections open";
  EXPECT_LE(maxThreads, kMaxThreads);
  EXPECT_LE(maxRssKb, rssBoundKb);
  EXPECT_LE(tally.maxRendersSeen, maxRenders);
  EXPECT_GT(tally.statuses[503], 0) << "the burst found no render limit";
  EXPECT_GT(tally.statuses[409], 0) << "no newer frame cancelled an older one";
  EXPECT_TRUE(loneClosed) << "a connection that sent nothing was still open after "
                          << loneSeconds << " s";
  EXPECT_EQ(viewer.stop(), 0);
}

// The running viewer's address space limited (prlimit(2), as `prlimit --pid P --as=N`) to
// what it has mapped + 256 MB: a 4096x4096 frame (64 bytes a pixel, 1 GB) is then refused
// with 503 and the bytes it needs, while a small frame is still drawn.
TEST(ViewerLoad, FrameTooLargeForMemoryIs503WithTheBytes) {
  TET_SKIP_UNDER_ASAN_ADDRESS_LIMIT();
  Viewer viewer({TET_BINARY, "view", std::string(TET_MESHES_DIR) + "/star.off", "--size",
                 "64x64", "--threads", "2", "--port", "0"});
  ASSERT_GT(viewer.port(), 0) << "no URL from tetrender view: '" << viewer.url() << "'";
  Connection c(viewer.port());
  const std::string frame = "/api/render?token=" + viewer.token() + "&client=big&size=";
  ASSERT_EQ(c.get(frame + "64x64").status, 200);
  const rlim_t mapped = rlim_t(viewer.status("VmSize")) * 1024;
  const rlimit limit{mapped + (rlim_t(256) << 20), mapped + (rlim_t(256) << 20)};
  ASSERT_EQ(::prlimit(viewer.pid(), RLIMIT_AS, &limit, nullptr), 0);
  const Reply big = c.get(frame + "4096x4096");
  EXPECT_EQ(big.status, 503) << big.body;
  EXPECT_EQ(big.body.rfind("frame 4096x4096 needs 1073741824 bytes (1.1 GB) but only ", 0), 0u)
      << big.body;
  EXPECT_EQ(c.get(frame + "64x64").status, 200);
  EXPECT_EQ(viewer.stop(), 0);
}

}  // namespace
}  // namespace tet
