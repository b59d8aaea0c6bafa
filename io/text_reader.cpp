// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/text_reader.h"

#include <unistd.h>

#include <oneapi/tbb/parallel_for.h>

#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#define TET_SSE2_LINES 1
#endif

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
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

// What each byte is to nextLine(): part of a token, a separator, the line break, or (with
// `#` comments) the start of a comment.
constexpr uint8_t kTokenByte = 0, kSeparatorByte = 1, kBreakByte = 2, kHashByte = 3;
constexpr std::array<uint8_t, 256> byteKinds(bool hash) {
  std::array<uint8_t, 256> t{};
  for (unsigned char c : {' ', '\t', '\v', '\f', '\r', ','}) t[c] = kSeparatorByte;
  t['\n'] = kBreakByte;
  if (hash) t['#'] = kHashByte;
  return t;
}
constexpr std::array<uint8_t, 256> kByteKind = byteKinds(false), kByteKindHash = byteKinds(true);

constexpr size_t kWindow = size_t(4) << 20;

}  // namespace

TextReader::TextReader(std::string_view text, std::string source, bool hashComments)
    : m_text(text),
      m_size(text.size()),
      m_source(std::move(source)),
      m_hashComments(hashComments) {}

TextReader::TextReader(std::FILE* file, size_t size, std::string source, bool hashComments)
    : m_size(size),
      m_file(file),
      m_fileStart(size_t(std::max<off_t>(0, ::ftello(file)))),
      m_source(std::move(source)),
      m_hashComments(hashComments) {}

void TextReader::fillLine() {
  if (!m_file) return;
  while (true) {
    const size_t local = m_pos - m_base;
    if (m_text.find('\n', local) != std::string_view::npos) return;
    if (m_base + m_text.size() >= m_size) return;  // the last line, without a break
    fillBytes(std::max(kWindow, 2 * (m_text.size() - local)));
  }
}

void TextReader::fillBytes(size_t bytes) {
  if (!m_file) return;
  const size_t local = m_pos - m_base;
  bytes = std::min(bytes, m_size - m_pos);
  if (m_text.size() - local >= bytes) return;
  // Buffer bytes [from, to) from the file (the buffer starts at m_base): large reads in
  // parallel parts (pread, never moving the stream's position), as the copy out of the page
  // cache is a good part of a load and would otherwise leave the other threads waiting.
  const auto readPart = [&](size_t from, size_t to) {
    for (size_t have = from; have < to;) {
      const ssize_t got = ::pread(::fileno(m_file), m_buffer.get() + have, to - have,
                                  off_t(m_fileStart + m_base + have));
      if (got <= 0) throw std::runtime_error(m_source + ": read failed");
      have += size_t(got);
    }
  };
  const auto readInto = [&](size_t from, size_t to) {
    constexpr size_t kPart = size_t(1) << 20;
    if (to - from < 2 * kPart) return readPart(from, to);
    tbb::parallel_for(size_t(0), (to - from + kPart - 1) / kPart, [&](size_t i) {
      readPart(from + i * kPart, std::min(to, from + (i + 1) * kPart));
    });
  };
  if (local + bytes <= m_bufferSize) {  // room after what is there: read on in place
    readInto(m_text.size(), local + bytes);
    m_text = std::string_view(m_buffer.get(), local + bytes);
    return;
  }
  // Drop what was read (the tokens of the previous line go with it), read on. The buffer
  // is not zero-filled and only grows, at once to the size parseRecords() asks for (or
  // the rest of the file), so that its larger requests are read in place.
  const size_t kept = m_text.size() - local;
  if (m_bufferSize < bytes) {
    const size_t size =
        std::max(bytes, std::min(m_size - m_pos, m_tuning.blockBytes + kWindow));
    std::unique_ptr<char[]> grown(new char[size]);
    if (kept > 0) std::memcpy(grown.get(), m_text.data() + local, kept);
    m_buffer = std::move(grown);
    m_bufferSize = size;
  } else if (kept > 0) {
    std::memmove(m_buffer.get(), m_text.data() + local, kept);
  }
  m_base = m_pos;
  readInto(kept, bytes);
  m_text = std::string_view(m_buffer.get(), bytes);
}

