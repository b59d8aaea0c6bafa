// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/vtk_legacy.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "mesh/fresh_memory.h"

namespace tet {
namespace {

// POINTS are decoded straight into the points, three doubles each.
static_assert(sizeof(glm::dvec3) == 3 * sizeof(double));

// A legacy data type: its byte size in BINARY files and how to read one value.
enum class Kind { kSigned, kUnsigned, kFloat };
struct ValueType {
  size_t size;
  Kind kind;
};

std::optional<ValueType> parseValueType(std::string_view name) {
  std::string n(name);
  std::transform(n.begin(), n.end(), n.begin(), ::tolower);
  if (n == "unsigned_char" || n == "vtktypeuint8") return ValueType{1, Kind::kUnsigned};
  if (n == "char" || n == "signed_char" || n == "vtktypeint8") return ValueType{1, Kind::kSigned};
  if (n == "unsigned_short" || n == "vtktypeuint16") return ValueType{2, Kind::kUnsigned};
  if (n == "short" || n == "vtktypeint16") return ValueType{2, Kind::kSigned};
  if (n == "unsigned_int" || n == "vtktypeuint32") return ValueType{4, Kind::kUnsigned};
  if (n == "int" || n == "vtktypeint32") return ValueType{4, Kind::kSigned};
  // VTK reads `long` into vtkLongArray: 8 bytes on the LP64 systems that write them.
  if (n == "unsigned_long" || n == "vtktypeuint64") return ValueType{8, Kind::kUnsigned};
  if (n == "long" || n == "vtktypeint64" || n == "vtkidtype") return ValueType{8, Kind::kSigned};
  if (n == "float" || n == "vtktypefloat32") return ValueType{4, Kind::kFloat};
  if (n == "double" || n == "vtktypefloat64") return ValueType{8, Kind::kFloat};
  return std::nullopt;
}

bool isSpace(unsigned char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// The line breaks in [p, p + n), for the line numbers of errors. Byte counters over rounds of
// at most 255 blocks of 32 bytes (they cannot wrap), summed after each round: the compiler
// turns the block loop into compares and subtractions of whole vector registers, where
// std::count widens every byte to a 64-bit sum (that was 22% of the CPU time of loading
// wave_128, whose 484 MB of BINARY data the streamed window counts as it slides on).
size_t countLineBreaks(const unsigned char* p, size_t n) {
  constexpr size_t kBlock = 32;
  size_t total = 0, i = 0;
  while (n - i >= kBlock) {
    uint8_t counts[kBlock] = {};
    const size_t rounds = std::min<size_t>((n - i) / kBlock, 255);
    for (size_t r = 0; r < rounds; ++r, i += kBlock)
      for (size_t j = 0; j < kBlock; ++j) counts[j] += uint8_t(p[i + j] == '\n');
    for (size_t j = 0; j < kBlock; ++j) total += counts[j];
  }
  for (; i < n; ++i) total += p[i] == '\n';
  return total;
}

bool equalsNoCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return ::tolower(static_cast<unsigned char>(x)) ==
                  ::tolower(static_cast<unsigned char>(y));
         });
}

// Big-endian bytes to host order.
template <typename U>
U loadBigEndian(const unsigned char* p) {
  U v;
  std::memcpy(&v, p, sizeof(U));
  if constexpr (std::endian::native == std::endian::little) {
    if constexpr (sizeof(U) == 2) v = __builtin_bswap16(v);
    if constexpr (sizeof(U) == 4) v = __builtin_bswap32(v);
    if constexpr (sizeof(U) == 8) v = __builtin_bswap64(v);
  }
  return v;
}

template <typename T>
T decodeValue(const unsigned char* p);
template <>
inline double decodeValue<double>(const unsigned char* p) {
  return std::bit_cast<double>(loadBigEndian<uint64_t>(p));
}
template <>
inline float decodeValue<float>(const unsigned char* p) {
  return std::bit_cast<float>(loadBigEndian<uint32_t>(p));
}
template <>
inline uint8_t decodeValue<uint8_t>(const unsigned char* p) {
  return *p;
}
template <>
inline int8_t decodeValue<int8_t>(const unsigned char* p) {
  return int8_t(*p);
}
template <>
inline uint16_t decodeValue<uint16_t>(const unsigned char* p) {
  return loadBigEndian<uint16_t>(p);
}
template <>
inline int16_t decodeValue<int16_t>(const unsigned char* p) {
  return int16_t(loadBigEndian<uint16_t>(p));
}
template <>
inline uint32_t decodeValue<uint32_t>(const unsigned char* p) {
  return loadBigEndian<uint32_t>(p);
}
template <>
inline int32_t decodeValue<int32_t>(const unsigned char* p) {
  return int32_t(loadBigEndian<uint32_t>(p));
}
template <>
inline uint64_t decodeValue<uint64_t>(const unsigned char* p) {
  return loadBigEndian<uint64_t>(p);
}
template <>
inline int64_t decodeValue<int64_t>(const unsigned char* p) {
  return int64_t(loadBigEndian<uint64_t>(p));
}

// Calls f with a value of the C++ type that BINARY data of `type` holds.
template <typename F>
decltype(auto) withType(const ValueType& type, F&& f) {
  switch (type.kind) {
    case Kind::kFloat:
      return type.size == 4 ? f(float()) : f(double());
    case Kind::kUnsigned:
      switch (type.size) {
        case 1:
          return f(uint8_t());
        case 2:
          return f(uint16_t());
        case 4:
          return f(uint32_t());
        default:
          return f(uint64_t());
      }
    case Kind::kSigned:
      switch (type.size) {
        case 1:
          return f(int8_t());
        case 2:
          return f(int16_t());
        case 4:
          return f(int32_t());
        default:
          return f(int64_t());
      }
  }
  return f(int64_t());
}

