// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/progress.h"

#include <cstdio>

namespace tet {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : m_label(std::move(label)), m_enabled(enabled), m_start(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::finish() {
  std::lock_guard lock(m_mutex);
  if (m_shown) std::fprintf(stderr, "\r\033[K");
  m_shown = false;
  m_enabled = false;
}

void ProgressBar::update(size_t done, size_t total) {
  if (!m_enabled) return;
  std::unique_lock lock(m_mutex, std::try_to_lock);
  if (!lock.owns_lock()) return;  // another thread is drawing: skip, never wait
  const auto now = std::chrono::steady_clock::now();
  if (now - m_start < std::chrono::seconds(1)) return;
  if (m_shown && now - m_lastDraw < std::chrono::milliseconds(100) && done < total) return;
  m_shown = true;
  m_lastDraw = now;
  const double fraction = total ? double(done) / double(total) : 1.0;
  const int width = 30;
  const int filled = int(fraction * width);
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", m_label.c_str(), filled,
               "##############################", width - filled, "", int(fraction * 100.0));
  std::fflush(stderr);
}

}  // namespace tet