namespace {

// A piece's lines, and its records when every line starts with a digit (the common case:
// no comment, blank line or indented record), in one pass 16 bytes at a time; `false`
// leaves the records to a scan line by line.
bool countPlainLines(std::string_view text, uint64_t& lines, uint64_t& records) {
  const auto* t = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  if (n == 0 || uint8_t(t[0] - '0') > 9) return false;
  // Over the bytes but the last: a break, and a break followed by a byte not a digit.
  uint64_t breaks = 0;
  bool odd = false;
  size_t i = 0;
#ifdef TET_SSE2_LINES
  const __m128i newline = _mm_set1_epi8('\n'), zero = _mm_set1_epi8('0'),
                ten = _mm_set1_epi8(10);
  while (i + 16 < n) {
    // Up to 255 rounds of byte counters, then their sum.
    __m128i count = _mm_setzero_si128(), bad = _mm_setzero_si128();
    for (int round = 0; round < 255 && i + 16 < n; ++round, i += 16) {
      const __m128i here = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t + i));
      const __m128i next = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t + i + 1));
      const __m128i isBreak = _mm_cmpeq_epi8(here, newline);
      const __m128i digit = _mm_sub_epi8(next, zero);  // 0..9 for a digit
      const __m128i notDigit = _mm_cmpeq_epi8(_mm_max_epu8(digit, ten), digit);
      count = _mm_sub_epi8(count, isBreak);  // isBreak is −1 per break
      bad = _mm_or_si128(bad, _mm_and_si128(isBreak, notDigit));
    }
    const __m128i sums = _mm_sad_epu8(count, _mm_setzero_si128());
    breaks += uint64_t(_mm_cvtsi128_si64(sums)) +
              uint64_t(_mm_cvtsi128_si64(_mm_unpackhi_epi64(sums, sums)));
    odd = odd || _mm_movemask_epi8(bad) != 0;
  }
#endif
  for (; i + 1 < n; ++i) {
    if (t[i] != '\n') continue;
    ++breaks;
    odd = odd || uint8_t(t[i + 1] - '0') > 9;
  }
  if (odd) return false;
  // The first line, and one more after each break but a last byte's (which ends the last
  // line); each starts with a digit, so each is a record.
  lines = records = breaks + 1;
  return true;
}

}  // namespace