// `count` big-endian values of `type` from `in` as doubles into `out`.
void decodeBigEndian(const unsigned char* in, uint64_t count, const ValueType& type, double* out) {
  withType(type, [&](auto zero) {
    using T = decltype(zero);
    for (uint64_t i = 0; i < count; ++i) out[i] = double(decodeValue<T>(in + i * sizeof(T)));
  });
}

// An integer array of the file (cell connectivity, offsets, types), stored compactly: as
// an arithmetic progression while it is one (offsets of equal cells, one cell type), then
// as 32-bit values while they fit (in the storage of a std::vector<Tet>, so that a list of
// tetra connectivity can become the mesh's tets without a copy), else as 64-bit values.
class IntArray {
 public:
  uint64_t size() const { return m_count; }
  int64_t operator[](uint64_t i) const {
    switch (m_form) {
      case Form::kProgression:
        return progression(i);
      case Form::kNarrow:
        return reinterpret_cast<const int32_t*>(m_narrow.data())[i];
      case Form::kWide:
        break;
    }
    return m_wide[i];
  }

  void push(int64_t v) {
    switch (m_form) {
      case Form::kProgression:
        if (m_count == 0) {
          m_first = v;
        } else if (m_count == 1) {
          m_step = uint64_t(v) - uint64_t(m_first);
        } else if (v != progression(m_count)) {
          leaveProgression();
          push(v);
          return;
        }
        ++m_count;
        return;
      case Form::kNarrow:
        if (v < INT32_MIN || v > INT32_MAX) {
          widen();
          push(v);
          return;
        }
        if (m_count % 4 == 0) m_narrow.emplace_back();
        m_narrow.back()[m_count % 4] = uint32_t(int32_t(v));
        ++m_count;
        return;
      case Form::kWide:
        m_wide.push_back(v);
        ++m_count;
        return;
    }
  }

  // Room for `total` values in the 32-bit storage (address space only until written).
  void reserve(uint64_t total) {
    if (m_form != Form::kWide) m_narrow.reserve((total + 3) / 4);
  }

  // `n` big-endian values of T from `p`: push() for each, with a fast loop for 32-bit
  // storage.
  template <typename T>
  void pushDecoded(const unsigned char* p, uint64_t n) {
    uint64_t k = 0;
    // One at a time until the values sit in 32-bit storage at a group boundary (forever,
    // when they are a progression or 64-bit).
    while (k < n && (m_form != Form::kNarrow || m_count % 4 != 0))
      push(int64_t(decodeValue<T>(p + sizeof(T) * k++)));
    if (k == n) return;
    // Then whole groups of four straight into the storage while the values fit. The first
    // time, the page faults of the room reserved for the rest are taken on all threads
    // (a list that stays a progression never touches its room).
    if (const uint64_t groups = (n - k) / 4; groups > 0) {
      const size_t at = m_narrow.size();
      if (!m_prefaulted) {
        faultInParallel(m_narrow.data() + at, (m_narrow.capacity() - at) * sizeof(Tet));
        m_prefaulted = true;
      }
      m_narrow.resize(at + groups);
      uint32_t* out = m_narrow[at].data();
      uint64_t good = 0;
      for (; good < 4 * groups; ++good) {
        const int64_t v = int64_t(decodeValue<T>(p + sizeof(T) * (k + good)));
        if (v < INT32_MIN || v > INT32_MAX) break;
        out[good] = uint32_t(int32_t(v));
      }
      m_narrow.resize(at + (good + 3) / 4);
      m_count += good;
      k += good;
    }
    for (; k < n; ++k) push(int64_t(decodeValue<T>(p + sizeof(T) * k)));
  }

  // An arithmetic progression first, first + step, …?
  bool isProgression(int64_t first, int64_t step) const {
    return m_form == Form::kProgression && (m_count == 0 || m_first == first) &&
           (m_count < 2 || m_step == uint64_t(step));
  }
  // Stored as 32-bit values?
  bool isNarrow() const { return m_form == Form::kNarrow; }
  // The 32-bit storage as unsigned values in groups of four (isNarrow()).
  std::vector<Tet>& narrowStorage() { return m_narrow; }

 private:
  enum class Form { kProgression, kNarrow, kWide };

  // first + step·i in wrapping arithmetic (no overflow on hostile values; the values
  // pushed are reproduced exactly, since each was compared with this).
  int64_t progression(uint64_t i) const { return int64_t(uint64_t(m_first) + m_step * i); }

  void leaveProgression() {
    const uint64_t n = m_count;
    m_form = Form::kNarrow;
    m_count = 0;
    for (uint64_t i = 0; i < n; ++i) push(progression(i));  // m_first, m_step stay as they are
  }
  void widen() {
    std::vector<int64_t> wide(m_count);
    for (uint64_t i = 0; i < m_count; ++i) wide[i] = (*this)[i];
    m_wide = std::move(wide);
    m_narrow = {};
    m_form = Form::kWide;
  }

  Form m_form = Form::kProgression;
  uint64_t m_count = 0;
  int64_t m_first = 0;
  uint64_t m_step = 0;
  std::vector<Tet> m_narrow;
  bool m_prefaulted = false;  // the room beyond m_narrow's size, by pushDecoded()
  std::vector<int64_t> m_wide;
};

