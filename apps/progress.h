// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace tet {

/// A progress bar on stderr that appears only once a task has run for over a second and
/// redraws at most ten times a second. update() is thread-safe.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label, bool enabled = true);
  ~ProgressBar();
  /// Clears the bar from the terminal (if it was shown); later updates draw nothing.
  void finish();
  void update(size_t done, size_t total);

 private:
  std::string m_label;
  bool m_enabled;
  bool m_shown = false;
  std::chrono::steady_clock::time_point m_start;
  std::chrono::steady_clock::time_point m_lastDraw;
  std::mutex m_mutex;
};

}  // namespace tet