void TextReader::parseRecords(uint64_t from, uint64_t to, const char* what,
                              const RecordParser& parse, const FastRecordParser& fast) {
  // Blocks of ~16 MB are cut at line breaks into pieces of ~256 KB. A first parallel pass
  // counts each piece's lines and records (so each knows its first line number and record
  // index), a second parses them; a piece stops at its first error, and the earliest
  // failing record's error is the one thrown.
  const size_t kBlock = std::max<size_t>(m_tuning.blockBytes, 1);
  const size_t kPiece = std::max<size_t>(m_tuning.pieceBytes, 1);
  const bool useFast = m_tuning.fastRecords && fast;
  uint64_t done = from;
  while (done < to) {
    fillBytes(kBlock);
    std::string_view block = m_text.substr(m_pos - m_base);
    if (m_pos + block.size() < m_size) {
      const size_t cut = block.rfind('\n');
      block = cut == std::string_view::npos ? std::string_view() : block.substr(0, cut + 1);
    }
    if (block.size() < 2 * kPiece) {  // the end of the text, or one huge line: one by one
      requireLine(what, done);
      parse(*this, done++);
      continue;
    }
    struct Piece {
      std::string_view text;
      size_t offset = 0;        // in the whole text
      uint64_t lines = 0, records = 0;
      uint64_t firstLine = 0, firstRecord = 0, take = 0;
      uint64_t failedAt = UINT64_MAX;  // record index of the first error
      std::exception_ptr error;
      size_t endOffset = 0, lastLine = 0, lastLineStart = 0;
      std::string_view lastText;
      std::vector<std::string_view> lastTokens;
    };
    std::vector<Piece> pieces;
    for (size_t at = 0; at < block.size();) {
      size_t end = std::min(block.size(), at + kPiece);
      if (end < block.size()) {
        const size_t nl = block.find('\n', end - 1);
        end = nl == std::string_view::npos ? block.size() : nl + 1;
      }
      Piece piece;
      piece.text = block.substr(at, end - at);
      piece.offset = m_pos + at;
      pieces.push_back(std::move(piece));
      at = end;
    }
    tbb::parallel_for(size_t(0), pieces.size(), [&](size_t i) {
      Piece& piece = pieces[i];
      if (countPlainLines(piece.text, piece.lines, piece.records)) return;
      piece.lines = piece.records = 0;
      for (size_t at = 0; at < piece.text.size();) {
        size_t end = piece.text.find('\n', at);
        if (end == std::string_view::npos) end = piece.text.size();
        std::string_view line = piece.text.substr(at, end - at);
        // Most records start with a digit: only other lines need a scan for a token.
        if (!line.empty() && line[0] >= '0' && line[0] <= '9') {
          ++piece.records;
        } else {
          if (m_hashComments) line = line.substr(0, line.find('#'));
          piece.records += std::any_of(line.begin(), line.end(), [](char c) {
            return !kSeparator[static_cast<unsigned char>(c)];
          });
        }
        ++piece.lines;
        at = end + 1;
      }
    });
    uint64_t line = m_nextLine, record = done;
    for (Piece& piece : pieces) {
      piece.firstLine = line;
      piece.firstRecord = record;
      piece.take = std::min<uint64_t>(piece.records, to - record);
      line += piece.lines;
      record += piece.take;
    }
    tbb::parallel_for(size_t(0), pieces.size(), [&](size_t i) {
      Piece& piece = pieces[i];
      if (piece.take == 0) return;
      TextReader reader(piece.text, m_source, m_hashComments);
      reader.m_base = piece.offset;
      reader.m_pos = piece.offset;
      reader.m_size = piece.offset + piece.text.size();
      reader.m_nextLine = piece.firstLine;
      uint64_t k = piece.firstRecord;
      try {
        for (uint64_t j = 0; j < piece.take; ++j, ++k) {
          // The fast path on every record line but the piece's last, which the reader
          // parses so that its line and tokens are there for the caller afterwards.
          if (useFast && j + 1 < piece.take) {
            const size_t local = reader.m_pos - piece.offset;
            const std::string_view rest = piece.text.substr(local);
            if (!rest.empty() && rest[0] >= '0' && rest[0] <= '9') {
              if (const size_t used = fast(rest, k)) {
                reader.m_pos += used;
                ++reader.m_nextLine;
                continue;
              }
            }
          }
          reader.nextLine();
          parse(reader, k);
        }
      } catch (...) {
        piece.failedAt = k;
        piece.error = std::current_exception();
      }
      piece.endOffset = reader.m_pos;
      piece.lastLine = reader.m_line;
      piece.lastLineStart = reader.m_lineStart;
      piece.lastText = reader.m_lineText;
      piece.lastTokens = std::move(reader.m_tokens);
    });
    const Piece* last = nullptr;
    for (const Piece& piece : pieces) {
      if (piece.error) std::rethrow_exception(piece.error);  // pieces are in record order
      if (piece.take > 0) last = &piece;
    }
    if (!last) {  // only blank lines and comments
      m_pos += block.size();
      m_nextLine = line;
      continue;
    }
    // On the last record taken (views into the window, which stays until the next read).
    m_pos = last->endOffset;
    m_line = last->lastLine;
    m_nextLine = last->lastLine + 1;
    m_lineStart = last->lastLineStart;
    m_lineText = last->lastText;
    m_tokens = last->lastTokens;
    done = record;
  }
}

bool TextReader::nextLine() {
  fillLine();
  // One pass per line: the tokens, the comment and the line break found together.
  const auto& kind = m_hashComments ? kByteKindHash : kByteKind;
  while (m_pos < m_base + m_text.size()) {
    const size_t local = m_pos - m_base;
    const char* const begin = m_text.data() + local;
    const char* const stop = m_text.data() + m_text.size();
    const char* p = begin;
    const char* lineEnd = nullptr;  // where the line's text ends (a comment, the break)
    m_lineStart = m_pos;
    m_line = m_nextLine++;
    m_tokens.clear();
    while (true) {
      while (p < stop && kind[static_cast<unsigned char>(*p)] == kSeparatorByte) ++p;
      if (p == stop) break;
      const uint8_t k = kind[static_cast<unsigned char>(*p)];
      if (k == kBreakByte) break;
      if (k == kHashByte) {
        lineEnd = p;
        const void* nl = std::memchr(p, '\n', size_t(stop - p));
        p = nl ? static_cast<const char*>(nl) : stop;
        break;
      }
      const char* start = p;
      while (p < stop && kind[static_cast<unsigned char>(*p)] == kTokenByte) ++p;
      m_tokens.emplace_back(start, size_t(p - start));
    }
    if (!lineEnd) lineEnd = p;
    m_lineText = std::string_view(begin, size_t(lineEnd - begin));
    m_pos = m_base + size_t(p - m_text.data()) + (p < stop ? 1 : 0);  // past the break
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
