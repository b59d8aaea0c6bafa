// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace tet {

/// Reads a line-oriented text format (TetGen, OFF, ASCII STL and PLY), held in memory or
/// streamed from a file through a window of a few MB: skips blank lines and `#` comments,
/// splits each line into tokens at whitespace and commas, and names `source:line` in every
/// error. Offsets are always offsets in the whole text.
class TextReader {
 public:
  /// `text` must outlive the reader; `source` names it in error messages.
  TextReader(std::string_view text, std::string source, bool hashComments = true);
  /// Reads the `size` bytes of `file` from its current position as they are needed (`file`
  /// must outlive the reader; its position is left as it is); only the current line is kept,
  /// so a large file is never held whole.
  TextReader(std::FILE* file, size_t size, std::string source, bool hashComments = true);

  /// Moves to the next line with at least one token; false at the end of the text.
  bool nextLine();
  /// Like nextLine(), but throws "unexpected end of file, expected `what`" at the end.
  void requireLine(const std::string& what);
  /// requireLine() for "`what` `index`", building the message only when it is needed.
  void requireLine(const char* what, uint64_t index);

  /// Parses the next records (lines with tokens), numbered k = from .. to − 1, as the calls
  /// requireLine(what, k) and parse(*this, k) for each k in turn would, but in parallel over blocks of
  /// lines: `parse(record, k)` gets a reader on record k (its line, tokens and errors as
  /// here) and must write only what belongs to record k. Throws what the one-by-one loop
  /// would throw first: the error of the earliest record that fails, or the end of the
  /// file before record k. Afterwards the reader is on the last record.
  using RecordParser = std::function<void(const TextReader& record, uint64_t k)>;
  /// A faster way to parse one record, tried first on each record line that starts with a
  /// digit: gets the text from the line's first byte to the end of its piece (the line ends
  /// at the first '\n', which always lies inside it: the last record of a piece is left to
  /// `parse`) and k, and returns the bytes it parsed (the line and
  /// its break), having written just what `parse` would write for record k; or 0 to leave
  /// the line to `parse` (anything unusual: a comment, a value malformed, out of range or
  /// not in the common form), which then parses it or reports the error it always did.
  using FastRecordParser = std::function<size_t(std::string_view rest, uint64_t k)>;
  void parseRecords(uint64_t from, uint64_t to, const char* what, const RecordParser& parse,
                    const FastRecordParser& fast = {});

  /// How parseRecords() cuts and parses the text; tests and benchmarks change it to put
  /// piece and block boundaries everywhere, or to compare with the generic path alone.
  struct RecordTuning {
    size_t blockBytes = size_t(16) << 20;  ///< read (when streamed) and cut per block
    size_t pieceBytes = size_t(256) << 10;  ///< a block's pieces, parsed in parallel
    bool fastRecords = true;               ///< try the FastRecordParser first
  };
  void setRecordTuning(const RecordTuning& tuning) { m_tuning = tuning; }

  /// 1-based number of the current line (at the end: the last line).
  size_t lineNumber() const { return m_line; }
  /// The current line's tokens, views into the text.
  const std::vector<std::string_view>& tokens() const { return m_tokens; }
  size_t tokenCount() const { return m_tokens.size(); }
  /// The whole current line, comment stripped.
  std::string_view line() const { return m_lineText; }
  /// Bytes not yet read (after the current line).
  size_t bytesLeft() const { return m_size - m_pos; }
  /// Offset of the first byte of the current line.
  size_t lineStart() const { return m_lineStart; }
  /// Offset of the first byte after the current line.
  size_t offset() const { return m_pos; }
  /// The name used in error messages.
  const std::string& source() const { return m_source; }

  /// Token `i` as a number; throws naming `what` and the text when it is missing or
  /// malformed. `finite` rejects NaN and Inf.
  double number(size_t i, std::string_view what, bool finite = true) const;
  /// Token `i` as an integer in [lo, hi].
  int64_t integer(size_t i, std::string_view what, int64_t lo, int64_t hi) const;
  /// Throws unless the line has at least `n` tokens.
  void requireTokens(size_t n, std::string_view what) const;

  /// checkCountFits() against the bytes after the current line, naming this line.
  void checkCountFits(uint64_t count, uint64_t minBytes, const std::string& what) const;

  /// Throws std::runtime_error "source:line: what".
  [[noreturn]] void fail(const std::string& what) const;

 private:
  /// Makes the window hold a whole line from m_pos (or the rest of the file).
  void fillLine();
  /// Makes the window hold `bytes` from m_pos (or the rest of the file).
  void fillBytes(size_t bytes);

  std::string_view m_text;  // the window: bytes [m_base, m_base + m_text.size())
  size_t m_base = 0;
  size_t m_size = 0;  // of the whole text
  std::FILE* m_file = nullptr;  // read with pread() from m_fileStart, its position then
  size_t m_fileStart = 0;
  std::unique_ptr<char[]> m_buffer;  // the window's bytes (not zero-filled)
  size_t m_bufferSize = 0;
  std::string m_source;
  bool m_hashComments;
  size_t m_pos = 0;
  size_t m_lineStart = 0;
  size_t m_line = 0;
  size_t m_nextLine = 1;
  std::string_view m_lineText;
  std::vector<std::string_view> m_tokens;
  RecordTuning m_tuning;
};

/// True for the bytes that separate the tokens of a line (whitespace other than the line
/// break, and commas), as TextReader splits them.
constexpr bool isTokenSeparator(char c) {
  return c == ' ' || c == '\t' || c == ',' || c == '\r' || c == '\v' || c == '\f';
}

/// Throws "source: header says COUNT WHAT, but the file has only BYTES bytes left" when
/// `count` records of at least `minBytes` bytes each cannot fit in `bytesLeft`: checked
/// before anything is allocated, so a lying header costs nothing.
void checkCountFits(uint64_t count, uint64_t minBytes, uint64_t bytesLeft, const std::string& what,
                    const std::string& source);

/// The whole file as bytes; throws std::runtime_error "path: cannot read".
std::string readFileBytes(const std::string& path);

}  // namespace tet
