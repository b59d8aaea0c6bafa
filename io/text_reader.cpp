// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/text_reader.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tet {

TextReader::TextReader(std::string_view text, std::string source, bool hashComments)
    : m_text(text), m_source(std::move(source)), m_hashComments(hashComments) {}

bool TextReader::nextLine() {
  while (m_pos < m_text.size()) {
    size_t end = m_text.find('\n', m_pos);
    if (end == std::string_view::npos) end = m_text.size();
    std::string_view line = m_text.substr(m_pos, end - m_pos);
    m_lineStart = m_pos;
    m_pos = end < m_text.size() ? end + 1 : end;
    m_line = m_nextLine++;
    if (m_hashComments) {
      if (const size_t hash = line.find('#'); hash != std::string_view::npos)
        line = line.substr(0, hash);
    }
    m_lineText = line;
    m_tokens.clear();
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() &&
             (std::isspace(static_cast<unsigned char>(line[i])) || line[i] == ','))
        ++i;
      const size_t start = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i])) &&
             line[i] != ',')
        ++i;
      if (i > start) m_tokens.push_back(line.substr(start, i - start));
    }
    if (!m_tokens.empty()) return true;
  }
  m_tokens.clear();
  m_lineText = {};
  m_line = m_nextLine > 1 ? m_nextLine - 1 : 1;  // the last line of the text
  return false;
}

void TextReader::requireLine(const std::string& what) {
  if (!nextLine()) fail("unexpected end of file, expected " + what);
}

void TextReader::fail(const std::string& what) const {
  std::ostringstream msg;
  msg << m_source << ":" << m_line << ": " << what;
  throw std::runtime_error(msg.str());
}

void TextReader::requireTokens(size_t n, const std::string& what) const {
  if (m_tokens.size() < n) {
    std::ostringstream msg;
    msg << what << " needs " << n << " values, the line has " << m_tokens.size();
    fail(msg.str());
  }
}

double TextReader::number(size_t i, const std::string& what, bool finite) const {
  if (i >= m_tokens.size()) fail("missing " + what);
  const std::string_view t = m_tokens[i];
  const char* begin = t.data();
  const char* end = t.data() + t.size();
  if (begin != end && *begin == '+') ++begin;
  double v = 0.0;
  auto [p, ec] = std::from_chars(begin, end, v);
  if (ec == std::errc::result_out_of_range) v = std::numeric_limits<double>::infinity();
  if ((ec != std::errc() && ec != std::errc::result_out_of_range) || p != end)
    fail(what + " '" + std::string(t) + "' is not a number");
  if (finite && !std::isfinite(v)) fail(what + " is " + std::string(t) + " (not finite)");
  return v;
}

int64_t TextReader::integer(size_t i, const std::string& what, int64_t lo, int64_t hi) const {
  if (i >= m_tokens.size()) fail("missing " + what);
  const std::string_view t = m_tokens[i];
  const char* begin = t.data();
  const char* end = t.data() + t.size();
  if (begin != end && *begin == '+') ++begin;
  int64_t v = 0;
  auto [p, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || p != end) fail(what + " '" + std::string(t) + "' is not a whole number");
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
