// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/vtk_legacy.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace tet {
namespace {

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

bool equalsNoCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return ::tolower(static_cast<unsigned char>(x)) ==
                  ::tolower(static_cast<unsigned char>(y));
         });
}

// Reads tokens, lines and raw big-endian blocks from the file's bytes, and names the line
// and byte of whatever goes wrong.
class Cursor {
 public:
  Cursor(const unsigned char* data, size_t size, const std::string& source)
      : m_data(data), m_size(size), m_source(source) {}

  bool binary = false;

  size_t remaining() const { return m_size - m_pos; }
  bool atEnd() {
    skipSpace();
    return m_pos >= m_size;
  }

  [[noreturn]] void fail(const std::string& what, size_t at) const {
    const size_t line = 1 + size_t(std::count(m_data, m_data + std::min(at, m_size), '\n'));
    std::ostringstream msg;
    msg << m_source << ": line " << line << ", byte " << at << ": " << what;
    throw std::runtime_error(msg.str());
  }
  [[noreturn]] void fail(const std::string& what) const { fail(what, m_tokenStart); }

  void skipSpace() {
    while (m_pos < m_size && isSpace(m_data[m_pos])) ++m_pos;
  }

  // The next whitespace-separated word; fails at the end of the file.
  std::string_view token(const char* expected) {
    skipSpace();
    m_tokenStart = m_pos;
    if (m_pos >= m_size) fail(std::string("file ends where ") + expected + " should follow");
    const size_t start = m_pos;
    while (m_pos < m_size && !isSpace(m_data[m_pos])) ++m_pos;
    return {reinterpret_cast<const char*>(m_data) + start, m_pos - start};
  }

  // The next word if there is one, without consuming it.
  std::string_view peek() {
    const size_t save = m_pos, saveStart = m_tokenStart;
    skipSpace();
    std::string_view word;
    if (m_pos < m_size) word = token("a word");
    m_pos = save;
    m_tokenStart = saveStart;
    return word;
  }

  // The next word if it is on the current line, without consuming it.
  std::string_view peekOnLine() {
    size_t p = m_pos;
    while (p < m_size && (m_data[p] == ' ' || m_data[p] == '\t' || m_data[p] == '\r')) ++p;
    const size_t start = p;
    while (p < m_size && !isSpace(m_data[p])) ++p;
    return {reinterpret_cast<const char*>(m_data) + start, p - start};
  }

