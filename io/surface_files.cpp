// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/surface_files.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "io/tetgen_files.h"
#include "io/text_reader.h"

namespace tet {
namespace {

constexpr int64_t kMaxCount = 0xFFFFFFFEll;
constexpr int64_t kMaxInt = std::numeric_limits<int64_t>::max();
constexpr int64_t kMinInt = std::numeric_limits<int64_t>::min();

[[noreturn]] void failAt(const std::string& source, size_t byte, const std::string& what) {
  std::ostringstream msg;
  msg << source << ": byte " << byte << ": " << what;
  throw std::runtime_error(msg.str());
}

// Adds triangle fan of `poly` as one facet per triangle (OFF/PLY polygons need not be
// exactly planar, and TetGen insists that facets are).
void addFan(Surface& s, const std::vector<uint32_t>& poly) {
  for (size_t k = 1; k + 1 < poly.size(); ++k) {
    SurfaceFacet f;
    f.polygons.push_back({poly[0], poly[k], poly[k + 1]});
    s.facets.push_back(std::move(f));
  }
}

// A polygon that repeats a vertex or has fewer than three is an error in OFF and PLY.
void checkPolygon(const std::vector<uint32_t>& poly, const std::function<void(std::string)>& fail) {
  if (poly.size() < 3)
    fail("a face needs at least 3 vertices, this one has " + std::to_string(poly.size()));
  for (size_t i = 0; i < poly.size(); ++i)
    for (size_t j = i + 1; j < poly.size(); ++j)
      if (poly[i] == poly[j]) fail("face repeats vertex " + std::to_string(poly[i]));
}

// ---- OFF ----------------------------------------------------------------------------------

Surface parseOff(std::string_view text, const std::string& source) {
  TextReader r(text, source);
  r.requireLine("the OFF header");
  const std::string_view magic = r.tokens()[0];
  if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
    r.fail("not an OFF file (first word '" + std::string(magic) + "', expected OFF)");
  size_t first = 1;
  if (r.tokenCount() == 1) {
    r.requireLine("the counts '<#vertices> <#faces> <#edges>'");
    first = 0;
  }
  const int64_t nv = r.integer(first, "vertex count", 0, kMaxCount);
  const int64_t nf = r.integer(first + 1, "face count", 0, kMaxCount);
  // "0 0 0\n" and "3 0 1 2\n": the smallest records.
  r.checkCountFits(uint64_t(nv) * 6 + uint64_t(nf) * 8, 1, "bytes of vertices and faces");
  Surface s;
  s.points.resize(size_t(nv));
  for (int64_t i = 0; i < nv; ++i) {
    r.requireLine("vertex " + std::to_string(i));
    s.points[i] = {r.number(0, "x"), r.number(1, "y"), r.number(2, "z")};
  }
  std::vector<uint32_t> poly;
  for (int64_t f = 0; f < nf; ++f) {
    r.requireLine("face " + std::to_string(f));
    const int64_t n = r.integer(0, "face vertex count", 1, 1 << 20);
    r.requireTokens(size_t(1 + n), "a face of " + std::to_string(n) + " vertices");
    poly.resize(size_t(n));
    for (int64_t k = 0; k < n; ++k) poly[k] = uint32_t(r.integer(1 + k, "vertex index", 0, nv - 1));
    checkPolygon(poly, [&](const std::string& m) { r.fail(m); });
    addFan(s, poly);
  }
  if (r.nextLine())
    r.fail("more data than the header's " + std::to_string(nv) + " vertices and " +
           std::to_string(nf) + " faces");
  return s;
}

// ---- STL ----------------------------------------------------------------------------------

// Merges exactly equal vertices: STL stores every triangle's corners separately.
class VertexMerger {
 public:
  explicit VertexMerger(Surface& s) : m_surface(s) {}
  uint32_t add(const glm::dvec3& p) {
    auto [it, inserted] = m_index.try_emplace({p.x, p.y, p.z}, uint32_t(m_surface.points.size()));
    if (inserted) m_surface.points.push_back(p);
    return it->second;
  }
  // Degenerate triangles (two corners merged) carry no area: dropped.
  void triangle(const std::array<uint32_t, 3>& t) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return;
    addFan(m_surface, {t[0], t[1], t[2]});
  }

