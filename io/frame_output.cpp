// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/frame_output.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "io/atomic_file.h"

extern char** environ;

namespace tet {
namespace {

// The position and length of the pattern's one frame number ("%04d"), npos when none.
struct Conversion {
  size_t at = std::string::npos, length = 0;
};

Conversion findConversion(const std::string& pattern) {
  Conversion found;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') continue;
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      ++i;
      continue;
    }
    size_t j = i + 1;
    while (j < pattern.size() && (pattern[j] == '0' || pattern[j] == '-')) ++j;  // flags
    const size_t widthStart = j;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) ++j;
    if (j - widthStart > 2 || j >= pattern.size() || pattern[j] != 'd')
      throw std::runtime_error(pattern + ": '" + pattern.substr(i, j + 1 - i) +
                               "' is not a frame number (%d, %04d; %% for a literal %)");
    if (found.at != std::string::npos)
      throw std::runtime_error(pattern + ": more than one frame number (%d)");
    found = {i, j + 1 - i};
    i = j;
  }
  return found;
}

std::string withoutEscapes(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    out += text[i];
    if (text[i] == '%' && i + 1 < text.size() && text[i + 1] == '%') ++i;
  }
  return out;
}

// The last line of `path` that is not blank (ffmpeg's error), empty when none.
std::string lastLine(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

}  // namespace

bool isMoviePath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".mp4" || ext == ".webm";
}

void checkFramePattern(const std::string& pattern, int frames) {
  const Conversion c = findConversion(pattern);
  if (frames > 1 && c.at == std::string::npos)
    throw std::runtime_error(pattern + ": " + std::to_string(frames) +
                             " frames need a frame number in the file name (f_%04d.png) or a "
                             "movie (.mp4, .webm)");
}

std::string frameFileName(const std::string& pattern, int frame) {
  const Conversion c = findConversion(pattern);
  if (c.at == std::string::npos) return withoutEscapes(pattern);
  char number[64];
  const std::string format = pattern.substr(c.at, c.length);
  std::snprintf(number, sizeof number, format.c_str(), frame);
  return withoutEscapes(pattern.substr(0, c.at)) + number +
         withoutEscapes(pattern.substr(c.at + c.length));
}

bool ffmpegAvailable() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
    if (::access(candidate.c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

MovieWriter::MovieWriter(const std::string& path, int width, int height, int fps)
    : m_path(path), m_width(width), m_height(height) {
  if (!ffmpegAvailable())
    throw std::runtime_error(path +
                             ": a movie needs the ffmpeg program, which is not installed "
                             "(Debian: apt install ffmpeg); write frames with "
                             "--out DIR/f_%04d.png instead");
  const std::filesystem::path target(path);
  const auto dir = target.parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw std::runtime_error(path + ": folder '" + dir.string() + "' does not exist");
  m_tmp = temporaryBeside(target);
  m_log = temporaryBeside(target.string() + ".log");
  const bool webm = target.extension() == ".webm" || target.extension() == ".WEBM";
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  // yuv420p (what players expect) needs even sizes: an odd edge gets one black pixel more.
  std::vector<std::string> words = {"ffmpeg",       "-nostdin",
                                    "-hide_banner", "-loglevel",
                                    "error",        "-y",
                                    "-f",           "rawvideo",
                                    "-pix_fmt",     "rgb24",
                                    "-s",           size,
                                    "-framerate",   std::to_string(fps),
                                    "-i",           "-",
                                    "-vf",          "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                    "-pix_fmt",     "yuv420p"};
  if (webm)
    words.insert(words.end(), {"-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "32"});
  else
    words.insert(words.end(), {"-c:v", "libx264", "-crf", "18", "-movflags", "+faststart"});
  words.push_back(m_tmp.string());

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(path + ": cannot start ffmpeg: " + std::strerror(errno));
  const int log = ::open(m_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(path + ": cannot write in its folder: " + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log, STDERR_FILENO);
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const int rc = posix_spawnp(&m_pid, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  ::close(log);
  if (rc != 0) {
    ::close(fds[1]);
    m_pid = -1;
    std::error_code ec;
    std::filesystem::remove(m_log, ec);
    throw std::runtime_error(path + ": cannot start ffmpeg: " + std::strerror(rc));
  }
  m_pipe = fds[1];
  // A write to a pipe whose reader has gone raises SIGPIPE; get EPIPE instead.
  ::signal(SIGPIPE, SIG_IGN);
}

MovieWriter::~MovieWriter() {
  stop();
  std::error_code ec;
  std::filesystem::remove(m_tmp, ec);
  std::filesystem::remove(m_log, ec);
}

void MovieWriter::stop() {
  if (m_pipe >= 0) ::close(m_pipe);
  m_pipe = -1;
  if (m_pid > 0) {
    int status = 0;
    while (::waitpid(m_pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  m_pid = -1;
}

std::string MovieWriter::failure(const std::string& what) const {
  const std::string said = lastLine(m_log);
  return m_path + ": ffmpeg " + what + (said.empty() ? "" : ": " + said);
}

void MovieWriter::addFrame(const Image& image, const glm::dvec3& background) {
  if (image.width != m_width || image.height != m_height)
    throw std::runtime_error(m_path + ": frame of " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + " in a movie of " +
                             std::to_string(m_width) + "x" + std::to_string(m_height));
  if (m_pipe < 0) throw std::runtime_error(m_path + ": the movie is closed");
  const std::vector<float> rgb = image.composited(background);
  m_bytes.resize(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i)
    m_bytes[i] = static_cast<unsigned char>(std::lround(std::clamp(rgb[i], 0.0f, 1.0f) * 255.0f));
  size_t done = 0;
  while (done < m_bytes.size()) {
    const ssize_t n = ::write(m_pipe, m_bytes.data() + done, m_bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      stop();
      throw std::runtime_error(failure("stopped"));
    }
    done += size_t(n);
  }
  ++m_frames;
}

void MovieWriter::finish() {
  if (m_pipe < 0 && m_pid < 0) throw std::runtime_error(m_path + ": the movie is closed");
  ::close(m_pipe);
  m_pipe = -1;
  int status = 0;
  while (::waitpid(m_pid, &status, 0) < 0 && errno == EINTR) {
  }
  m_pid = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status)
                                ? "failed (exit " + std::to_string(WEXITSTATUS(status)) + ")"
                                : "was killed";
    throw std::runtime_error(failure(how));
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(m_tmp, ec))
    throw std::runtime_error(failure("wrote no file"));
  commitTemporary(m_tmp, m_path);
  std::filesystem::remove(m_log, ec);
}

}  // namespace tet