  // The rest of the current line (without its line break), consuming the break.
  std::string_view line() {
    m_tokenStart = m_pos;
    const size_t start = m_pos;
    while (m_pos < m_size && m_data[m_pos] != '\n') ++m_pos;
    size_t end = m_pos;
    if (m_pos < m_size) ++m_pos;
    if (end > start && m_data[end - 1] == '\r') --end;
    return {reinterpret_cast<const char*>(m_data) + start, end - start};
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

  // `count` values as doubles (after startData).
  void values(uint64_t count, const ValueType& type, std::vector<double>& out, const char* what) {
    out.reserve(out.size() + count);
    if (binary) {
      for (uint64_t i = 0; i < count; ++i) out.push_back(binaryValue<double>(type));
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
      out.push_back(value);
    }
  }

  // `count` integers (cell connectivity, offsets, types), after startData.
  void integers(uint64_t count, const ValueType& type, std::vector<int64_t>& out,
                const char* what) {
    out.reserve(out.size() + count);
    for (uint64_t i = 0; i < count; ++i) {
      if (binary) {
        const size_t at = m_pos;
        if (type.kind == Kind::kFloat) fail(std::string(what) + " must be integers", at);
        out.push_back(binaryValue<int64_t>(type));
        if (type.kind == Kind::kUnsigned && type.size == 8 && out.back() < 0)
          fail(std::string(what) + ": value does not fit in 64 bits", at);
        continue;
      }
      const auto word = token(what);
      int64_t value = 0;
      auto [p, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
      if (ec != std::errc() || p != word.data() + word.size()) {
        std::ostringstream msg;
        msg << what << ": value " << i << " '" << word << "' is not an integer";
        fail(msg.str());
      }
      out.push_back(value);
    }
  }

  size_t position() const { return m_pos; }

 private:
  template <typename T>
  T binaryValue(const ValueType& type) {
    unsigned char b[8];
    for (size_t k = 0; k < type.size; ++k) b[k] = m_data[m_pos + type.size - 1 - k];  // BE → LE
    m_pos += type.size;
    switch (type.kind) {
      case Kind::kFloat:
        if (type.size == 4) {
          uint32_t bits = 0;
          std::memcpy(&bits, b, 4);
          return T(std::bit_cast<float>(bits));
        } else {
          uint64_t bits = 0;
          std::memcpy(&bits, b, 8);
          return T(std::bit_cast<double>(bits));
        }
      case Kind::kUnsigned: {
        uint64_t v = 0;
        std::memcpy(&v, b, type.size);
        return T(v);
      }
      case Kind::kSigned: {
        uint64_t v = 0;
        std::memcpy(&v, b, type.size);
        const unsigned shift = unsigned(64 - 8 * type.size);
        return T(int64_t(v << shift) >> shift);  // sign-extend
      }
    }
    return T(0);
  }

  const unsigned char* m_data;
  size_t m_size;
  size_t m_pos = 0;
  size_t m_tokenStart = 0;
  const std::string& m_source;
};

ValueType valueType(Cursor& in) {
  const auto word = in.token("a data type");
  if (equalsNoCase(word, "bit")) in.fail("data type 'bit' is not supported");
  const auto type = parseValueType(word);
  if (!type) in.fail("unknown data type '" + std::string(word) + "'");
  return *type;
}

enum class Section { kNone, kPoint, kCell };

struct Reader {
  explicit Reader(Cursor cursor) : in(cursor) {}
  Cursor in;
  std::string dataset;
  std::optional<uint64_t> pointCount;  // from POINTS, or the grid's DIMENSIONS
  std::vector<double> points;          // 3 per point
  std::optional<GridDims> dims;
  glm::dvec3 origin{0.0}, spacing{1.0};
  std::vector<int64_t> cellIds;  // classic layout: n, i0..in-1, ...
  std::vector<int64_t> offsets;  // version 5 layout
  std::vector<int64_t> connectivity;
  bool haveCells = false;
  bool modernCells = false;
  uint64_t cellCount = 0;
  std::vector<int64_t> cellTypes;
  bool haveCellTypes = false;
  Section section = Section::kNone;
  uint64_t sectionCount = 0;
  uint64_t lastComponents = 1;  // of the array read last, for METADATA COMPONENT_NAMES
  std::vector<PointField> fields;

  // One data array of `tuples` × `components`; kept when it belongs to POINT_DATA.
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
      in.values(3 * n, type, points, "POINTS");
      for (uint64_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
          if (!std::isfinite(points[3 * i + c])) {
            std::ostringstream msg;
            msg << "point " << i << " has a non-finite coordinate " << points[3 * i + c];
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
      section = Section::kCell;  // read and drop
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
        if (section == Section::kPoint && tuples != sectionCount) {
          std::ostringstream msg;
          msg << "FIELD array '" << name << "' has " << tuples << " tuples, expected "
              << sectionCount;
          in.fail(msg.str());
        }
        dataArray(std::move(name), components, tuples, type, "FIELD array");
      }
    } else if (equalsNoCase(word, "METADATA")) {
      // Version 5 metadata of the array just read: COMPONENT_NAMES (one line per
      // component, empty for an unnamed one) and INFORMATION n (two lines per key).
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
    } else {
      in.fail("unknown keyword '" + std::string(word) + "'");
    }
  }
};

std::vector<Tet> cellsToTets(Reader& r, const std::string& source) {
  if (!r.haveCells) r.in.fail("UNSTRUCTURED_GRID without CELLS", r.in.position());
  if (!r.haveCellTypes) r.in.fail("UNSTRUCTURED_GRID without CELL_TYPES", r.in.position());
  if (r.cellTypes.size() != r.cellCount) {
    std::ostringstream msg;
    msg << "CELL_TYPES has " << r.cellTypes.size() << " entries, CELLS " << r.cellCount;
    r.in.fail(msg.str(), r.in.position());
  }
  const size_t n = r.pointCount.value_or(0);
  std::vector<Tet> tets;
  tets.reserve(r.cellCount);
  size_t at = 0;  // classic layout cursor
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
      ids = std::span<const int64_t>(r.connectivity.data() + begin, size_t(end - begin));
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
      ids = std::span<const int64_t>(r.cellIds.data() + at + 1, size_t(count));
      at += size_t(count) + 1;
    }
    if (r.cellTypes[c] < INT32_MIN || r.cellTypes[c] > INT32_MAX) {
      std::ostringstream msg;
      msg << source << ": cell " << c << " has type " << r.cellTypes[c];
      throw std::runtime_error(msg.str());
    }
    appendVtkCell(int(r.cellTypes[c]), ids, n, c, source, tets);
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

VtkDataset parseVtkLegacy(const unsigned char* data, size_t size, const std::string& source) {
  Reader r(Cursor(data, size, source));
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
  if (r.dataset == "STRUCTURED_POINTS") {
    if (!r.dims) in.fail("STRUCTURED_POINTS without DIMENSIONS", in.position());
    // The grid's points are implicit: insist on point data, or a bare header could ask
    // for 2^32 points from a few bytes.
    if (out.fields.empty()) in.fail("STRUCTURED_POINTS without a POINT_DATA array", in.position());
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
  if (!r.pointCount || r.points.size() != 3 * *r.pointCount)
    in.fail(r.dataset + " without POINTS", in.position());
  out.points.resize(*r.pointCount);
  for (size_t i = 0; i < out.points.size(); ++i)
    out.points[i] = {r.points[3 * i], r.points[3 * i + 1], r.points[3 * i + 2]};
  if (r.dataset == "STRUCTURED_GRID") {
    if (!r.dims) in.fail("STRUCTURED_GRID without DIMENSIONS", in.position());
    out.grid = r.dims;
    return out;
  }
  out.tets = cellsToTets(r, source);
  return out;
}

TetMesh readVtkLegacy(const std::string& path, const std::string& field, GridSplit split) {
  const auto bytes = readWholeFile(path);
  return vtkDatasetToTetMesh(parseVtkLegacy(bytes.data(), bytes.size(), path), field, split, path);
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
