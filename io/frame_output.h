// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <sys/types.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "render/image.h"

namespace tet {

// Where the frames of an animation go (`tetrender render --orbit N`, a `.pvd` time series):
// image files named by a printf-style pattern, or a movie encoded by the ffmpeg program.

/// True when `path` names a movie (.mp4, .webm) rather than an image.
bool isMoviePath(const std::string& path);

/// Checks an image file pattern: at most one frame number, written as printf writes an int
/// (`%d`, `%04d`, `%5d`; `%%` is a literal `%`), and with `frames` > 1 exactly one. Throws
/// std::runtime_error naming the pattern and what is wrong.
void checkFramePattern(const std::string& pattern, int frames);

/// The file of frame `frame` (from 0): the pattern with its number written in (a pattern
/// without one is the name itself). The pattern must have passed checkFramePattern().
std::string frameFileName(const std::string& pattern, int frame);

/// True when the ffmpeg program can be run (found on PATH).
bool ffmpegAvailable();

/// A movie written by piping raw frames (8-bit RGB, as a PNG would hold them) to ffmpeg:
/// H.264 in .mp4, VP9 in .webm, `fps` frames a second. ffmpeg writes a temporary file beside
/// `path` (io/atomic_file.h), renamed over `path` by finish() once ffmpeg has succeeded:
/// a failure never leaves a partial movie. The constructor throws std::runtime_error, one
/// line, when ffmpeg is not installed or cannot start.
class MovieWriter {
 public:
  MovieWriter(const std::string& path, int width, int height, int fps);
  MovieWriter(const MovieWriter&) = delete;
  MovieWriter& operator=(const MovieWriter&) = delete;
  /// Without finish(): stops ffmpeg and removes the temporary file.
  ~MovieWriter();

  /// Sends one frame: C + T·background, clamped to [0, 1], rounded to 8 bits. Throws
  /// std::runtime_error (ffmpeg's own last line of error when it has one) when ffmpeg has
  /// stopped.
  void addFrame(const Image& image, const glm::dvec3& background);
  /// Closes the pipe, waits for ffmpeg and renames the movie into place. Throws
  /// std::runtime_error with ffmpeg's last line of error when it failed.
  void finish();
  int frames() const { return m_frames; }

 private:
  std::string failure(const std::string& what) const;
  void stop();

  std::string m_path;
  std::filesystem::path m_tmp, m_log;
  int m_width, m_height;
  int m_frames = 0;
  pid_t m_pid = -1;
  int m_pipe = -1;
  std::vector<unsigned char> m_bytes;
};

}  // namespace tet