// Reads tokens, lines and raw big-endian blocks from the file's bytes, and names the line
// and byte of whatever goes wrong. The bytes are either all in memory or streamed from a
// file through a window that slides forward (positions are always offsets in the file), so
// that a large file is never held whole.
class Cursor {
 public:
  // The bytes in memory.
  Cursor(const unsigned char* data, size_t size, const std::string& source)
      : m_win(data), m_len(size), m_size(size), m_source(source) {}
  // The bytes of `file` (`size` of them), read as they are needed.
  Cursor(std::FILE* file, size_t size, const std::string& source)
      : m_size(size), m_source(source), m_file(file) {}
  Cursor(Cursor&&) = default;

  bool binary = false;

  size_t remaining() const { return m_size - m_pos; }
  bool atEnd() {
    skipSpace();
    return m_pos >= m_size;
  }

  [[noreturn]] void fail(const std::string& what, size_t at) const {
    size_t line = 1;
    if (at < m_base) {
      line += at == m_markPos ? m_markLines : m_linesBefore;  // streamed past: data starts
    } else {
      const size_t end = std::min(at, m_base + m_len) - m_base;
      line += m_linesBefore + size_t(std::count(m_win, m_win + end, '\n'));
    }
    std::ostringstream msg;
    msg << m_source << ": line " << line << ", byte " << at << ": " << what;
    throw std::runtime_error(msg.str());
  }
  [[noreturn]] void fail(const std::string& what) const { fail(what, m_tokenStart); }

  void skipSpace() {
    while (has(m_pos) && isSpace(at(m_pos))) ++m_pos;
  }

  // The next whitespace-separated word; fails at the end of the file.
  std::string_view token(const char* expected) {
    skipSpace();
    m_tokenStart = m_pos;
    if (!has(m_pos)) fail(std::string("file ends where ") + expected + " should follow");
    const size_t start = m_pos;
    while (has(m_pos) && !isSpace(at(m_pos))) ++m_pos;
    return view(start, m_pos);
  }

  // The next word if there is one, without consuming it.
  std::string_view peek() {
    const size_t save = m_pos, saveStart = m_tokenStart, saveHold = m_hold;
    m_hold = std::min(m_hold, save);
    skipSpace();
    std::string_view word;
    if (has(m_pos)) word = token("a word");
    m_pos = save;
    m_tokenStart = saveStart;
    m_hold = saveHold;
    return word;
  }

  // The next word if it is on the current line, without consuming it.
  std::string_view peekOnLine() {
    size_t p = m_pos;
    while (has(p) && (at(p) == ' ' || at(p) == '\t' || at(p) == '\r')) ++p;
    const size_t start = p;
    while (has(p) && !isSpace(at(p))) ++p;
    return view(start, p);
  }

  // The rest of the current line (without its line break), consuming the break.
  std::string_view line() {
    m_tokenStart = m_pos;
    const size_t start = m_pos;
    while (has(m_pos) && at(m_pos) != '\n') ++m_pos;
    size_t end = m_pos;
    if (has(m_pos)) ++m_pos;
    if (end > start && at(end - 1) == '\r') --end;
    return view(start, end);
  }

  uint64_t count(const char* what) {
    const auto word = token(what);
    uint64_t value = 0;
    auto [p, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc() || p != word.data() + word.size())
      fail(std::string(what) + " '" + std::string(word) + "' is not a non-negative integer");
    return value;
  }

  double real(const char* what) {
    const auto word = token(what);
    double value = 0;
    auto [p, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc() || p != word.data() + word.size())
      fail(std::string(what) + " '" + std::string(word) + "' is not a number");
    return value;
  }

  // Before `count` values of `type` are read: moves to the data (BINARY data starts right
  // after the line break that ends its keyword line) and checks that the bytes left can
  // hold them, before anything is allocated, so a lying header cannot ask for gigabytes.
  void startData(uint64_t count, const ValueType& type, const char* what) {
    if (binary) {
      line();
      if (m_file) {  // remember this line for errors about the data once streamed past
        m_markPos = m_pos;
        m_markLines = m_linesBefore + countLineBreaks(m_win, m_pos - m_base);
      }
      if (count > remaining() / type.size) {
        std::ostringstream msg;
        msg << what << ": " << count << " values of " << type.size << " bytes need "
            << count * type.size << " bytes, but only " << remaining() << " remain";
        fail(msg.str(), m_pos);
      }
    } else if (count > remaining() / 2 + 1) {  // a digit and a separator per value
      std::ostringstream msg;
      msg << what << ": " << count << " values cannot fit in the " << remaining()
          << " bytes that remain";
      fail(msg.str(), m_pos);
    }
  }

