// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace tet {

/// Progress of a long task on stderr, shown only once the task has run for over a second.
/// When stderr is a terminal: a bar redrawn in place at most ten times a second. When it is
/// not (a log file, a pipe): one plain line "LABEL 10%", "LABEL 20%", ... each time another
/// tenth of the work is done, so a log gets at most ten lines and no carriage returns.
/// update() is thread-safe.
class ProgressBar {
 public:
  /// `stream` is where it writes (stderr); whether it is a terminal is asked once here.
  explicit ProgressBar(std::string label, bool enabled = true, std::FILE* stream = stderr);
  ~ProgressBar();
  /// Clears the bar from the terminal (if it was shown); later updates draw nothing.
  void finish();
  void update(size_t done, size_t total);

 private:
  std::string m_label;
  bool m_enabled;
  std::FILE* m_stream;
  bool m_terminal;
  bool m_shown = false;
  int m_lastTenth = 0;  ///< not a terminal: the last tenth printed
  std::chrono::steady_clock::time_point m_start;
  std::chrono::steady_clock::time_point m_lastDraw;
  std::mutex m_mutex;
};

}  // namespace tet
