// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/text_reader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tet {

namespace {

// Whitespace (as std::isspace in the C locale) and commas separate tokens.
constexpr std::array<bool, 256> kSeparator = [] {
  std::array<bool, 256> t{};
  for (unsigned char c : {' ', '\t', '\n', '\v', '\f', '\r', ','}) t[c] = true;
  return t;
}();

constexpr size_t kWindow = size_t(4) << 20;

}  // namespace

TextReader::TextReader(std::string_view text, std::string source, bool hashComments)
    : m_text(text),
      m_size(text.size()),
      m_source(std::move(source)),
      m_hashComments(hashComments) {}

TextReader::TextReader(std::FILE* file, size_t size, std::string source, bool hashComments)
    : m_size(size), m_file(file), m_source(std::move(source)), m_hashComments(hashComments) {}

void TextReader::fillLine() {
  if (!m_file) return;
  while (true) {
    const size_t local = m_pos - m_base;
    if (m_text.find('\n', local) != std::string_view::npos) return;
    if (m_base + m_text.size() >= m_size) return;  // the last line, without a break
    // Drop what was read (the tokens of the previous line go with it), read on.
    m_buffer.erase(0, local);
    m_base = m_pos;
    const size_t kept = m_buffer.size();
    const size_t want = std::min(std::max(kWindow, 2 * kept), m_size - m_base) - kept;
    m_buffer.resize(kept + want);
    const size_t got = std::fread(m_buffer.data() + kept, 1, want, m_file);
    m_buffer.resize(kept + got);
    if (got == 0) throw std::runtime_error(m_source + ": read failed");
    m_text = m_buffer;
  }
}

bool TextReader::nextLine() {
  fillLine();
  while (m_pos < m_base + m_text.size()) {
    const size_t local = m_pos - m_base;
    size_t end = m_text.find('\n', local);
    if (end == std::string_view::npos) end = m_text.size();
    std::string_view line = m_text.substr(local, end - local);
    m_lineStart = m_pos;
    m_pos = m_base + (end < m_text.size() ? end + 1 : end);
    m_line = m_nextLine++;
    if (m_hashComments) {
      if (const size_t hash = line.find('#'); hash != std::string_view::npos)
        line = line.substr(0, hash);
    }
    m_lineText = line;
    m_tokens.clear();
    const char* p = line.data();
    const char* const stop = p + line.size();
    while (p < stop) {
      while (p < stop && kSeparator[static_cast<unsigned char>(*p)]) ++p;
      const char* start = p;
      while (p < stop && !kSeparator[static_cast<unsigned char>(*p)]) ++p;
      if (p > start) m_tokens.emplace_back(start, size_t(p - start));
    }
    if (!m_tokens.empty()) return true;
    fillLine();
  }
  m_tokens.clear();
  m_lineText = {};
  m_line = m_nextLine > 1 ? m_nextLine - 1 : 1;  // the last line of the text
  return false;
}

void TextReader::requireLine(const char* what, uint64_t index) {
  if (!nextLine())
    fail("unexpected end of file, expected " + std::string(what) + " " + std::to_string(index));
}

void TextReader::requireLine(const std::string& what) {
  if (!nextLine()) fail("unexpected end of file, expected " + what);
}

void TextReader::fail(const std::string& what) const {
  std::ostringstream msg;
  msg << m_source << ":" << m_line << ": " << what;
  throw std::runtime_error(msg.str());
}

void TextReader::requireTokens(size_t n, std::string_view what) const {
  if (m_tokens.size() < n) {
    std::ostringstream msg;
    msg << what << " needs " << n << " values, the line has " << m_tokens.size();
    fail(msg.str());
  }
}

double TextReader::number(size_t i, std::string_view what, bool finite) const {
  if (i >= m_tokens.size()) fail("missing " + std::string(what));
  const std::string_view t = m_tokens[i];
  const char* begin = t.data();
  const char* end = t.data() + t.size();
  if (begin != end && *begin == '+') ++begin;
  double v = 0.0;
  auto [p, ec] = std::from_chars(begin, end, v);
  if (ec == std::errc::result_out_of_range) v = std::numeric_limits<double>::infinity();
  if ((ec != std::errc() && ec != std::errc::result_out_of_range) || p != end)
    fail(std::string(what) + " '" + std::string(t) + "' is not a number");
  if (finite && !std::isfinite(v))
    fail(std::string(what) + " is " + std::string(t) + " (not finite)");
  return v;
}

int64_t TextReader::integer(size_t i, std::string_view what, int64_t lo, int64_t hi) const {
  if (i >= m_tokens.size()) fail("missing " + std::string(what));
  const std::string_view t = m_tokens[i];
  const char* begin = t.data();
  const char* end = t.data() + t.size();
  if (begin != end && *begin == '+') ++begin;
  int64_t v = 0;
  auto [p, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || p != end)
    fail(std::string(what) + " '" + std::string(t) + "' is not a whole number");
  if (v < lo || v > hi) {
    std::ostringstream msg;
    msg << what << " " << v << " is out of range (" << lo << ".." << hi << ")";
    fail(msg.str());
  }
  return v;
}

void checkCountFits(uint64_t count, uint64_t minBytes, uint64_t bytesLeft, const std::string& what,
                    const std::string& source) {
  // +1: the last record may end without a newline.
  if (minBytes > 0 && count > (bytesLeft + 1) / minBytes) {
    std::ostringstream msg;
    msg << source << ": header says " << count << " " << what << " (at least " << minBytes
        << " bytes each), but the file has only " << bytesLeft << " bytes left";
    throw std::runtime_error(msg.str());
  }
}

void TextReader::checkCountFits(uint64_t count, uint64_t minBytes, const std::string& what) const {
  tet::checkCountFits(count, minBytes, bytesLeft(), what, m_source + ":" + std::to_string(m_line));
}

std::string readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::ostringstream data;
  data << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": read failed");
  return std::move(data).str();
}

}  // namespace tet