  // `count` values as doubles into out[0..count) (after startData).
  void values(uint64_t count, const ValueType& type, double* out, const char* what) {
    if (binary) {
      for (uint64_t i = 0; i < count;) {
        const uint64_t n = std::min<uint64_t>(count - i, dataInWindow(type));
        decodeBigEndian(m_win + (m_pos - m_base), n, type, out + i);
        m_pos += n * type.size;
        i += n;
      }
      return;
    }
    for (uint64_t i = 0; i < count; ++i) {
      const auto word = token(what);
      double value = 0;
      auto [p, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
      if (ec != std::errc() || p != word.data() + word.size()) {
        std::ostringstream msg;
        msg << what << ": value " << i << " '" << word << "' is not a number";
        fail(msg.str());
      }
      out[i] = value;
    }
  }

  // `count` values appended to `out` as doubles (after startData).
  void values(uint64_t count, const ValueType& type, std::vector<double>& out, const char* what) {
    const size_t start = out.size();
    resizePrefaulted(out, start + count);
    values(count, type, out.data() + start, what);
  }

  // `count` integers (cell connectivity, offsets, types), after startData. BINARY arrays
  // stay in the file's bytes (IntArray::raw) and are decoded as the cells are built.
  void integers(uint64_t count, const ValueType& type, IntArray& out, const char* what) {
    if (binary) {
      if (count > 0 && type.kind == Kind::kFloat)
        fail(std::string(what) + " must be integers", m_pos);
      out.reserve(out.size() + count);
      for (uint64_t i = 0; i < count;) {
        const uint64_t n = std::min<uint64_t>(count - i, dataInWindow(type));
        const unsigned char* p = m_win + (m_pos - m_base);
        if (type.kind == Kind::kUnsigned && type.size == 8) {
          for (uint64_t k = 0; k < n; ++k)
            if (p[8 * k] & 0x80)
              fail(std::string(what) + ": value does not fit in 64 bits", m_pos + 8 * k);
        }
        withType(type, [&](auto zero) {
          using T = decltype(zero);
          if constexpr (!std::is_floating_point_v<T>) out.pushDecoded<T>(p, n);
        });
        m_pos += n * type.size;
        i += n;
      }
      return;
    }
    for (uint64_t i = 0; i < count; ++i) {
      const auto word = token(what);
      int64_t value = 0;
      auto [p, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
      if (ec != std::errc() || p != word.data() + word.size()) {
        std::ostringstream msg;
        msg << what << ": value " << i << " '" << word << "' is not an integer";
        fail(msg.str());
      }
      out.push(value);
    }
  }

  size_t position() const { return m_pos; }

 private:
  static constexpr size_t kWindow = size_t(4) << 20;

  unsigned char at(size_t p) const { return m_win[p - m_base]; }
  std::string_view view(size_t begin, size_t end) const {
    return {reinterpret_cast<const char*>(m_win) + (begin - m_base), end - begin};
  }
  // Whether byte p exists; moves the window forward to it when streaming.
  bool has(size_t p) { return p < m_base + m_len || (p < m_size && slideTo(p)); }

  // Values of `type` from m_pos that are whole in the window, sliding it when none is
  // (the caller checked that the file holds them all).
  uint64_t dataInWindow(const ValueType& type) {
    m_tokenStart = m_pos;  // nothing before the data is needed any more
    has(m_pos + type.size - 1);
    return (m_base + m_len - m_pos) / type.size;
  }

  // Keeps the bytes from the current token, line or peek on, reads on until p is inside.
  bool slideTo(size_t p) {
    if (!m_file) return false;
    const size_t keep = std::min({m_pos, m_tokenStart, m_hold});
    const size_t drop = keep - m_base;
    m_linesBefore += countLineBreaks(m_win, drop);
    // (Nothing to move before the first read: the buffer may still be empty, and memmove
    // with its null data() would be undefined even for zero bytes.)
    if (m_len > drop) std::memmove(m_buffer.data(), m_buffer.data() + drop, m_len - drop);
    m_len -= drop;
    m_base = keep;
    while (p >= m_base + m_len && m_base + m_len < m_size) {
      if (m_buffer.size() < kWindow || m_len == m_buffer.size())
        m_buffer.resize(std::max(kWindow, 2 * m_buffer.size()));  // a line longer than that
      const size_t want = std::min(m_buffer.size() - m_len, m_size - m_base - m_len);
      const size_t got = std::fread(m_buffer.data() + m_len, 1, want, m_file);
      if (got == 0) throw std::runtime_error(m_source + ": read failed");
      m_len += got;
    }
    m_win = m_buffer.data();
    return p < m_base + m_len;
  }

  const unsigned char* m_win = nullptr;  // the bytes [m_base, m_base + m_len)
  size_t m_base = 0, m_len = 0;
  size_t m_size;
  size_t m_pos = 0;
  size_t m_tokenStart = 0;
  size_t m_hold = SIZE_MAX;  // peek(): keep from here
  const std::string& m_source;
  std::FILE* m_file = nullptr;
  std::vector<unsigned char> m_buffer;
  size_t m_linesBefore = 0;     // line breaks before m_base
  size_t m_markPos = SIZE_MAX;  // where the BINARY data read last starts
  size_t m_markLines = 0;       // and the line breaks before it
};

ValueType valueType(Cursor& in) {
  const auto word = in.token("a data type");
  if (equalsNoCase(word, "bit")) in.fail("data type 'bit' is not supported");
  const auto type = parseValueType(word);
  if (!type) in.fail("unknown data type '" + std::string(word) + "'");
  return *type;
}

enum class Section { kNone, kPoint, kCell, kDrop };

struct Reader {
  explicit Reader(Cursor cursor) : in(std::move(cursor)) {}
  Cursor in;
  std::string dataset;
  std::optional<uint64_t> pointCount;  // from POINTS, or the grid's DIMENSIONS
  std::vector<glm::dvec3> points;
  std::optional<GridDims> dims;
  glm::dvec3 origin{0.0}, spacing{1.0};
  IntArray cellIds;  // classic layout: n, i0..in-1, ...
  IntArray offsets;  // version 5 layout
  IntArray connectivity;
  bool haveCells = false;
  bool modernCells = false;
  uint64_t cellCount = 0;
  IntArray cellTypes;
  bool haveCellTypes = false;
  Section section = Section::kNone;
  uint64_t sectionCount = 0;
  uint64_t lastComponents = 1;  // of the array read last, for METADATA COMPONENT_NAMES
  std::vector<PointField> fields;
  std::vector<PointField> cellFields;

  // One data array of `tuples` × `components`; kept when it belongs to POINT_DATA or
  // CELL_DATA.
  void dataArray(std::string name, uint64_t components, uint64_t tuples, const ValueType& type,
                 const char* what) {
    if (section == Section::kNone) in.fail(std::string(what) + " before POINT_DATA or CELL_DATA");
    if (components == 0 || components > 1024)
      in.fail(std::string(what) + " '" + name + "': " + std::to_string(components) + " components");
    if (tuples > UINT64_MAX / components) in.fail(std::string(what) + ": size overflows");
    const uint64_t count = tuples * components;
    lastComponents = components;
    in.startData(count, type, what);
    std::vector<double> values;
    in.values(count, type, values, what);
    if (section == Section::kPoint)
      fields.push_back({std::move(name), int(components), std::move(values)});
    else if (section == Section::kCell)
      cellFields.push_back({std::move(name), int(components), std::move(values)});
  }

  void sectionHeader(Section which) {
    const uint64_t n = in.count(which == Section::kPoint ? "POINT_DATA count" : "CELL_DATA count");
    if (which == Section::kPoint && pointCount && n != *pointCount) {
      std::ostringstream msg;
      msg << "POINT_DATA " << n << " disagrees with the " << *pointCount << " points";
      in.fail(msg.str());
    }
    if (which == Section::kCell && haveCells && n != cellCount) {
      std::ostringstream msg;
      msg << "CELL_DATA " << n << " disagrees with the " << cellCount << " cells";
      in.fail(msg.str());
    }
    section = which;
    sectionCount = n;
  }

  void keyword(std::string_view word) {
    if (equalsNoCase(word, "POINTS")) {
      const uint64_t n = in.count("point count");
      if (pointCount && dims && n != *pointCount) {
        std::ostringstream msg;
        msg << "POINTS " << n << " disagrees with DIMENSIONS (" << *pointCount << " points)";
        in.fail(msg.str());
      }
      if (n > UINT32_MAX) in.fail("POINTS " + std::to_string(n) + ": over 2^32 points");
      const ValueType type = valueType(in);
      in.startData(3 * n, type, "POINTS");
      const size_t start = in.position();
      const size_t first = points.size();
      resizePrefaulted(points, first + n);
      in.values(3 * n, type, reinterpret_cast<double*>(points.data() + first), "POINTS");
      for (uint64_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
          if (!std::isfinite(points[i][c])) {
            std::ostringstream msg;
            msg << "point " << i << " has a non-finite coordinate " << points[i][c];
            in.fail(msg.str(), start);
          }
        }
      }
      pointCount = n;
      lastComponents = 3;
    } else if (equalsNoCase(word, "CELLS")) {
      lastComponents = 1;
      const uint64_t n = in.count("cell count");
      const uint64_t size = in.count("cell list size");
      if (equalsNoCase(in.peek(), "OFFSETS")) {
        // Version 5: CELLS <offsets> <connectivity>, then two typed arrays.
        modernCells = true;
        in.token("OFFSETS");
        const ValueType offType = valueType(in);
        in.startData(n, offType, "OFFSETS");
        in.integers(n, offType, offsets, "OFFSETS");
        if (!equalsNoCase(in.token("CONNECTIVITY"), "CONNECTIVITY"))
          in.fail("expected CONNECTIVITY after OFFSETS");
        const ValueType conType = valueType(in);
        in.startData(size, conType, "CONNECTIVITY");
        in.integers(size, conType, connectivity, "CONNECTIVITY");
        cellCount = n == 0 ? 0 : n - 1;
      } else {
        in.startData(size, ValueType{4, Kind::kSigned}, "CELLS");
        in.integers(size, ValueType{4, Kind::kSigned}, cellIds, "CELLS");
        cellCount = n;
      }
      haveCells = true;
    } else if (equalsNoCase(word, "CELL_TYPES")) {
      const uint64_t n = in.count("cell type count");
      if (haveCells && n != cellCount) {
        std::ostringstream msg;
        msg << "CELL_TYPES " << n << " disagrees with the " << cellCount << " CELLS";
        in.fail(msg.str());
      }
      in.startData(n, ValueType{4, Kind::kSigned}, "CELL_TYPES");
      in.integers(n, ValueType{4, Kind::kSigned}, cellTypes, "CELL_TYPES");
      haveCellTypes = true;
    } else if (equalsNoCase(word, "DIMENSIONS")) {
      uint64_t n[3];
      for (auto& v : n) {
        v = in.count("grid dimension");
        if (v < 1 || v > (1u << 20))
          in.fail("grid dimension " + std::to_string(v) + " is out of 1..2^20");
      }
      dims = GridDims{uint32_t(n[0]), uint32_t(n[1]), uint32_t(n[2])};
      if (dims->pointCount() > UINT32_MAX) in.fail("DIMENSIONS: over 2^32 points");
      if (pointCount && *pointCount != dims->pointCount())
        in.fail("DIMENSIONS disagree with POINTS");
      if (section == Section::kPoint && sectionCount != dims->pointCount())
        in.fail("DIMENSIONS disagree with POINT_DATA " + std::to_string(sectionCount));
      pointCount = dims->pointCount();
    } else if (equalsNoCase(word, "ORIGIN")) {
      for (int c = 0; c < 3; ++c) origin[c] = in.real("origin");
    } else if (equalsNoCase(word, "SPACING") || equalsNoCase(word, "ASPECT_RATIO")) {
      for (int c = 0; c < 3; ++c) spacing[c] = in.real("spacing");
    } else if (equalsNoCase(word, "POINT_DATA")) {
      sectionHeader(Section::kPoint);
    } else if (equalsNoCase(word, "CELL_DATA")) {
      sectionHeader(Section::kCell);
    } else if (equalsNoCase(word, "SCALARS")) {
      std::string name(in.token("array name"));
      const ValueType type = valueType(in);
      uint64_t components = 1;
      // The component count is optional and on the same line.
      if (!in.peekOnLine().empty()) components = in.count("component count");
      if (equalsNoCase(in.peek(), "LOOKUP_TABLE")) {
        in.token("LOOKUP_TABLE");
        in.token("lookup table name");
      }
      dataArray(std::move(name), components, sectionCount, type, "SCALARS");
    } else if (equalsNoCase(word, "LOOKUP_TABLE")) {
      in.token("lookup table name");
      const uint64_t n = in.count("lookup table size");
      // Colours: floats in ASCII, bytes in BINARY.
      const ValueType type = in.binary ? ValueType{1, Kind::kUnsigned} : ValueType{4, Kind::kFloat};
      const Section keep = section;
      section = Section::kDrop;
      dataArray("lookup table", 4, n, type, "LOOKUP_TABLE");
      section = keep;
    } else if (equalsNoCase(word, "COLOR_SCALARS")) {
      std::string name(in.token("array name"));
      const uint64_t components = in.count("component count");
      const ValueType type = in.binary ? ValueType{1, Kind::kUnsigned} : ValueType{4, Kind::kFloat};
      dataArray(std::move(name), components, sectionCount, type, "COLOR_SCALARS");
    } else if (equalsNoCase(word, "VECTORS") || equalsNoCase(word, "NORMALS")) {
      std::string name(in.token("array name"));
      const ValueType type = valueType(in);
      dataArray(std::move(name), 3, sectionCount, type, "VECTORS");
    } else if (equalsNoCase(word, "TENSORS") || equalsNoCase(word, "TENSORS6")) {
      const uint64_t components = equalsNoCase(word, "TENSORS") ? 9 : 6;
      std::string name(in.token("array name"));
      const ValueType type = valueType(in);
      dataArray(std::move(name), components, sectionCount, type, "TENSORS");
    } else if (equalsNoCase(word, "TEXTURE_COORDINATES")) {
      std::string name(in.token("array name"));
      const uint64_t components = in.count("texture dimension");
      const ValueType type = valueType(in);
      dataArray(std::move(name), components, sectionCount, type, "TEXTURE_COORDINATES");
    } else if (equalsNoCase(word, "FIELD")) {
      in.token("field name");
      const uint64_t arrays = in.count("array count");
      for (uint64_t a = 0; a < arrays; ++a) {
        std::string name(in.token("array name"));
        const uint64_t components = in.count("component count");
        const uint64_t tuples = in.count("tuple count");
        const ValueType type = valueType(in);
        if ((section == Section::kPoint || section == Section::kCell) && tuples != sectionCount) {
          std::ostringstream msg;
          msg << "FIELD array '" << name << "' has " << tuples << " tuples, expected "
              << sectionCount;
          in.fail(msg.str());
        }
        dataArray(std::move(name), components, tuples, type, "FIELD array");
        // VTK 9 follows each FIELD array with its METADATA, inside the FIELD's list.
        if (equalsNoCase(in.peek(), "METADATA")) {
          in.token("METADATA");
          metadata();
        }
      }
    } else if (equalsNoCase(word, "METADATA")) {
      metadata();
    } else {
      in.fail("unknown keyword '" + std::string(word) + "'");
    }
  }

  // Version 5 metadata of the array just read (after its METADATA keyword):
  // COMPONENT_NAMES (one line per component, empty for an unnamed one) and INFORMATION n
  // (two lines per key).
  void metadata() {
    in.line();
    while (true) {
      const std::string_view next = in.peek();
      if (equalsNoCase(next, "COMPONENT_NAMES")) {
        in.token("COMPONENT_NAMES");
        in.line();
        for (uint64_t c = 0; c < lastComponents; ++c) in.line();
      } else if (equalsNoCase(next, "INFORMATION")) {
        in.token("INFORMATION");
        const uint64_t keys = in.count("information key count");
        if (keys > in.remaining() / 4)
          in.fail("INFORMATION " + std::to_string(keys) + " is more than the file holds");
        in.line();
        for (uint64_t k = 0; k < 2 * keys; ++k) in.line();
      } else {
        break;
      }
    }
  }
};

// The common case without a copy: every cell a tetra (type 10) of four in-range vertices,
// the connectivity stored as 32-bit values. The list becomes the tets in place (the
// classic layout `4 a b c d …` is compacted forwards). Anything else: nullopt, and the
// general loop below builds the tets or finds the first bad cell as it always did.
std::optional<std::vector<Tet>> onlyTetra(Reader& r, size_t pointCount) {
  const uint64_t m = r.cellCount;
  if (m == 0 || !r.cellTypes.isProgression(10, 0)) return std::nullopt;
  IntArray& list = r.modernCells ? r.connectivity : r.cellIds;
  if (!list.isNarrow()) return std::nullopt;
  if (r.modernCells
          ? !r.offsets.isProgression(0, 4) || r.offsets.size() != m + 1 || list.size() != 4 * m
          : list.size() != 5 * m)
    return std::nullopt;
  std::vector<Tet>& storage = list.narrowStorage();
  const uint32_t* ids = storage.data()->data();
  const uint64_t stride = r.modernCells ? 4 : 5, first = r.modernCells ? 0 : 1;
  for (uint64_t c = 0; c < m; ++c) {
    const uint32_t* cell = ids + stride * c;
    if (!r.modernCells && cell[0] != 4) return std::nullopt;
    for (uint64_t k = first; k < first + 4; ++k)
      if (cell[k] >= pointCount) return std::nullopt;  // negative ones too, as unsigned
  }
  if (!r.modernCells) {
    uint32_t* out = storage.data()->data();
    for (uint64_t c = 0; c < m; ++c)
      for (int k = 0; k < 4; ++k) out[4 * c + k] = out[5 * c + 1 + k];
  }
  storage.resize(m);
  return std::move(storage);
}

// The cells as tets; `tetCell`, when given, gets the cell of each tet (left empty when tet i
// is cell i).
std::vector<Tet> cellsToTets(Reader& r, const std::string& source,
                             std::vector<uint32_t>* tetCell) {
  if (!r.haveCells) r.in.fail("UNSTRUCTURED_GRID without CELLS", r.in.position());
  if (!r.haveCellTypes) r.in.fail("UNSTRUCTURED_GRID without CELL_TYPES", r.in.position());
  if (r.cellTypes.size() != r.cellCount) {
    std::ostringstream msg;
    msg << "CELL_TYPES has " << r.cellTypes.size() << " entries, CELLS " << r.cellCount;
    r.in.fail(msg.str(), r.in.position());
  }
  const size_t n = r.pointCount.value_or(0);
  if (auto tets = onlyTetra(r, n)) return std::move(*tets);
  std::vector<Tet> tets;
  tets.reserve(r.cellCount);
  int64_t small[8];
  std::vector<int64_t> large;  // a cell of more than 8 entries: always an error below
  // The `count` entries of `array` from `begin`, decoded.
  auto cellIds = [&](const IntArray& array, uint64_t begin, size_t count) {
    int64_t* ids = small;
    if (count > 8) {
      large.resize(count);
      ids = large.data();
    }
    for (size_t k = 0; k < count; ++k) ids[k] = array[begin + k];
    return std::span<const int64_t>(ids, count);
  };
  uint64_t at = 0;  // classic layout cursor
  for (uint64_t c = 0; c < r.cellCount; ++c) {
    std::span<const int64_t> ids;
    if (r.modernCells) {
      const int64_t begin = r.offsets[c], end = r.offsets[c + 1];
      if (begin < 0 || end < begin || uint64_t(end) > r.connectivity.size()) {
        std::ostringstream msg;
        msg << source << ": cell " << c << " has offsets " << begin << ".." << end
            << " outside the " << r.connectivity.size() << " connectivity entries";
        throw std::runtime_error(msg.str());
      }
      ids = cellIds(r.connectivity, uint64_t(begin), size_t(end - begin));
    } else {
      if (at >= r.cellIds.size()) {
        std::ostringstream msg;
        msg << source << ": CELLS list ends before cell " << c << " of " << r.cellCount;
        throw std::runtime_error(msg.str());
      }
      const int64_t count = r.cellIds[at];
      if (count < 0 || uint64_t(count) > r.cellIds.size() - at - 1) {
        std::ostringstream msg;
        msg << source << ": cell " << c << " claims " << count << " vertices, more than the "
            << r.cellIds.size() - at - 1 << " entries left in CELLS";
        throw std::runtime_error(msg.str());
      }
      ids = cellIds(r.cellIds, at + 1, size_t(count));
      at += uint64_t(count) + 1;
    }
    const int64_t type = r.cellTypes[c];
    if (type < INT32_MIN || type > INT32_MAX) {
      std::ostringstream msg;
      msg << source << ": cell " << c << " has type " << type;
      throw std::runtime_error(msg.str());
    }
    appendVtkCell(int(type), ids, n, c, source, tets);
    if (tetCell) tetCell->resize(tets.size(), uint32_t(c));
  }
  if (!r.modernCells && at != r.cellIds.size()) {
    std::ostringstream msg;
    msg << source << ": CELLS size is " << r.cellIds.size() << " but the cells use " << at;
    throw std::runtime_error(msg.str());
  }
  return tets;
}

void putBigEndian(std::string& out, const void* value, size_t size) {
  const auto* b = static_cast<const unsigned char*>(value);
  for (size_t k = 0; k < size; ++k) out.push_back(char(b[size - 1 - k]));
}

}  // namespace

