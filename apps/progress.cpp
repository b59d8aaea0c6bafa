// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/progress.h"

#include <unistd.h>

#include <algorithm>

namespace tet {

ProgressBar::ProgressBar(std::string label, bool enabled, std::FILE* stream)
    : m_label(std::move(label)),
      m_enabled(enabled),
      m_stream(stream),
      m_terminal(::isatty(::fileno(stream)) == 1),
      m_start(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::finish() {
  std::lock_guard lock(m_mutex);
  if (m_shown && m_terminal) std::fprintf(m_stream, "\r\033[K");
  std::fflush(m_stream);
  m_shown = false;
  m_enabled = false;
}

void ProgressBar::update(size_t done, size_t total) {
  if (!m_enabled) return;
  std::unique_lock lock(m_mutex, std::try_to_lock);
  if (!lock.owns_lock()) return;  // another thread is drawing: skip, never wait
  const auto now = std::chrono::steady_clock::now();
  if (now - m_start < std::chrono::seconds(1)) return;
  const double fraction = total ? double(std::min(done, total)) / double(total) : 1.0;
  if (!m_terminal) {
    // A plain line per tenth crossed (the first one when the second has passed).
    const int tenth = total ? int(std::min(done, total) * 10 / total) : 10;
    if (tenth <= m_lastTenth) return;
    m_lastTenth = tenth;
    m_shown = true;
    std::fprintf(m_stream, "%s %d%%\n", m_label.c_str(), tenth * 10);
    std::fflush(m_stream);
    return;
  }
  if (m_shown && now - m_lastDraw < std::chrono::milliseconds(100) && done < total) return;
  m_shown = true;
  m_lastDraw = now;
  const int width = 30;
  const int filled = int(fraction * width);
  std::fprintf(m_stream, "\r%s [%.*s%*s] %3d%%", m_label.c_str(), filled,
               "##############################", width - filled, "", int(fraction * 100.0));
  std::fflush(m_stream);
}

}  // namespace tet