 private:
  Surface& m_surface;
  std::map<std::array<double, 3>, uint32_t> m_index;
};

float readFloatLE(const unsigned char* p) {
  uint32_t u = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

Surface parseStlBinary(std::string_view bytes, const std::string& source) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 84)
    failAt(source, bytes.size(),
           "binary STL is truncated: " + std::to_string(bytes.size()) +
               " bytes, the header alone takes 84");
  const uint32_t n =
      uint32_t(b[80]) | uint32_t(b[81]) << 8 | uint32_t(b[82]) << 16 | uint32_t(b[83]) << 24;
  const uint64_t expected = 84 + 50 * uint64_t(n);
  if (expected != bytes.size()) {
    std::ostringstream msg;
    msg << "binary STL header says " << n << " triangles (84 + 50·" << n << " = " << expected
        << " bytes), but the file has " << bytes.size() << " bytes";
    failAt(source, 80, msg.str());
  }
  Surface s;
  VertexMerger merge(s);
  for (uint32_t t = 0; t < n; ++t) {
    const size_t at = 84 + 50 * size_t(t);
    std::array<uint32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const size_t off = at + 12 + 12 * k;
      const glm::dvec3 p(readFloatLE(b + off), readFloatLE(b + off + 4), readFloatLE(b + off + 8));
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        std::ostringstream msg;
        msg << "triangle " << t << " corner " << k << " has a non-finite coordinate (" << p.x
            << ", " << p.y << ", " << p.z << ")";
        failAt(source, off, msg.str());
      }
      tri[k] = merge.add(p);
    }
    merge.triangle(tri);
  }
  return s;
}

Surface parseStlAscii(std::string_view text, const std::string& source) {
  TextReader r(text, source, false);
  r.requireLine("'solid'");
  if (r.tokens()[0] != "solid") r.fail("ASCII STL must start with 'solid'");
  Surface s;
  VertexMerger merge(s);
  enum class State { kSolid, kFacet, kLoop, kLoopDone, kEnd } state = State::kSolid;
  std::array<uint32_t, 3> tri{};
  int corners = 0;
  while (r.nextLine()) {
    const std::string_view key = r.tokens()[0];
    if (state == State::kEnd) r.fail("data after 'endsolid'");
    if (key == "facet" && state == State::kSolid) {
      state = State::kFacet;
    } else if (key == "outer" && state == State::kFacet) {
      state = State::kLoop;
      corners = 0;
    } else if (key == "vertex" && state == State::kLoop) {
      if (corners == 3) r.fail("a facet with more than 3 vertices");
      r.requireTokens(4, "a vertex");
      tri[corners++] = merge.add({r.number(1, "x"), r.number(2, "y"), r.number(3, "z")});
    } else if (key == "endloop" && state == State::kLoop) {
      if (corners != 3) r.fail("a facet with " + std::to_string(corners) + " vertices, expected 3");
      merge.triangle(tri);
      state = State::kLoopDone;
    } else if (key == "endfacet" && state == State::kLoopDone) {
      state = State::kSolid;
    } else if (key == "endsolid" && state == State::kSolid) {
      state = State::kEnd;
    } else {
      r.fail("unexpected '" + std::string(key) + "'");
    }
  }
  if (state != State::kEnd) r.fail("unexpected end of file, expected 'endsolid'");
  return s;
}

Surface parseStl(std::string_view bytes, const std::string& source) {
  size_t i = 0;
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  const bool saysSolid = bytes.substr(i, 5) == "solid";
  // Binary files may also start with "solid": a NUL byte, or a size that matches the
  // binary triangle count, gives them away.
  bool binary = !saysSolid;
  if (saysSolid && bytes.find("facet") == std::string_view::npos &&
      bytes.find("endsolid") == std::string_view::npos)
    binary = true;
  if (saysSolid && !binary) {
    if (bytes.size() >= 84) {
      const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
      const uint64_t n =
          uint32_t(b[80]) | uint32_t(b[81]) << 8 | uint32_t(b[82]) << 16 | uint32_t(b[83]) << 24;
      if (84 + 50 * n == bytes.size()) binary = true;
    }
    if (bytes.substr(0, std::min<size_t>(bytes.size(), 512)).find('\0') != std::string_view::npos)
      binary = true;
  }
  return binary ? parseStlBinary(bytes, source) : parseStlAscii(bytes, source);
}

