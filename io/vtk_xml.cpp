// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/vtk_xml.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <pugixml.hpp>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace tet {
namespace {

// zlib cannot expand data by more than about 1032:1 (RFC 1951 stored/huffman limits);
// a block header claiming more is lying, whatever the allocation it asks for.
constexpr uint64_t kMaxInflateRatio = 1032;
constexpr uint64_t kInflateSlack = 1024;

enum class Kind { kSigned, kUnsigned, kFloat };
struct ValueType {
  size_t size;
  Kind kind;
};

std::optional<ValueType> parseValueType(std::string_view name) {
  if (name == "Int8") return ValueType{1, Kind::kSigned};
  if (name == "UInt8") return ValueType{1, Kind::kUnsigned};
  if (name == "Int16") return ValueType{2, Kind::kSigned};
  if (name == "UInt16") return ValueType{2, Kind::kUnsigned};
  if (name == "Int32") return ValueType{4, Kind::kSigned};
  if (name == "UInt32") return ValueType{4, Kind::kUnsigned};
  if (name == "Int64") return ValueType{8, Kind::kSigned};
  if (name == "UInt64") return ValueType{8, Kind::kUnsigned};
  if (name == "Float32") return ValueType{4, Kind::kFloat};
  if (name == "Float64") return ValueType{8, Kind::kFloat};
  return std::nullopt;
}

// One value of `type` from `bytes` in the file's byte order.
template <typename T>
T decodeValue(const unsigned char* bytes, const ValueType& type, bool bigEndian) {
  unsigned char b[8];
  for (size_t k = 0; k < type.size; ++k) b[k] = bigEndian ? bytes[type.size - 1 - k] : bytes[k];
  uint64_t bits = 0;
  std::memcpy(&bits, b, type.size);
  switch (type.kind) {
    case Kind::kFloat:
      if (type.size == 4) return T(std::bit_cast<float>(uint32_t(bits)));
      return T(std::bit_cast<double>(bits));
    case Kind::kUnsigned:
      return T(bits);
    case Kind::kSigned: {
      const unsigned shift = unsigned(64 - 8 * type.size);
      return T(int64_t(bits << shift) >> shift);
    }
  }
  return T(0);
}

int base64Digit(unsigned char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

bool isSpace(unsigned char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// The encoded bytes of one DataArray: raw appended bytes, or base64 text decoded on
// demand. VTK encodes a compressed array's header and its blocks as separate base64
// runs, each padded; decoding padded runs back to back handles both layouts.
class ByteStream {
 public:
  // `fileOffset` is where `data` starts in the file, for messages.
  ByteStream(const unsigned char* data, size_t size, bool base64, size_t fileOffset,
             const std::string& where)
      : m_data(data), m_size(size), m_base64(base64), m_fileOffset(fileOffset), m_where(where) {}

  [[noreturn]] void fail(const std::string& what) const {
    std::ostringstream msg;
    msg << m_where << " (byte " << m_fileOffset + m_pos << "): " << what;
    throw std::runtime_error(msg.str());
  }

  // An upper bound on the bytes still available.
  uint64_t maxRemaining() const {
    const uint64_t left = m_size - m_pos;
    return m_base64 ? left / 4 * 3 + 3 + (m_bufLen - m_bufPos) : left;
  }

  void read(unsigned char* out, size_t n) {
    if (n == 0) return;  // `out` may be an empty vector's null data()
    if (!m_base64) {
      if (n > m_size - m_pos) {
        std::ostringstream msg;
        msg << "data ends: needs " << n << " bytes, " << m_size - m_pos << " remain";
        fail(msg.str());
      }
      std::memcpy(out, m_data + m_pos, n);
      m_pos += n;
      return;
    }
    for (size_t i = 0; i < n; ++i) {
      if (m_bufPos == m_bufLen && !refill()) {
        std::ostringstream msg;
        msg << "base64 data ends after " << m_decoded << " bytes; " << n - i << " more needed";
        fail(msg.str());
      }
      out[i] = m_buf[m_bufPos++];
    }
    m_decoded += n;
  }

 private:
  // Decodes the next quantum of four base64 digits (skipping white space).
  bool refill() {
    int digits[4];
    int count = 0, padding = 0;
    while (count < 4) {
      while (m_pos < m_size && isSpace(m_data[m_pos])) ++m_pos;
      if (m_pos >= m_size) break;
      const unsigned char c = m_data[m_pos];
      if (c == '=') {
        if (count < 2) fail("misplaced '=' in base64 data");
        digits[count++] = 0;
        ++padding;
        ++m_pos;
        continue;
      }
      const int d = base64Digit(c);
      if (d < 0) {
        std::ostringstream msg;
        msg << "character "
            << (std::isprint(c) ? "'" + std::string(1, char(c)) + "'" : "0x" + hex(c))
            << " is not base64";
        fail(msg.str());
      }
      if (padding > 0) fail("base64 digit after '=' padding inside a quantum");
      digits[count++] = d;
      ++m_pos;
    }
    if (count == 0) return false;
    if (count < 4) fail("base64 data ends inside a 4-character group");
    const uint32_t v = uint32_t(digits[0]) << 18 | uint32_t(digits[1]) << 12 |
                       uint32_t(digits[2]) << 6 | uint32_t(digits[3]);
    m_buf[0] = (v >> 16) & 0xff;
    m_buf[1] = (v >> 8) & 0xff;
    m_buf[2] = v & 0xff;
    m_bufLen = 3 - padding;
    m_bufPos = 0;
    return m_bufLen > 0;
  }

  static std::string hex(unsigned char c) {
    const char* d = "0123456789abcdef";
    return {d[c >> 4], d[c & 15]};
  }

  const unsigned char* m_data;
  size_t m_size;
  size_t m_pos = 0;
  bool m_base64;
  size_t m_fileOffset;
  const std::string& m_where;
  unsigned char m_buf[3]{};
  int m_bufLen = 0, m_bufPos = 0;
  uint64_t m_decoded = 0;
};

// File-wide settings from the VTKFile element and the appended block.
struct FileContext {
  std::string source;
  bool bigEndian = false;
  size_t headerSize = 4;  // UInt32 or UInt64
  bool compressed = false;
  const unsigned char* appended = nullptr;  // just after the '_' marker
  size_t appendedSize = 0;
  size_t appendedOffset = 0;  // in the file
  bool appendedBase64 = false;
};

std::string arrayLabel(const pugi::xml_node& array) {
  return std::string("DataArray '") + array.attribute("Name").value() + "'";
}

std::string where(const FileContext& ctx, const pugi::xml_node& array) {
  return ctx.source + ": " + arrayLabel(array);
}

size_t nodeOffset(const pugi::xml_node& node) {
  const ptrdiff_t at = node.offset_debug();
  return at < 0 ? 0 : size_t(at);
}

[[noreturn]] void failAt(const FileContext& ctx, const pugi::xml_node& node,
                         const std::string& what) {
  std::ostringstream msg;
  msg << ctx.source << ": byte " << nodeOffset(node) << ": " << what;
  throw std::runtime_error(msg.str());
}

uint64_t attributeCount(const FileContext& ctx, const pugi::xml_node& node, const char* name) {
  const pugi::xml_attribute a = node.attribute(name);
  if (!a) failAt(ctx, node, std::string("<") + node.name() + "> has no " + name);
  const std::string_view text = a.value();
  uint64_t value = 0;
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || p != text.data() + text.size())
    failAt(ctx, node, std::string(name) + "=\"" + std::string(text) + "\" is not a count");
  return value;
}

// Reads the header word (UInt32 or UInt64) of a binary array.
uint64_t headerWord(ByteStream& in, const FileContext& ctx) {
  unsigned char b[8];
  in.read(b, ctx.headerSize);
  return decodeValue<uint64_t>(b, ValueType{ctx.headerSize, Kind::kUnsigned}, ctx.bigEndian);
}

// The decoded bytes of a binary or appended array. `expectedBytes` when known (points,
// point data, offsets, types); connectivity takes whatever its header says, bounded by
// the data present.
std::vector<unsigned char> binaryBytes(ByteStream& in, const FileContext& ctx,
                                       std::optional<uint64_t> expectedBytes) {
  std::vector<unsigned char> out;
  auto checkTotal = [&](uint64_t total) {
    if (expectedBytes && total != *expectedBytes) {
      std::ostringstream msg;
      msg << "header says " << total << " bytes, expected " << *expectedBytes;
      in.fail(msg.str());
    }
  };
  if (!ctx.compressed) {
    const uint64_t total = headerWord(in, ctx);
    checkTotal(total);
    if (total > in.maxRemaining()) {
      std::ostringstream msg;
      msg << "header claims " << total << " bytes, but at most " << in.maxRemaining() << " remain";
      in.fail(msg.str());
    }
    out.resize(total);
    in.read(out.data(), out.size());
    return out;
  }
  // vtkZLibDataCompressor: [#blocks][block size][last block size][compressed sizes...]
  const uint64_t blocks = headerWord(in, ctx);
  const uint64_t blockSize = headerWord(in, ctx);
  const uint64_t lastSize = headerWord(in, ctx);
  if (blocks > in.maxRemaining() / ctx.headerSize) {
    std::ostringstream msg;
    msg << "header claims " << blocks << " compressed blocks, more than the data can hold";
    in.fail(msg.str());
  }
  if (blocks > 0 && lastSize > blockSize) in.fail("last block larger than the block size");
  const uint64_t last = lastSize == 0 ? blockSize : lastSize;
  if (blocks > 0 && blockSize > 0 && blocks - 1 > (UINT64_MAX - last) / blockSize)
    in.fail("block sizes overflow");
  const uint64_t total = blocks == 0 ? 0 : (blocks - 1) * blockSize + last;
  checkTotal(total);
  std::vector<uint64_t> sizes(blocks);
  uint64_t compressedTotal = 0;
  for (auto& s : sizes) {
    s = headerWord(in, ctx);
    if (s > in.maxRemaining()) in.fail("compressed block larger than the data left");
    compressedTotal += s;
  }
  if (compressedTotal > in.maxRemaining()) {
    std::ostringstream msg;
    msg << "compressed blocks claim " << compressedTotal << " bytes, at most " << in.maxRemaining()
        << " remain";
    in.fail(msg.str());
  }
  std::vector<unsigned char> packed;
  for (uint64_t b = 0; b < blocks; ++b) {
    const uint64_t want = b + 1 == blocks ? last : blockSize;
    if (want > sizes[b] * kMaxInflateRatio + kInflateSlack) {
      std::ostringstream msg;
      msg << "block " << b << " claims " << want << " bytes from " << sizes[b]
          << " compressed: beyond zlib's ratio";
      in.fail(msg.str());
    }
    packed.resize(sizes[b]);
    in.read(packed.data(), packed.size());
    const size_t at = out.size();
    out.resize(at + want);
    uLongf got = uLongf(want);
    const int rc = uncompress(out.data() + at, &got, packed.data(), uLong(packed.size()));
    if (rc != Z_OK || got != want) {
      std::ostringstream msg;
      msg << "zlib block " << b << ": "
          << (rc == Z_OK ? "inflates to " + std::to_string(got) + " bytes, expected " +
                               std::to_string(want)
                         : std::string(rc == Z_BUF_ERROR    ? "more data than the header says"
                                       : rc == Z_DATA_ERROR ? "corrupt deflate stream"
                                                            : "inflate failed"));
      in.fail(msg.str());
    }
  }
  return out;
}

// A DataArray's values converted to T (double for coordinates and fields, int64_t for
// cells). `expected` values when known.
template <typename T>
std::vector<T> readArray(const pugi::xml_node& array, const FileContext& ctx,
                         std::optional<uint64_t> expected) {
  const std::string at = where(ctx, array);
  const std::string typeName = array.attribute("type").value();
  const auto type = parseValueType(typeName);
  if (!type) failAt(ctx, array, arrayLabel(array) + ": unknown type '" + typeName + "'");
  if (std::is_integral_v<T> && type->kind == Kind::kFloat)
    failAt(ctx, array, arrayLabel(array) + " must hold integers, not " + typeName);
  const std::string format = array.attribute("format").value();
  std::vector<T> values;
  if (format == "ascii") {
    const std::string_view text = array.child_value();
    const size_t base = nodeOffset(array.first_child());
    if (expected && *expected > text.size() / 2 + 1) {
      std::ostringstream msg;
      msg << "expects " << *expected << " values, but its text has " << text.size() << " bytes";
      failAt(ctx, array, arrayLabel(array) + " " + msg.str());
    }
    if (expected) values.reserve(*expected);
    size_t p = 0;
    while (true) {
      while (p < text.size() && isSpace(static_cast<unsigned char>(text[p]))) ++p;
      if (p >= text.size()) break;
      size_t end = p;
      while (end < text.size() && !isSpace(static_cast<unsigned char>(text[end]))) ++end;
      T value{};
      auto [q, ec] = std::from_chars(text.data() + p, text.data() + end, value);
      if (ec != std::errc() || q != text.data() + end) {
        std::ostringstream msg;
        msg << at << " (byte " << base + p << "): value " << values.size() << " '"
            << text.substr(p, std::min<size_t>(end - p, 40)) << "' is not "
            << (std::is_integral_v<T> ? "an integer" : "a number");
        throw std::runtime_error(msg.str());
      }
      values.push_back(value);
      p = end;
    }
  } else if (format == "binary" || format == "appended") {
    const unsigned char* data;
    size_t size, offset;
    bool base64 = true;
    if (format == "binary") {
      const pugi::xml_node text = array.first_child();
      data = reinterpret_cast<const unsigned char*>(array.child_value());
      size = std::strlen(array.child_value());
      offset = nodeOffset(text);
    } else {
      if (!ctx.appended) failAt(ctx, array, "appended DataArray but no <AppendedData>");
      const uint64_t off = attributeCount(ctx, array, "offset");
      if (off > ctx.appendedSize) {
        std::ostringstream msg;
        msg << arrayLabel(array) << ": offset " << off << " is past the " << ctx.appendedSize
            << " bytes of appended data";
        failAt(ctx, array, msg.str());
      }
      data = ctx.appended + off;
      size = ctx.appendedSize - size_t(off);
      offset = ctx.appendedOffset + size_t(off);
      base64 = ctx.appendedBase64;
    }
    ByteStream in(data, size, base64, offset, at);
    if (expected && *expected > UINT64_MAX / type->size) in.fail("value count overflows");
    const auto bytes = binaryBytes(
        in, ctx, expected ? std::optional<uint64_t>(*expected * type->size) : std::nullopt);
    if (bytes.size() % type->size != 0) {
      std::ostringstream msg;
      msg << bytes.size() << " bytes is not a whole number of " << typeName << " values";
      in.fail(msg.str());
    }
    values.resize(bytes.size() / type->size);
    for (size_t i = 0; i < values.size(); ++i)
      values[i] = decodeValue<T>(bytes.data() + i * type->size, *type, ctx.bigEndian);
  } else {
    failAt(ctx, array, arrayLabel(array) + ": unknown format '" + format + "'");
  }
  if (expected && values.size() != *expected) {
    std::ostringstream msg;
    msg << arrayLabel(array) << " has " << values.size() << " values, expected " << *expected;
    failAt(ctx, array, msg.str());
  }
  return values;
}

uint64_t componentsOf(const FileContext& ctx, const pugi::xml_node& array) {
  if (!array.attribute("NumberOfComponents")) return 1;
  const uint64_t n = attributeCount(ctx, array, "NumberOfComponents");
  if (n < 1 || n > 1024) failAt(ctx, array, "NumberOfComponents " + std::to_string(n));
  return n;
}

// One Piece's points and point arrays.
struct PieceData {
  std::vector<glm::dvec3> points;
  std::vector<PointField> fields;
  std::vector<PointField> cellFields;
};

// The piece's <CellData> arrays, `cells` tuples each.
void readCellData(const pugi::xml_node& piece, const FileContext& ctx, uint64_t cells,
                  PieceData& out) {
  for (const pugi::xml_node a : piece.child("CellData").children("DataArray")) {
    const uint64_t nc = componentsOf(ctx, a);
    out.cellFields.push_back(
        {a.attribute("Name").value(), int(nc), readArray<double>(a, ctx, nc * cells)});
  }
}

void readPoints(const pugi::xml_node& piece, const FileContext& ctx, uint64_t count,
                PieceData& out) {
  const pugi::xml_node array = piece.child("Points").child("DataArray");
  if (!array) failAt(ctx, piece, "Piece has no <Points><DataArray>");
  if (componentsOf(ctx, array) != 3) failAt(ctx, array, "Points must have 3 components");
  const auto xyz = readArray<double>(array, ctx, 3 * count);
  out.points.resize(count);
  for (size_t i = 0; i < count; ++i) {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(xyz[3 * i + c])) {
        std::ostringstream msg;
        msg << "point " << i << " has a non-finite coordinate " << xyz[3 * i + c];
        failAt(ctx, array, msg.str());
      }
    }
    out.points[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  }
  for (const pugi::xml_node a : piece.child("PointData").children("DataArray")) {
    const uint64_t nc = componentsOf(ctx, a);
    out.fields.push_back(
        {a.attribute("Name").value(), int(nc), readArray<double>(a, ctx, nc * count)});
  }
}

void checkSameArrays(const FileContext& ctx, const pugi::xml_node& piece,
                     const std::vector<PointField>& first, const std::vector<PointField>& other,
                     const char* kind = "point") {
  bool same = first.size() == other.size();
  for (size_t i = 0; same && i < first.size(); ++i)
    same = first[i].name == other[i].name && first[i].components == other[i].components;
  if (!same)
    failAt(ctx, piece, std::string("Piece's ") + kind + " arrays differ from the first Piece's");
}

// Appends the other piece's arrays to `all`.
void appendArrays(std::vector<PointField>& all, std::vector<PointField>& more) {
  for (size_t i = 0; i < all.size(); ++i)
    all[i].values.insert(all[i].values.end(), more[i].values.begin(), more[i].values.end());
}

VtkDataset readUnstructured(const pugi::xml_node& grid, const FileContext& ctx) {
  VtkDataset out;
  size_t pieceIndex = 0;
  for (const pugi::xml_node piece : grid.children("Piece")) {
    const uint64_t nPoints = attributeCount(ctx, piece, "NumberOfPoints");
    const uint64_t nCells = attributeCount(ctx, piece, "NumberOfCells");
    if (out.points.size() + nPoints > UINT32_MAX) failAt(ctx, piece, "over 2^32 points");
    PieceData data;
    readPoints(piece, ctx, nPoints, data);
    readCellData(piece, ctx, nCells, data);
    const bool keepCells = pieceIndex == 0 ? !data.cellFields.empty() : !out.cellFields.empty();
    const pugi::xml_node cells = piece.child("Cells");
    pugi::xml_node conn, offs, types;
    for (const pugi::xml_node a : cells.children("DataArray")) {
      const std::string_view name = a.attribute("Name").value();
      if (name == "connectivity") conn = a;
      if (name == "offsets") offs = a;
      if (name == "types") types = a;
    }
    if (nCells > 0 && (!conn || !offs || !types))
      failAt(ctx, piece, "Piece has no <Cells> connectivity, offsets and types");
    std::vector<int64_t> connectivity, offsets, cellTypes;
    if (nCells > 0) {
      offsets = readArray<int64_t>(offs, ctx, nCells);
      cellTypes = readArray<int64_t>(types, ctx, nCells);
      connectivity = readArray<int64_t>(conn, ctx, std::nullopt);
    }
    const size_t base = out.points.size();
    std::vector<int64_t> ids;
    int64_t begin = 0;
    for (size_t c = 0; c < nCells; ++c) {
      const int64_t end = offsets[c];
      if (end < begin || uint64_t(end) > connectivity.size()) {
        std::ostringstream msg;
        msg << "cell " << c << " of Piece " << pieceIndex << " ends at offset " << end
            << ", outside " << begin << ".." << connectivity.size();
        failAt(ctx, offs, msg.str());
      }
      const int64_t type = cellTypes[c];
      ids.assign(connectivity.begin() + begin, connectivity.begin() + end);
      const std::string at = ctx.source + ": byte " + std::to_string(nodeOffset(conn)) +
                             ": Piece " + std::to_string(pieceIndex);
      const size_t before = out.tets.size();
      appendVtkCell(type < INT32_MIN || type > INT32_MAX ? -1 : int(type), ids, nPoints, c, at,
                    out.tets);
      // Piece-local indices → global ones.
      for (size_t k = before; k < out.tets.size(); ++k)
        for (auto& v : out.tets[k]) v += uint32_t(base);
      if (keepCells) out.tetCell.resize(out.tets.size(), uint32_t(out.cellCount + c));
      begin = end;
    }
    if (out.cellCount + nCells > UINT32_MAX) failAt(ctx, piece, "over 2^32 cells");
    out.cellCount += nCells;
    if (pieceIndex == 0) {
      out.fields = std::move(data.fields);
      out.cellFields = std::move(data.cellFields);
    } else {
      checkSameArrays(ctx, piece, out.fields, data.fields);
      checkSameArrays(ctx, piece, out.cellFields, data.cellFields, "cell");
      appendArrays(out.fields, data.fields);
      appendArrays(out.cellFields, data.cellFields);
    }
    out.points.insert(out.points.end(), data.points.begin(), data.points.end());
    ++pieceIndex;
  }
  if (pieceIndex == 0) failAt(ctx, grid, "UnstructuredGrid has no Piece");
  return out;
}

std::array<int64_t, 6> extentOf(const FileContext& ctx, const pugi::xml_node& node,
                                const char* name) {
  const std::string_view text = node.attribute(name).value();
  std::array<int64_t, 6> e{};
  size_t p = 0;
  for (int k = 0; k < 6; ++k) {
    while (p < text.size() && isSpace(static_cast<unsigned char>(text[p]))) ++p;
    auto [q, ec] = std::from_chars(text.data() + p, text.data() + text.size(), e[k]);
    if (ec != std::errc())
      failAt(ctx, node, std::string(name) + "=\"" + std::string(text) + "\" is not 6 integers");
    p = size_t(q - text.data());
    if (k % 2 == 1 && (e[k] < e[k - 1] || e[k] - e[k - 1] >= (1 << 20)))
      failAt(ctx, node, std::string(name) + "=\"" + std::string(text) + "\" is not a valid extent");
  }
  return e;
}

VtkDataset readStructured(const pugi::xml_node& grid, const FileContext& ctx) {
  const auto whole = extentOf(ctx, grid, "WholeExtent");
  const GridDims dims{uint32_t(whole[1] - whole[0] + 1), uint32_t(whole[3] - whole[2] + 1),
                      uint32_t(whole[5] - whole[4] + 1)};
  if (dims.pointCount() > UINT32_MAX) failAt(ctx, grid, "WholeExtent: over 2^32 points");
  struct Placed {
    std::array<int64_t, 6> extent;
    PieceData data;
  };
  std::vector<Placed> pieces;
  uint64_t covered = 0;
  for (const pugi::xml_node piece : grid.children("Piece")) {
    const auto e = extentOf(ctx, piece, "Extent");
    for (int a = 0; a < 3; ++a)
      if (e[2 * a] < whole[2 * a] || e[2 * a + 1] > whole[2 * a + 1])
        failAt(ctx, piece, "Piece Extent lies outside WholeExtent");
    const uint64_t n =
        uint64_t(e[1] - e[0] + 1) * uint64_t(e[3] - e[2] + 1) * uint64_t(e[5] - e[4] + 1);
    Placed placed{e, {}};
    readPoints(piece, ctx, n, placed.data);
    readCellData(piece, ctx,
                 uint64_t(e[1] - e[0]) * uint64_t(e[3] - e[2]) * uint64_t(e[5] - e[4]),
                 placed.data);
    if (!pieces.empty()) {
      checkSameArrays(ctx, piece, pieces.front().data.fields, placed.data.fields);
      checkSameArrays(ctx, piece, pieces.front().data.cellFields, placed.data.cellFields,
                      "cell");
    }
    covered += n;
    pieces.push_back(std::move(placed));
  }
  if (pieces.empty()) failAt(ctx, grid, "StructuredGrid has no Piece");
  // Only now, with the pieces' data in hand, is the whole grid allocated.
  if (covered < dims.pointCount()) {
    std::ostringstream msg;
    msg << "Pieces hold " << covered << " points, WholeExtent needs " << dims.pointCount();
    failAt(ctx, grid, msg.str());
  }
  VtkDataset out;
  out.grid = dims;
  out.cellCount = dims.cellCount();
  if (pieces.size() == 1) {
    out.points = std::move(pieces[0].data.points);
    out.fields = std::move(pieces[0].data.fields);
    out.cellFields = std::move(pieces[0].data.cellFields);
    return out;
  }
  // Cell arrays: each piece's cells (x fastest within its extent) to their place in the
  // whole grid's cells.
  for (const auto& f : pieces.front().data.cellFields)
    out.cellFields.push_back(
        {f.name, f.components, std::vector<double>(dims.cellCount() * f.components)});
  for (const auto& p : pieces) {
    const auto& e = p.extent;
    size_t local = 0;
    for (int64_t k = e[4]; k < e[5]; ++k)
      for (int64_t j = e[2]; j < e[3]; ++j)
        for (int64_t i = e[0]; i < e[1]; ++i, ++local) {
          const size_t g = size_t(i - whole[0]) +
                           size_t(dims.nx - 1) * (size_t(j - whole[2]) +
                                                  size_t(dims.ny - 1) * size_t(k - whole[4]));
          for (size_t f = 0; f < out.cellFields.size(); ++f) {
            const int nc = out.cellFields[f].components;
            for (int c = 0; c < nc; ++c)
              out.cellFields[f].values[g * nc + c] = p.data.cellFields[f].values[local * nc + c];
          }
        }
  }
  out.points.resize(dims.pointCount());
  std::vector<char> filled(dims.pointCount(), 0);
  for (const auto& f : pieces.front().data.fields)
    out.fields.push_back(
        {f.name, f.components, std::vector<double>(dims.pointCount() * f.components)});
  for (const auto& p : pieces) {
    const auto& e = p.extent;
    size_t local = 0;
    for (int64_t k = e[4]; k <= e[5]; ++k)
      for (int64_t j = e[2]; j <= e[3]; ++j)
        for (int64_t i = e[0]; i <= e[1]; ++i, ++local) {
          const size_t g =
              dims.index(uint32_t(i - whole[0]), uint32_t(j - whole[2]), uint32_t(k - whole[4]));
          out.points[g] = p.data.points[local];
          filled[g] = 1;
          for (size_t f = 0; f < out.fields.size(); ++f) {
            const int nc = out.fields[f].components;
            for (int c = 0; c < nc; ++c)
              out.fields[f].values[g * nc + c] = p.data.fields[f].values[local * nc + c];
          }
        }
  }
  const auto hole = std::find(filled.begin(), filled.end(), 0);
  if (hole != filled.end()) {
    std::ostringstream msg;
    msg << "no Piece covers grid point " << hole - filled.begin();
    failAt(ctx, grid, msg.str());
  }
  return out;
}

}  // namespace