namespace {

VtkDataset parse(Cursor cursor, const std::string& source) {
  Reader r(std::move(cursor));
  Cursor& in = r.in;
  const auto magic = in.line();
  if (magic.substr(0, 22) != "# vtk DataFile Version")
    in.fail("not a VTK legacy file (no '# vtk DataFile Version' line)", 0);
  in.line();  // title
  const auto encoding = in.token("ASCII or BINARY");
  if (equalsNoCase(encoding, "BINARY")) {
    in.binary = true;
  } else if (!equalsNoCase(encoding, "ASCII")) {
    in.fail("encoding '" + std::string(encoding) + "' is neither ASCII nor BINARY");
  }
  if (!equalsNoCase(in.token("DATASET"), "DATASET")) in.fail("expected DATASET");
  r.dataset = std::string(in.token("dataset type"));
  std::transform(r.dataset.begin(), r.dataset.end(), r.dataset.begin(), ::toupper);
  if (r.dataset != "UNSTRUCTURED_GRID" && r.dataset != "STRUCTURED_GRID" &&
      r.dataset != "STRUCTURED_POINTS")
    in.fail("DATASET " + r.dataset +
            " is not a volume mesh (UNSTRUCTURED_GRID, STRUCTURED_GRID, STRUCTURED_POINTS)");
  while (!in.atEnd()) r.keyword(in.token("a keyword"));

  VtkDataset out;
  out.fields = std::move(r.fields);
  out.cellFields = std::move(r.cellFields);
  if (r.dims || r.dataset == "UNSTRUCTURED_GRID") {
    const uint64_t cells = r.dims ? r.dims->cellCount() : r.cellCount;
    for (const auto& f : out.cellFields)
      if (f.values.size() != cells * size_t(f.components))
        in.fail("cell array '" + f.name + "' has " +
                    std::to_string(f.values.size() / size_t(f.components)) +
                    " tuples, expected one per cell (" + std::to_string(cells) + ")",
                in.position());
  }
  if (r.dataset == "STRUCTURED_POINTS") {
    if (!r.dims) in.fail("STRUCTURED_POINTS without DIMENSIONS", in.position());
    // The grid's points are implicit: insist on point data (or cell data, one value per
    // cell), or a bare header could ask for 2^32 points from a few bytes.
    if (out.fields.empty() && (out.cellFields.empty() || r.dims->cellCount() == 0))
      in.fail("STRUCTURED_POINTS without a POINT_DATA or CELL_DATA array", in.position());
    for (const auto& f : out.fields)
      if (f.values.size() != r.dims->pointCount() * size_t(f.components))
        in.fail("point array '" + f.name + "' does not match DIMENSIONS", in.position());
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(r.origin[c]) || !std::isfinite(r.spacing[c]))
        in.fail("ORIGIN and SPACING must be finite", in.position());
    out.points = regularGridPoints(*r.dims, r.origin, r.spacing);
    out.grid = r.dims;
    return out;
  }
  if (!r.pointCount || r.points.size() != *r.pointCount)
    in.fail(r.dataset + " without POINTS", in.position());
  out.points = std::move(r.points);
  if (r.dataset == "STRUCTURED_GRID") {
    if (!r.dims) in.fail("STRUCTURED_GRID without DIMENSIONS", in.position());
    out.grid = r.dims;
    return out;
  }
  out.cellCount = r.cellCount;
  out.tets = cellsToTets(r, source, out.cellFields.empty() ? nullptr : &out.tetCell);
  return out;
}

}  // namespace