// ---- PLY ----------------------------------------------------------------------------------

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> parsePlyType(std::string_view t) {
  if (t == "char" || t == "int8") return PlyType::kInt8;
  if (t == "uchar" || t == "uint8") return PlyType::kUint8;
  if (t == "short" || t == "int16") return PlyType::kInt16;
  if (t == "ushort" || t == "uint16") return PlyType::kUint16;
  if (t == "int" || t == "int32") return PlyType::kInt32;
  if (t == "uint" || t == "uint32") return PlyType::kUint32;
  if (t == "float" || t == "float32") return PlyType::kFloat32;
  if (t == "double" || t == "float64") return PlyType::kFloat64;
  return std::nullopt;
}

size_t plyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool isList = false;
  PlyType countType = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kLittle, kBig };

// Reads the values of the PLY body one at a time, in ascii or binary.
class PlyCursor {
 public:
  PlyCursor(std::string_view body, size_t bodyOffset, PlyFormat format, const std::string& source)
      : m_body(body),
        m_offset(bodyOffset),
        m_format(format),
        m_source(source),
        m_text(body, source, false) {}

  double value(PlyType type, const std::string& what) {
    if (m_format == PlyFormat::kAscii) {
      while (m_token >= m_text.tokenCount()) {
        if (!m_text.nextLine()) {
          std::ostringstream msg;
          msg << m_source << ": unexpected end of file, expected " << what;
          throw std::runtime_error(msg.str());
        }
        m_token = 0;
      }
      // Line numbers in the body count from the end of the header.
      const bool isFloat = type == PlyType::kFloat32 || type == PlyType::kFloat64;
      return isFloat ? m_text.number(m_token++, what, false)
                     : double(m_text.integer(m_token++, what, kMinInt, kMaxInt));
    }
    const size_t size = plyTypeSize(type);
    if (m_pos + size > m_body.size())
      failAt(m_source, m_offset + m_pos, "unexpected end of file, expected " + what);
    unsigned char b[8];
    std::memcpy(b, m_body.data() + m_pos, size);
    if (m_format == PlyFormat::kBig) std::reverse(b, b + size);
    m_pos += size;
    switch (type) {
      case PlyType::kInt8:
        return double(int8_t(b[0]));
      case PlyType::kUint8:
        return double(b[0]);
      case PlyType::kInt16: {
        int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::kUint16: {
        uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::kInt32: {
        int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kUint32: {
        uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kFloat32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kFloat64: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    }
    return 0.0;
  }

  /// Bytes from the next value on (ascii: from the start of the current line).
  size_t bytesLeft() const {
    if (m_format != PlyFormat::kAscii) return m_body.size() - m_pos;
    return m_token < m_text.tokenCount() ? m_body.size() - m_text.lineStart() : m_text.bytesLeft();
  }
  [[noreturn]] void fail(const std::string& what) const {
    if (m_format == PlyFormat::kAscii) {
      std::ostringstream msg;
      msg << what << " (body line " << m_text.lineNumber() << ")";
      failAt(m_source, m_offset + m_text.offset(), msg.str());
    }
    failAt(m_source, m_offset + m_pos, what);
  }
  bool atEnd() {
    if (m_format != PlyFormat::kAscii) return m_pos == m_body.size();
    while (m_token >= m_text.tokenCount()) {
      if (!m_text.nextLine()) return true;
      m_token = 0;
    }
    return false;
  }

 private:
  std::string_view m_body;
  size_t m_offset;
  PlyFormat m_format;
  const std::string& m_source;
  TextReader m_text;
  size_t m_token = 0;
  size_t m_pos = 0;
};

Surface parsePly(std::string_view bytes, const std::string& source) {
  const size_t endHeader = bytes.find("end_header");
  if (bytes.substr(0, 3) != "ply") failAt(source, 0, "not a PLY file (no 'ply' magic)");
  if (endHeader == std::string_view::npos) failAt(source, 0, "no 'end_header' line");
  size_t bodyStart = bytes.find('\n', endHeader);
  bodyStart = bodyStart == std::string_view::npos ? bytes.size() : bodyStart + 1;
  TextReader h(bytes.substr(0, endHeader + 10), source, false);
  h.requireLine("'ply'");
  std::optional<PlyFormat> format;
  std::vector<PlyElement> elements;
  while (h.nextLine()) {
    const std::string_view key = h.tokens()[0];
    if (key == "comment" || key == "obj_info" || key == "end_header") continue;
    if (key == "format") {
      h.requireTokens(3, "format");
      const std::string_view f = h.tokens()[1];
      if (f == "ascii")
        format = PlyFormat::kAscii;
      else if (f == "binary_little_endian")
        format = PlyFormat::kLittle;
      else if (f == "binary_big_endian")
        format = PlyFormat::kBig;
      else
        h.fail("unknown PLY format '" + std::string(f) + "'");
    } else if (key == "element") {
      h.requireTokens(3, "element");
      elements.push_back(
          {std::string(h.tokens()[1]), uint64_t(h.integer(2, "element count", 0, kMaxCount)), {}});
    } else if (key == "property") {
      if (elements.empty()) h.fail("property before any element");
      PlyProperty p;
      if (h.tokenCount() >= 2 && h.tokens()[1] == "list") {
        h.requireTokens(5, "property list");
        const auto ct = parsePlyType(h.tokens()[2]);
        const auto it = parsePlyType(h.tokens()[3]);
        if (!ct || !it) h.fail("unknown property type");
        if (*ct == PlyType::kFloat32 || *ct == PlyType::kFloat64)
          h.fail("a list count must be an integer type");
        p = {std::string(h.tokens()[4]), *it, true, *ct};
      } else {
        h.requireTokens(3, "property");
        const auto t = parsePlyType(h.tokens()[1]);
        if (!t) h.fail("unknown property type '" + std::string(h.tokens()[1]) + "'");
        p = {std::string(h.tokens()[2]), *t, false, PlyType::kUint8};
      }
      elements.back().properties.push_back(p);
    } else {
      h.fail("unknown header line '" + std::string(key) + "'");
    }
  }
  if (!format) failAt(source, 0, "no 'format' line in the header");

  PlyCursor c(bytes.substr(bodyStart), bodyStart, *format, source);
  Surface s;
  bool haveVertices = false, haveFaces = false;
  std::vector<uint32_t> poly;
  for (const PlyElement& e : elements) {
    uint64_t minBytes = 0;
    for (const auto& p : e.properties)
      minBytes += *format == PlyFormat::kAscii ? 2 : plyTypeSize(p.isList ? p.countType : p.type);
    checkCountFits(e.count, std::max<uint64_t>(minBytes, 1), c.bytesLeft() + 1,
                   "'" + e.name + "' elements", source);
    const bool isVertex = e.name == "vertex";
    const bool isFace = e.name == "face";
    int xyz[3] = {-1, -1, -1};
    int indices = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const auto& p = e.properties[k];
      if (isVertex && !p.isList && (p.name == "x" || p.name == "y" || p.name == "z"))
        xyz[p.name[0] - 'x'] = int(k);
      if (isFace && p.isList && (p.name == "vertex_indices" || p.name == "vertex_index"))
        indices = int(k);
    }
    if (isVertex) {
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
        failAt(source, 0, "element 'vertex' lacks an x, y or z property");
      s.points.resize(size_t(e.count));
      haveVertices = true;
    }
    if (isFace) {
      if (indices < 0) failAt(source, 0, "element 'face' has no 'vertex_indices' list");
      haveFaces = true;
    }
    for (uint64_t i = 0; i < e.count; ++i) {
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        const std::string what = e.name + " " + std::to_string(i) + " '" + p.name + "'";
        if (!p.isList) {
          const double v = c.value(p.type, what);
          if (isVertex && (int(k) == xyz[0] || int(k) == xyz[1] || int(k) == xyz[2])) {
            if (!std::isfinite(v)) c.fail(what + " is not finite");
            s.points[i][p.name[0] - 'x'] = v;
          }
          continue;
        }
        const double n = c.value(p.countType, what + " count");
        const size_t itemBytes = *format == PlyFormat::kAscii ? 2 : plyTypeSize(p.type);
        if (n < 0 || n > double(c.bytesLeft() + 1) / double(itemBytes))
          c.fail(what + " count " + std::to_string(int64_t(n)) +
                 " is negative or exceeds the data");
        const bool keep = isFace && int(k) == indices;
        if (keep) poly.resize(size_t(n));
        for (size_t j = 0; j < size_t(n); ++j) {
          const double v = c.value(p.type, what + " item");
          if (!keep) continue;
          if (!(v >= 0 && v < double(s.points.size())) || v != std::floor(v)) {
            std::ostringstream msg;
            msg << what << ": vertex index " << v << " is out of range (0.." << s.points.size()
                << ")";
            c.fail(msg.str());
          }
          poly[j] = uint32_t(v);
        }
        if (keep) {
          checkPolygon(poly, [&](const std::string& m) { c.fail(what + ": " + m); });
          addFan(s, poly);
        }
      }
    }
  }
  if (!haveVertices || !haveFaces)
    failAt(source, 0, "a PLY surface needs 'vertex' and 'face' elements");
  if (!c.atEnd()) c.fail("more data than the header's elements");
  return s;
}

// ---- TetGen .poly / .smesh ----------------------------------------------------------------

uint32_t plcIndex(const TextReader& r, size_t token, const TetGenFiles& nodes) {
  const int64_t n = r.integer(token, "vertex", kMinInt, kMaxInt);
  const int64_t i = n - nodes.firstIndex;
  if (i < 0 || i >= int64_t(nodes.points.size())) {
    std::ostringstream msg;
    msg << "vertex " << n << " is out of range: there are " << nodes.points.size()
        << " points numbered from " << nodes.firstIndex;
    r.fail(msg.str());
  }
  return uint32_t(i);
}

// Polygon line "<#corners> c1 … cN [marker]" starting at token `first`.
std::vector<uint32_t> readPolygon(const TextReader& r, size_t first, const TetGenFiles& nodes) {
  const int64_t n = r.integer(first, "corner count", 1, 1 << 20);
  r.requireTokens(first + 1 + size_t(n), "a polygon of " + std::to_string(n) + " corners");
  std::vector<uint32_t> poly(static_cast<size_t>(n));
  for (int64_t k = 0; k < n; ++k) poly[k] = plcIndex(r, first + 1 + k, nodes);
  return poly;
}

glm::dvec3 readPoint(const TextReader& r, const std::string& what) {
  r.requireTokens(4, what);
  return {r.number(1, what + " x"), r.number(2, what + " y"), r.number(3, what + " z")};
}

Surface parsePlc(std::string_view text, const std::string& source, bool smesh,
                 std::string_view separateNode) {
  TextReader r(text, source);
  TetGenFiles nodes;
  readNodeSection(r, nodes);
  if (nodes.points.empty()) {
    if (separateNode.empty())
      r.fail("the node list is empty (points in a separate .node file, which is not given)");
    TextReader nr(separateNode, source + " (.node)");
    readNodeSection(nr, nodes);
    if (nodes.points.empty()) nr.fail("no points");
  }
  Surface s;
  s.points = nodes.points;

  r.requireLine("the facet header '<#facets> <boundary markers 0|1>'");
  const int64_t nf = r.integer(0, "facet count", 0, kMaxCount);
  const bool markers = r.tokenCount() > 1 && r.integer(1, "boundary marker flag", 0, 1) == 1;
  r.checkCountFits(uint64_t(nf), smesh ? 8 : 10, "facets");
  s.facets.resize(size_t(nf));
  for (int64_t f = 0; f < nf; ++f) {
    SurfaceFacet& facet = s.facets[f];
    r.requireLine("facet " + std::to_string(f));
    if (smesh) {
      facet.polygons.push_back(readPolygon(r, 0, nodes));
      const size_t end = 1 + facet.polygons[0].size();
      if (markers && r.tokenCount() > end)
        facet.marker = int(r.integer(end, "boundary marker", INT32_MIN, INT32_MAX));
      continue;
    }
    const int64_t np = r.integer(0, "polygon count", 0, kMaxCount);
    const int64_t nh = r.tokenCount() > 1 ? r.integer(1, "hole count", 0, kMaxCount) : 0;
    if (markers && r.tokenCount() > 2)
      facet.marker = int(r.integer(2, "boundary marker", INT32_MIN, INT32_MAX));
    r.checkCountFits(uint64_t(np) + uint64_t(nh), 4, "polygons and holes");
    for (int64_t p = 0; p < np; ++p) {
      r.requireLine("polygon " + std::to_string(p) + " of facet " + std::to_string(f));
      facet.polygons.push_back(readPolygon(r, 0, nodes));
    }
    for (int64_t h = 0; h < nh; ++h) {
      r.requireLine("hole " + std::to_string(h) + " of facet " + std::to_string(f));
      facet.holes.push_back(readPoint(r, "facet hole"));
    }
  }
  // Volume holes and regions: optional at the end of the file, as TetGen reads them.
  if (r.nextLine()) {
    const int64_t nh = r.integer(0, "hole count", 0, kMaxCount);
    r.checkCountFits(uint64_t(nh), 8, "holes");
    for (int64_t h = 0; h < nh; ++h) {
      r.requireLine("hole " + std::to_string(h));
      s.holes.push_back(readPoint(r, "hole"));
    }
    if (r.nextLine()) {
      const int64_t nr = r.integer(0, "region count", 0, kMaxCount);
      r.checkCountFits(uint64_t(nr), 10, "regions");
      for (int64_t i = 0; i < nr; ++i) {
        r.requireLine("region " + std::to_string(i));
        r.requireTokens(5, "a region '<#> <x> <y> <z> <attribute> [max volume]'");
        SurfaceRegion region;
        region.point = readPoint(r, "region");
        region.attribute = r.number(4, "region attribute");
        if (r.tokenCount() > 5) region.maxVolume = r.number(5, "region maximum volume");
        s.regions.push_back(region);
      }
      if (r.nextLine()) r.fail("unexpected data after the region list");
    }
  }
  return s;
}

}  // namespace

std::optional<SurfaceFormat> surfaceFormatOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".off") return SurfaceFormat::kOff;
  if (ext == ".stl") return SurfaceFormat::kStl;
  if (ext == ".ply") return SurfaceFormat::kPly;
  if (ext == ".poly") return SurfaceFormat::kPoly;
  if (ext == ".smesh") return SurfaceFormat::kSmesh;
  return std::nullopt;
}