VtkDataset parseVtkXml(const unsigned char* data, size_t size, const std::string& source) {
  FileContext ctx;
  ctx.source = source;
  // Raw appended bytes are not XML: cut them off before parsing, close the document
  // behind them, and keep a view of them for the arrays.
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::string xml;
  const size_t tag = all.find("<AppendedData");
  std::string_view xmlText = all;
  if (tag != std::string_view::npos) {
    const size_t close = all.find('>', tag);
    if (close == std::string_view::npos)
      throw std::runtime_error(source + ": byte " + std::to_string(tag) +
                               ": unterminated <AppendedData>");
    size_t marker = close + 1;
    while (marker < size && isSpace(data[marker])) ++marker;
    if (marker >= size || data[marker] != '_')
      throw std::runtime_error(source + ": byte " + std::to_string(marker) +
                               ": <AppendedData> must start with '_'");
    ctx.appended = data + marker + 1;
    ctx.appendedOffset = marker + 1;
    const size_t end = all.rfind("</AppendedData>");
    ctx.appendedSize = (end != std::string_view::npos && end > marker ? end : size) - (marker + 1);
    xml.assign(all.substr(0, close + 1));
    xml += "</AppendedData></VTKFile>";
    xmlText = xml;
  }
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed =
      doc.load_buffer(xmlText.data(), xmlText.size(), pugi::parse_default & ~pugi::parse_eol);
  if (!parsed) {
    std::ostringstream msg;
    msg << source << ": byte " << parsed.offset << ": XML: " << parsed.description();
    throw std::runtime_error(msg.str());
  }
  const pugi::xml_node root = doc.child("VTKFile");
  if (!root) throw std::runtime_error(source + ": byte 0: no <VTKFile> element");
  const std::string order = root.attribute("byte_order").value();
  if (order == "BigEndian") {
    ctx.bigEndian = true;
  } else if (!order.empty() && order != "LittleEndian") {
    failAt(ctx, root, "byte_order=\"" + order + "\" is neither LittleEndian nor BigEndian");
  }
  const std::string header = root.attribute("header_type").value();
  if (header == "UInt64") {
    ctx.headerSize = 8;
  } else if (!header.empty() && header != "UInt32") {
    failAt(ctx, root, "header_type=\"" + header + "\" is neither UInt32 nor UInt64");
  }
  const std::string compressor = root.attribute("compressor").value();
  if (compressor == "vtkZLibDataCompressor") {
    ctx.compressed = true;
  } else if (!compressor.empty()) {
    failAt(ctx, root,
           "compressor \"" + compressor + "\" is not supported (only vtkZLibDataCompressor)");
  }
  if (ctx.appended) {
    const pugi::xml_node block = root.child("AppendedData");
    const std::string encoding = block.attribute("encoding").value();
    if (encoding == "base64") {
      ctx.appendedBase64 = true;
    } else if (encoding != "raw") {
      failAt(ctx, block, "AppendedData encoding \"" + encoding + "\" is neither raw nor base64");
    }
  }
  const std::string type = root.attribute("type").value();
  if (type == "UnstructuredGrid") {
    const pugi::xml_node grid = root.child("UnstructuredGrid");
    if (!grid) failAt(ctx, root, "no <UnstructuredGrid> element");
    return readUnstructured(grid, ctx);
  }
  if (type == "StructuredGrid") {
    const pugi::xml_node grid = root.child("StructuredGrid");
    if (!grid) failAt(ctx, root, "no <StructuredGrid> element");
    return readStructured(grid, ctx);
  }
  failAt(ctx, root, "VTKFile type \"" + type + "\" is not UnstructuredGrid or StructuredGrid");
}

TetMesh readVtkXml(const std::string& path, const std::string& field, GridSplit split,
                   bool cellToPoint) {
  const auto bytes = readWholeFile(path);
  return vtkDatasetToTetMesh(parseVtkXml(bytes.data(), bytes.size(), path), field, split, path,
                             cellToPoint);
}

}  // namespace tet