VtkDataset parseVtkLegacy(const unsigned char* data, size_t size, const std::string& source) {
  return parse(Cursor(data, size, source), source);
}

TetMesh readVtkLegacy(const std::string& path, const std::string& field, GridSplit split,
                      bool cellToPoint) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) throw std::runtime_error(path + ": cannot open");
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot read its size");
  return vtkDatasetToTetMesh(parse(Cursor(file.get(), size_t(size), path), path), field, split,
                             path, cellToPoint);
}

void writeVtkLegacy(const std::string& path, const TetMesh& mesh) {
  if (mesh.vertexCount() > size_t(INT32_MAX) || 5 * uint64_t(mesh.tetCount()) > INT32_MAX)
    throw std::runtime_error(path + ": mesh too large for a VTK 3.0 file (32-bit indices)");
  std::string name = mesh.scalarName().empty() ? "scalar" : mesh.scalarName();
  for (char& c : name)
    if (isSpace(static_cast<unsigned char>(c))) c = '_';
  std::string out;
  out.reserve(64 + mesh.vertexCount() * 32 + mesh.tetCount() * 24);
  const size_t n = mesh.vertexCount(), m = mesh.tetCount();
  out += "# vtk DataFile Version 3.0\ntetrender mesh\nBINARY\nDATASET UNSTRUCTURED_GRID\n";
  out += "POINTS " + std::to_string(n) + " double\n";
  for (const auto& p : mesh.positions())
    for (int c = 0; c < 3; ++c) putBigEndian(out, &p[c], 8);
  out += "\nCELLS " + std::to_string(m) + " " + std::to_string(5 * m) + "\n";
  for (const Tet& t : mesh.tets()) {
    const int32_t four = 4;
    putBigEndian(out, &four, 4);
    for (uint32_t v : t) {
      const int32_t i = int32_t(v);
      putBigEndian(out, &i, 4);
    }
  }
  out += "\nCELL_TYPES " + std::to_string(m) + "\n";
  for (size_t i = 0; i < m; ++i) {
    const int32_t tetra = 10;
    putBigEndian(out, &tetra, 4);
  }
  out += "\nPOINT_DATA " + std::to_string(n) + "\nSCALARS " + name +
         " double 1\nLOOKUP_TABLE default\n";
  for (double s : mesh.scalars()) putBigEndian(out, &s, 8);
  out += "\n";
  std::ofstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": cannot write");
  file.write(out.data(), std::streamsize(out.size()));
  if (!file) throw std::runtime_error(path + ": write failed");
}

}  // namespace tet