Surface parseSurface(std::string_view bytes, SurfaceFormat format, const std::string& source,
                     std::string_view separateNode) {
  Surface s;
  switch (format) {
    case SurfaceFormat::kOff:
      s = parseOff(bytes, source);
      break;
    case SurfaceFormat::kStl:
      s = parseStl(bytes, source);
      break;
    case SurfaceFormat::kPly:
      s = parsePly(bytes, source);
      break;
    case SurfaceFormat::kPoly:
      s = parsePlc(bytes, source, false, separateNode);
      break;
    case SurfaceFormat::kSmesh:
      s = parsePlc(bytes, source, true, separateNode);
      break;
  }
  try {
    s.validate(source);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return s;
}

Surface readSurface(const std::string& path) {
  const auto format = surfaceFormatOf(path);
  if (!format)
    throw std::runtime_error(path + ": not a surface file (.off .stl .ply .poly .smesh)");
  const std::string bytes = readFileBytes(path);
  std::string node;
  if (*format == SurfaceFormat::kPoly || *format == SurfaceFormat::kSmesh) {
    std::filesystem::path nodePath = path;
    nodePath.replace_extension(".node");
    // Only needed when the node list is empty; cheap to check by reading it lazily.
    TextReader r(bytes, path);
    if (r.nextLine() && r.tokens()[0] == "0" && std::filesystem::exists(nodePath))
      node = readFileBytes(nodePath.string());
  }
  return parseSurface(bytes, *format, path, node);
}

}  // namespace tet
