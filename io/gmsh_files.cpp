// SPDX-License-Identifier: AGPL-3.0-or-later
// Gmsh .msh (2.2, 4.1; ASCII and binary) and Medit .mesh, parsed here rather than through
// Gmsh's library: libgmsh 4.8 aborts ("double free or corruption") on a lying element
// count and attempts gigabyte allocations on a lying node count (README, "Gmsh and Medit").
// The tests cross-check this parser against libgmsh on files the gmsh program and meshio
// wrote.
#include "io/gmsh_files.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "io/vtk_dataset.h"
#include "mesh/cell_split.h"

namespace tet {
namespace {

constexpr int64_t kMaxCount = 0xFFFFFFFEll;  // indices are uint32_t
constexpr int64_t kMaxInt = std::numeric_limits<int32_t>::max();
constexpr int64_t kMaxTag = std::numeric_limits<int64_t>::max();

// A token shown in an error message: at most 40 characters, control bytes as '?', so
// that a binary file's garbage still gives one readable line.
std::string shown(std::string_view text) {
  std::string out(text.substr(0, 40));
  for (char& ch : out)
    if (static_cast<unsigned char>(ch) < 32 || static_cast<unsigned char>(ch) > 126) ch = '?';
  if (text.size() > 40) out += "...";
  return out;
}

bool equalsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// Reads whitespace-separated tokens and, for binary sections, raw little-endian values
// from bytes held in memory. Every error names the source and the line (text) or the byte
// offset (once `binary` is set) of the item at fault.
class Cursor {
 public:
  Cursor(std::string_view bytes, std::string source, bool hashComments)
      : m_bytes(bytes), m_source(std::move(source)), m_hashComments(hashComments) {}

  bool binary = false;

  // Skips white space (and # comments); false at the end of the bytes.
  bool more() {
    skipSpace();
    return m_pos < m_bytes.size();
  }

  std::string_view token(std::string_view what) {
    skipSpace();
    m_mark = m_pos;
    if (m_pos >= m_bytes.size()) fail("unexpected end of file, expected " + std::string(what));
    const size_t start = m_pos;
    while (m_pos < m_bytes.size() && !isSpace(m_bytes[m_pos])) ++m_pos;
    return m_bytes.substr(start, m_pos - start);
  }

  int64_t integer(std::string_view what, int64_t lo, int64_t hi) {
    const std::string_view t = token(what);
    int64_t value = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec == std::errc::result_out_of_range) outOfRange(what, t, lo, hi);
    if (ec != std::errc() || end != t.data() + t.size())
      fail(std::string(what) + " '" + shown(t) + "' is not an integer");
    if (value < lo || value > hi) outOfRange(what, t, lo, hi);
    return value;
  }

  double real(std::string_view what, bool finite) {
    std::string_view t = token(what);
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec != std::errc() || end != t.data() + t.size())
      fail(std::string(what) + " '" + shown(t) + "' is not a number");
    if (finite && !std::isfinite(value))
      fail(std::string(what) + " is " + shown(t) + " (coordinates must be finite)");
    return value;
  }

  // The rest of the current line (from the next non-blank byte), '\r' dropped; moves
  // past its end.
  std::string_view restOfLine() {
    while (m_pos < m_bytes.size() && (m_bytes[m_pos] == ' ' || m_bytes[m_pos] == '\t')) ++m_pos;
    m_mark = m_pos;
    const size_t start = m_pos;
    while (m_pos < m_bytes.size() && m_bytes[m_pos] != '\n') ++m_pos;
    std::string_view line = m_bytes.substr(start, m_pos - start);
    if (m_pos < m_bytes.size()) ++m_pos;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
    return line;
  }

  // Moves just past the next '\n' (binary data starts on the line after its header).
  void skipPastNewline() { restOfLine(); }

  template <class T>
  T raw(std::string_view what) {
    m_mark = m_pos;
    if (m_bytes.size() - m_pos < sizeof(T))
      fail("unexpected end of file in the binary " + std::string(what));
    T value;
    std::memcpy(&value, m_bytes.data() + m_pos, sizeof(T));
    m_pos += sizeof(T);
    return value;
  }

  void expect(std::string_view word) {
    const std::string_view t = token(word);
    if (t != word) fail("expected " + std::string(word) + ", found '" + shown(t) + "'");
  }

  // Fails unless `count` records of at least `bytesEach` bytes fit in what is left.
  void checkFits(uint64_t count, uint64_t bytesEach, const std::string& what) {
    const uint64_t left = m_bytes.size() - m_pos;
    if (bytesEach > 0 && count > left / bytesEach) {
      std::ostringstream msg;
      msg << "header says " << count << " " << what << ", but only " << left
          << " bytes are left in the file";
      fail(msg.str());
    }
  }

  // Skips to the end of the section started by `$name`, past its `$Endname`.
  void skipSection(std::string_view name) {
    const std::string end = "$End" + std::string(name.substr(1));
    const size_t at = m_bytes.find(end, m_pos);
    if (at == std::string_view::npos) fail("no " + end + " after " + std::string(name));
    m_pos = at + end.size();
  }

  [[noreturn]] void fail(const std::string& what) const {
    std::ostringstream msg;
    if (binary) {
      msg << m_source << ": byte " << m_mark << ": " << what;
    } else {
      const size_t line = 1 + size_t(std::count(m_bytes.begin(), m_bytes.begin() + m_mark, '\n'));
      msg << m_source << ":" << line << ": " << what;
    }
    throw std::runtime_error(msg.str());
  }

  [[noreturn]] void outOfRange(std::string_view what, std::string_view t, int64_t lo, int64_t hi) {
    std::ostringstream msg;
    msg << what << " " << shown(t) << " is out of range [" << lo << ", " << hi << "]";
    fail(msg.str());
  }

 private:
  static bool isSpace(char ch) {
    return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '\f' || ch == '\v';
  }
  void skipSpace() {
    while (m_pos < m_bytes.size()) {
      if (isSpace(m_bytes[m_pos])) {
        ++m_pos;
      } else if (m_hashComments && m_bytes[m_pos] == '#') {
        while (m_pos < m_bytes.size() && m_bytes[m_pos] != '\n') ++m_pos;
      } else {
        break;
      }
    }
  }

  std::string_view m_bytes;
  std::string m_source;
  bool m_hashComments;
  size_t m_pos = 0;
  size_t m_mark = 0;
};

// The kinds of volume cell, by the number of corners a split needs.
enum class Volume { None, Tet, Hexahedron, Prism, Pyramid };

struct ElementType {
  int nodes = 0;  // 0: unknown type
  Volume volume = Volume::None;
};

// Gmsh's element types (gmsh.info, "MSH file format"): node counts, and which are volume
// cells. Higher-order cells list their corners first, so they are read by their corners.
ElementType elementType(int64_t type) {
  switch (type) {
    case 1:
      return {2};
    case 2:
      return {3};
    case 3:
      return {4};
    case 4:
      return {4, Volume::Tet};
    case 5:
      return {8, Volume::Hexahedron};
    case 6:
      return {6, Volume::Prism};
    case 7:
      return {5, Volume::Pyramid};
    case 8:
      return {3};
    case 9:
      return {6};
    case 10:
      return {9};
    case 11:
      return {10, Volume::Tet};
    case 12:
      return {27, Volume::Hexahedron};
    case 13:
      return {18, Volume::Prism};
    case 14:
      return {14, Volume::Pyramid};
    case 15:
      return {1};
    case 16:
      return {8};
    case 17:
      return {20, Volume::Hexahedron};
    case 18:
      return {15, Volume::Prism};
    case 19:
      return {13, Volume::Pyramid};
    case 20:
      return {9};
    case 21:
      return {10};
    case 22:
      return {12};
    case 23:
      return {15};
    case 24:
      return {15};
    case 25:
      return {21};
    case 26:
      return {4};
    case 27:
      return {5};
    case 28:
      return {6};
    case 29:
      return {20, Volume::Tet};
    case 30:
      return {35, Volume::Tet};
    case 31:
      return {56, Volume::Tet};
    case 92:
      return {64, Volume::Hexahedron};
    case 93:
      return {125, Volume::Hexahedron};
    default:
      return {};
  }
}

// Tets one cell of kind `v` splits into.
size_t tetsPerCell(Volume v) {
  switch (v) {
    case Volume::Tet:
      return 1;
    case Volume::Hexahedron:
      return 6;
    case Volume::Prism:
      return 3;
    case Volume::Pyramid:
      return 2;
    default:
      return 0;
  }
}

// Makes room for `cells` more cells of kind `v` (a block whose size the file has already
// vouched for), growing geometrically so that many small blocks stay linear.
void reserveCells(GmshMesh& out, Volume v, uint64_t cells) {
  const size_t need = out.tets.size() + size_t(cells) * tetsPerCell(v);
  if (need <= out.tets.capacity()) return;
  const size_t grown = std::max(need, 2 * out.tets.capacity());
  out.tets.reserve(grown);
  out.tetRegion.reserve(grown);
  out.tetCell.reserve(grown);
}

int cornerCount(Volume v) {
  switch (v) {
    case Volume::Tet:
      return 4;
    case Volume::Hexahedron:
      return 8;
    case Volume::Prism:
      return 6;
    case Volume::Pyramid:
      return 5;
    default:
      return 0;
  }
}

// Node tag → 0-based index: a dense table when the tags are compact enough (at most 4
// slots per node), else a sorted list searched by bisection.
class NodeTable {
 public:
  void build(const std::vector<uint64_t>& tags, Cursor& c) {
    uint64_t maxTag = 0;
    for (uint64_t t : tags) maxTag = std::max(maxTag, t);
    if (maxTag <= 4 * uint64_t(tags.size()) + 1024) {
      m_dense.assign(size_t(maxTag) + 1, kNone);
      for (size_t i = 0; i < tags.size(); ++i) {
        if (m_dense[tags[i]] != kNone) duplicate(c, tags[i]);
        m_dense[tags[i]] = uint32_t(i);
      }
      return;
    }
    m_sorted.resize(tags.size());
    for (size_t i = 0; i < tags.size(); ++i) m_sorted[i] = {tags[i], uint32_t(i)};
    std::sort(m_sorted.begin(), m_sorted.end());
    for (size_t i = 1; i < m_sorted.size(); ++i)
      if (m_sorted[i].first == m_sorted[i - 1].first) duplicate(c, m_sorted[i].first);
  }

  // kNone when `tag` is not a node.
  uint32_t find(int64_t tag) const {
    if (tag < 0) return kNone;
    const uint64_t t = uint64_t(tag);
    if (!m_sorted.empty()) {
      const auto it = std::lower_bound(m_sorted.begin(), m_sorted.end(), std::make_pair(t, 0u));
      return it != m_sorted.end() && it->first == t ? it->second : kNone;
    }
    return t < m_dense.size() ? m_dense[t] : kNone;
  }

  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

 private:
  [[noreturn]] static void duplicate(Cursor& c, uint64_t tag) {
    c.fail("node tag " + std::to_string(tag) + " appears twice in $Nodes");
  }
  std::vector<uint32_t> m_dense;
  std::vector<std::pair<uint64_t, uint32_t>> m_sorted;
};

// Splits one volume cell with its corners' indices into tets of region `region`.
void appendCell(Volume kind, const uint32_t* v, int region, GmshMesh& out) {
  switch (kind) {
    case Volume::Tet:
      out.tets.push_back({v[0], v[1], v[2], v[3]});
      break;
    case Volume::Hexahedron:
      splitHexahedron({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]}, out.tets);
      break;
    case Volume::Prism:
      // Gmsh's prism has the normal of triangle 0,1,2 pointing into the cell, VTK's wedge
      // (which splitWedge numbers) out of it: swap 1↔2 and 4↔5, so that a positive prism
      // gives positive tets (meshio converts the same way).
      splitWedge({v[0], v[2], v[1], v[3], v[5], v[4]}, out.tets);
      break;
    case Volume::Pyramid:
      splitPyramid({v[0], v[1], v[2], v[3], v[4]}, out.tets);
      break;
    case Volume::None:
      return;
  }
  out.tetRegion.resize(out.tets.size(), region);
  out.tetCell.resize(out.tets.size(), uint32_t(out.cellCount));
  ++out.cellCount;
}

// The state of one .msh parse.
class MshParser {
 public:
  MshParser(std::string_view bytes, const std::string& source)
      : m_c(bytes, source, false), m_sparseBudget(bytes.size()) {}

  GmshMesh parse() {
    bool first = true;
    while (m_c.more()) {
      const std::string_view name = m_c.token("a section name");
      if (first && name != "$MeshFormat")
        m_c.fail("not a Gmsh .msh file: it must start with $MeshFormat, found '" + shown(name) +
                 "'");
      first = false;
      if (name.empty() || name[0] != '$')
        m_c.fail("expected a section name ($...), found '" + shown(name) + "'");
      // A 4.1 binary section's data starts on the line after its name.
      const bool binary4 = m_binary && m_version == 4 &&
                           (name == "$Entities" || name == "$Nodes" || name == "$Elements");
      if (binary4) m_c.skipPastNewline();
      if (name == "$MeshFormat") {
        readFormat();
      } else if (name == "$PhysicalNames") {
        readPhysicalNames();
      } else if (name == "$Entities" && m_version == 4) {
        readEntities();
      } else if (name == "$Nodes") {
        if (m_haveNodes) m_c.fail("a second $Nodes section");
        m_version == 4 ? readNodes4() : readNodes2();
        m_table.build(m_tags, m_c);
        m_sparseBudget += 9 * uint64_t(m_out.points.size());
        m_haveNodes = true;
      } else if (name == "$Elements") {
        if (!m_haveNodes) m_c.fail("$Elements before $Nodes");
        if (m_haveElements) m_c.fail("a second $Elements section");
        m_version == 4 ? readElements4() : readElements2();
        m_haveElements = true;
      } else if (name == "$NodeData") {
        if (!m_haveNodes) m_c.fail("$NodeData before $Nodes");
        readNodeData();
      } else if (name == "$ElementData") {
        if (!m_haveElements) m_c.fail("$ElementData before $Elements");
        readElementData();
      } else {
        m_c.skipSection(name);
      }
    }
    if (first) m_c.fail("empty file (a .msh file starts with $MeshFormat)");
    if (!m_haveNodes) m_c.fail("no $Nodes section");
    if (!m_haveElements) m_c.fail("no $Elements section");
    m_out.nodeTags = std::move(m_tags);
    return std::move(m_out);
  }

 private:
  void readFormat() {
    const std::string_view version = m_c.token("the format version");
    if (version == "2" || version == "2.0" || version == "2.1" || version == "2.2") {
      m_version = 2;
    } else if (version == "4.1") {
      m_version = 4;
    } else if (version == "4" || version == "4.0") {
      m_c.fail(
          "MSH version 4.0 is not read (2.2 and 4.1 are; 'gmsh FILE -save -format msh41' "
          "converts)");
    } else {
      m_c.fail("unknown MSH version '" + shown(version) + "' (2.2 and 4.1 are read)");
    }
    m_binary = m_c.integer("the file type (0 ASCII, 1 binary)", 0, 1) == 1;
    m_dataSize = int(m_c.integer("the data size", 4, 8));
    if (m_version == 2 ? m_dataSize != 8 : m_dataSize != 4 && m_dataSize != 8)
      m_c.fail("data size " + std::to_string(m_dataSize) + " (expected " +
               (m_version == 2 ? "8" : "4 or 8") + ")");
    if (m_binary) {
      m_c.skipPastNewline();
      m_c.binary = true;  // errors name byte offsets from here on
      const int32_t one = m_c.raw<int32_t>("endianness check");
      if (one != 1) {
        m_c.fail(one == 0x01000000
                     ? "a big-endian binary file (only little-endian is read)"
                     : "binary endianness check is " + std::to_string(one) + ", expected 1");
      }
    }
    m_c.expect("$EndMeshFormat");
  }

  void readPhysicalNames() {
    const int64_t count = m_c.integer("physical name count", 0, kMaxInt);
    m_c.checkFits(uint64_t(count), 4, "physical names");
    for (int64_t i = 0; i < count; ++i) {
      const int64_t dim = m_c.integer("physical dimension", 0, 3);
      const int64_t tag = m_c.integer("physical tag", -kMaxInt, kMaxInt);
      std::string_view name = m_c.restOfLine();
      if (name.size() >= 2 && name.front() == '"' && name.back() == '"')
        name = name.substr(1, name.size() - 2);
      if (dim == 3) m_out.regionNames[int(tag)] = std::string(name);
    }
    m_c.expect("$EndPhysicalNames");
  }

  // A size_t field of a 4.1 file: a text integer, or dataSize raw bytes.
  int64_t size(std::string_view what, int64_t hi = kMaxCount) {
    if (!m_binary) return m_c.integer(what, 0, hi);
    const uint64_t v = m_dataSize == 8 ? m_c.raw<uint64_t>(what) : m_c.raw<uint32_t>(what);
    if (v > uint64_t(hi)) {
      std::ostringstream msg;
      msg << what << " " << v << " is out of range [0, " << hi << "]";
      m_c.fail(msg.str());
    }
    return int64_t(v);
  }

  // An int field: text, or 4 raw bytes.
  int64_t int32(std::string_view what, int64_t lo = -kMaxInt, int64_t hi = kMaxInt) {
    if (!m_binary) return m_c.integer(what, lo, hi);
    const int32_t v = m_c.raw<int32_t>(what);
    if (v < lo || v > hi) {
      std::ostringstream msg;
      msg << what << " " << v << " is out of range [" << lo << ", " << hi << "]";
      m_c.fail(msg.str());
    }
    return v;
  }

  double real(std::string_view what, bool finite) {
    if (!m_binary) return m_c.real(what, finite);
    const double v = m_c.raw<double>(what);
    if (finite && !std::isfinite(v)) m_c.fail(std::string(what) + " is not finite");
    return v;
  }

  void readEntities() {
    int64_t counts[4];
    for (auto& n : counts) n = size("entity count");
    for (int dim = 0; dim < 4; ++dim) {
      m_c.checkFits(uint64_t(counts[dim]), m_binary ? 4 + 24 + m_dataSize : 8, "entities");
      for (int64_t e = 0; e < counts[dim]; ++e) {
        const int64_t tag = int32("entity tag");
        for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) real("bounding box", false);
        const int64_t physicals = size("physical tag count");
        m_c.checkFits(uint64_t(physicals), m_binary ? 4 : 2, "physical tags");
        int64_t physical = 0;
        for (int64_t p = 0; p < physicals; ++p) {
          const int64_t t = int32("physical tag");
          if (p == 0) physical = t;
        }
        if (dim == 3) m_volumeRegion[int(tag)] = int(physical);
        if (dim > 0) {
          const int64_t bounding = size("bounding entity count");
          m_c.checkFits(uint64_t(bounding), m_binary ? 4 : 2, "bounding entities");
          for (int64_t b = 0; b < bounding; ++b) int32("bounding entity tag");
        }
      }
    }
    m_c.expect("$EndEntities");
  }

  void readPoint(uint64_t tag, size_t index) {
    glm::dvec3& p = m_out.points[index];
    for (int k = 0; k < 3; ++k) {
      p[k] = real("node coordinate", false);
      if (!std::isfinite(p[k]))
        m_c.fail("node " + std::to_string(tag) + " has a non-finite coordinate (" +
                 std::to_string(p[k]) + ")");
    }
  }

  void readNodes2() {
    const int64_t count = m_c.integer("node count", 0, kMaxCount);
    if (m_binary) m_c.skipPastNewline();
    m_c.checkFits(uint64_t(count), m_binary ? 28 : 8, "nodes");
    m_tags.resize(size_t(count));
    m_out.points.resize(size_t(count));
    for (int64_t i = 0; i < count; ++i) {
      m_tags[i] = uint64_t(m_binary ? int32("node tag", 0) : m_c.integer("node tag", 0, kMaxTag));
      readPoint(m_tags[i], size_t(i));
    }
    m_c.expect("$EndNodes");
  }

  void readNodes4() {
    const int64_t blocks = size("node block count");
    const int64_t count = size("node count");
    size("minimum node tag", kMaxTag);
    size("maximum node tag", kMaxTag);
    m_c.checkFits(uint64_t(count), m_binary ? m_dataSize + 24 : 8, "nodes");
    m_c.checkFits(uint64_t(blocks), m_binary ? 12 + m_dataSize : 8, "node blocks");
    m_tags.resize(size_t(count));
    m_out.points.resize(size_t(count));
    int64_t done = 0;
    for (int64_t b = 0; b < blocks; ++b) {
      const int64_t dim = int32("entity dimension", 0, 3);
      int32("entity tag");
      const int64_t parametric = int32("parametric flag", 0, 1);
      const int64_t n = size("nodes in block", count - done);
      for (int64_t i = 0; i < n; ++i) m_tags[done + i] = uint64_t(size("node tag", kMaxTag));
      for (int64_t i = 0; i < n; ++i) {
        readPoint(m_tags[done + i], size_t(done + i));
        for (int64_t k = 0; k < (parametric ? dim : 0); ++k) real("parametric coordinate", false);
      }
      done += n;
    }
    if (done != count) {
      std::ostringstream msg;
      msg << "$Nodes header says " << count << " nodes, its blocks hold " << done;
      m_c.fail(msg.str());
    }
    m_c.expect("$EndNodes");
  }

  // Reads the element's `nodes` node tags; a volume cell's corners go into the mesh.
  template <class ReadTag>
  void readElement(int64_t tag, const ElementType& type, int region, ReadTag readTag) {
    uint32_t v[8];
    const int corners = cornerCount(type.volume);
    for (int k = 0; k < type.nodes; ++k) {
      const int64_t node = readTag();
      if (k >= corners) continue;
      v[k] = m_table.find(node);
      if (v[k] == NodeTable::kNone)
        m_c.fail("element " + std::to_string(tag) + " refers to node " + std::to_string(node) +
                 ", which is not in $Nodes");
    }
    if (type.volume == Volume::None) return;
    appendCell(type.volume, v, region, m_out);
    m_out.cellTags.push_back(uint64_t(tag));
  }

  ElementType knownType(int64_t type) {
    const ElementType t = elementType(type);
    if (t.nodes == 0) m_c.fail("element type " + std::to_string(type) + " is not supported");
    return t;
  }

  void readElements2() {
    const int64_t count = m_c.integer("element count", 0, kMaxCount);
    if (m_binary) m_c.skipPastNewline();
    m_c.checkFits(uint64_t(count), 8, "elements");  // "1 15 0 1\n"; binary: 2 ints
    if (!m_binary) {
      for (int64_t e = 0; e < count; ++e) {
        const int64_t tag = m_c.integer("element tag", 0, kMaxTag);
        const ElementType type = knownType(m_c.integer("element type", 1, kMaxInt));
        const int64_t tagCount = m_c.integer("element tag count", 0, 100);
        int region = 0;
        for (int64_t k = 0; k < tagCount; ++k) {
          const int64_t t = m_c.integer("element tag", -kMaxInt, kMaxInt);
          if (k == 0) region = int(t);
        }
        readElement(tag, type, region, [&] { return m_c.integer("node tag", 0, kMaxTag); });
      }
    } else {
      for (int64_t done = 0; done < count;) {
        const ElementType type = knownType(int32("element type", 1));
        const int64_t n = int32("elements in block", 1, count - done);
        const int64_t tagCount = int32("element tag count", 0, 100);
        m_c.checkFits(uint64_t(n), 4 * uint64_t(1 + tagCount + type.nodes), "elements");
        reserveCells(m_out, type.volume, uint64_t(n));
        for (int64_t e = 0; e < n; ++e) {
          const int64_t tag = int32("element tag", 0);
          int region = 0;
          for (int64_t k = 0; k < tagCount; ++k) {
            const int64_t t = int32("element tag");
            if (k == 0) region = int(t);
          }
          readElement(tag, type, region, [&] { return int32("node tag", 0); });
        }
        done += n;
      }
    }
    m_c.expect("$EndElements");
  }

  void readElements4() {
    const int64_t blocks = size("element block count");
    const int64_t count = size("element count");
    size("minimum element tag", kMaxTag);
    size("maximum element tag", kMaxTag);
    m_c.checkFits(uint64_t(count), m_binary ? 2 * m_dataSize : 4, "elements");
    m_c.checkFits(uint64_t(blocks), m_binary ? 12 + m_dataSize : 8, "element blocks");
    int64_t done = 0;
    for (int64_t b = 0; b < blocks; ++b) {
      int32("entity dimension", 0, 3);
      const int64_t entity = int32("entity tag");
      const ElementType type = knownType(int32("element type", 1));
      const int64_t n = size("elements in block", count - done);
      m_c.checkFits(uint64_t(n), (m_binary ? m_dataSize : 2) * uint64_t(1 + type.nodes),
                    "elements");
      reserveCells(m_out, type.volume, uint64_t(n));
      const auto region = m_volumeRegion.find(int(entity));
      const int r = region == m_volumeRegion.end() ? 0 : region->second;
      for (int64_t e = 0; e < n; ++e) {
        const int64_t tag = size("element tag", kMaxTag);
        readElement(tag, type, r, [&] { return size("node tag", kMaxTag); });
      }
      done += n;
    }
    if (done != count) {
      std::ostringstream msg;
      msg << "$Elements header says " << count << " elements, its blocks hold " << done;
      m_c.fail(msg.str());
    }
    m_c.expect("$EndElements");
  }

  // The header of a $NodeData or $ElementData section (`section`): its name (the first
  // string tag), time step, component count and entry count; the cursor then at the data.
  struct DataHeader {
    std::string name;
    int64_t step = 0, components = 0, entries = 0;
  };
  DataHeader readDataHeader(const std::string& section, const char* entry, const char* fits) {
    // The tags are text, even in a binary file; each string tag is a line of its own.
    const int64_t strings = m_c.integer("string tag count", 0, 100);
    m_c.skipPastNewline();
    DataHeader h;
    for (int64_t k = 0; k < strings; ++k) {
      std::string_view s = m_c.restOfLine();
      if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
      if (k == 0) h.name = std::string(s);
    }
    const int64_t reals = m_c.integer("real tag count", 0, 100);
    for (int64_t k = 0; k < reals; ++k) m_c.real("real tag", false);
    const int64_t ints = m_c.integer("integer tag count", 0, 100);
    if (ints < 3)
      m_c.fail(section + " has " + std::to_string(ints) +
               " integer tags, needs 3 (time step, components, entries)");
    for (int64_t k = 0; k < ints; ++k) {
      if (k == 0) h.step = m_c.integer("time step", -kMaxInt, kMaxInt);
      if (k == 1) h.components = m_c.integer("component count", 1, 9);
      if (k == 2) h.entries = m_c.integer(entry, 0, kMaxCount);
      if (k > 2) m_c.integer("integer tag", std::numeric_limits<int64_t>::min(), kMaxTag);
    }
    if (m_binary) m_c.skipPastNewline();
    m_c.checkFits(uint64_t(h.entries), m_binary ? 4 + 8 * h.components : 2 * (1 + h.components),
                  fits);
    return h;
  }

  // A distinct name for a new section: a repeated one (another time step) gets "_step<N>".
  static std::string uniqueName(std::string name, int64_t step,
                                const std::vector<PointField>& fields, const char* fallback) {
    if (name.empty()) name = fallback + std::to_string(fields.size());
    for (const auto& f : fields)
      if (f.name == name) name += "_step" + std::to_string(step);
    for (const auto& f : fields)
      if (f.name == name) name += "_" + std::to_string(fields.size());
    return name;
  }

  // $ElementData: one value (1, 3 or 9 components) per listed element; the 3-D cells'
  // become a cell array, other elements' (surfaces, lines) are read and dropped. Cells a
  // section does not list hold 0, paid from the same budget as sparse node data.
  void readElementData() {
    const DataHeader h =
        readDataHeader("$ElementData", "element data entry count", "element data entries");
    const std::string name = uniqueName(h.name, h.step, m_out.cellFields, "elementdata");
    const uint64_t cells = m_out.cellCount;
    const uint64_t missing =
        uint64_t(h.entries) < cells ? (cells - uint64_t(h.entries)) * h.components : 0;
    if (missing > m_sparseBudget)
      m_c.fail("$ElementData '" + shown(name) + "' lists " + std::to_string(h.entries) + " of " +
               std::to_string(cells) +
               " cells: too many sparse element data sections for the size of the file");
    m_sparseBudget -= missing;
    if (m_cellByTag.empty() && !m_out.cellTags.empty()) {
      m_cellByTag.resize(m_out.cellTags.size());
      for (size_t i = 0; i < m_out.cellTags.size(); ++i)
        m_cellByTag[i] = {m_out.cellTags[i], uint32_t(i)};
      std::sort(m_cellByTag.begin(), m_cellByTag.end());
    }
    PointField field{name, int(h.components), {}};
    field.values.assign(size_t(cells) * size_t(h.components), 0.0);
    for (int64_t e = 0; e < h.entries; ++e) {
      const int64_t tag =
          m_binary ? int32("element tag", 0) : m_c.integer("element tag", 0, kMaxTag);
      const auto it = std::lower_bound(m_cellByTag.begin(), m_cellByTag.end(),
                                       std::make_pair(uint64_t(tag), 0u));
      const bool cell = it != m_cellByTag.end() && it->first == uint64_t(tag);
      for (int64_t k = 0; k < h.components; ++k) {
        const double v = real("element data value", false);
        if (cell) field.values[size_t(it->second) * size_t(h.components) + size_t(k)] = v;
      }
    }
    m_c.expect("$EndElementData");
    m_out.cellFields.push_back(std::move(field));
  }

  void readNodeData() {
    const DataHeader h =
        readDataHeader("$NodeData", "node data entry count", "node data entries");
    const int64_t components = h.components, entries = h.entries;
    std::string name = uniqueName(h.name, h.step, m_out.fields, "nodedata");
    // A field holds a value for every node, listed or not. Values the file does not list
    // are paid from a budget the size of the file (plus one 9-component field), so that
    // many sparse sections cannot make a small file allocate without bound.
    const uint64_t points = m_out.points.size();
    const uint64_t missing =
        uint64_t(entries) < points ? (points - uint64_t(entries)) * components : 0;
    if (missing > m_sparseBudget)
      m_c.fail("$NodeData '" + shown(name) + "' lists " + std::to_string(entries) + " of " +
               std::to_string(points) +
               " nodes: too many sparse node data sections for the size of the file");
    m_sparseBudget -= missing;
    PointField field{name, int(components), {}};
    field.values.assign(m_out.points.size() * size_t(components), 0.0);
    for (int64_t e = 0; e < entries; ++e) {
      const int64_t node = m_binary ? int32("node tag", 0) : m_c.integer("node tag", 0, kMaxTag);
      const uint32_t i = m_table.find(node);
      if (i == NodeTable::kNone)
        m_c.fail("$NodeData '" + shown(name) + "' has a value for node " + std::to_string(node) +
                 ", which is not in $Nodes");
      for (int64_t k = 0; k < components; ++k)
        field.values[size_t(i) * size_t(components) + size_t(k)] = real("node data value", false);
    }
    m_c.expect("$EndNodeData");
    m_out.fields.push_back(std::move(field));
  }

  Cursor m_c;
  GmshMesh m_out;
  int m_version = 0;
  bool m_binary = false;
  int m_dataSize = 8;
  bool m_haveNodes = false;
  bool m_haveElements = false;
  std::vector<uint64_t> m_tags;
  NodeTable m_table;
  std::map<int, int> m_volumeRegion;  // 4.1: volume entity tag → its first physical tag
  std::vector<std::pair<uint64_t, uint32_t>> m_cellByTag;  // 3-D element tag → cell, sorted
  uint64_t m_sparseBudget;            // node data values that may still go unlisted
};

// Medit keywords: the element sections (corners per record, then a reference) and the
// auxiliary sections skipped (tokens per record).
struct MeditKeyword {
  const char* name;
  int tokens;  // per record, the reference included
  Volume volume;
  bool element;
};

constexpr MeditKeyword kMeditKeywords[] = {
    {"Edges", 3, Volume::None, true},
    {"Triangles", 4, Volume::None, true},
    {"Quadrilaterals", 5, Volume::None, true},
    {"Tetrahedra", 5, Volume::Tet, true},
    {"Prisms", 7, Volume::Prism, true},
    {"Pyramids", 6, Volume::Pyramid, true},
    {"Hexahedra", 9, Volume::Hexahedron, true},
    {"Hexaedra", 9, Volume::Hexahedron, true},
    {"Corners", 1, Volume::None, false},
    {"Ridges", 1, Volume::None, false},
    {"RequiredVertices", 1, Volume::None, false},
    {"RequiredEdges", 1, Volume::None, false},
    {"RequiredTriangles", 1, Volume::None, false},
    {"RequiredQuadrilaterals", 1, Volume::None, false},
    {"Normals", 3, Volume::None, false},
    {"Tangents", 3, Volume::None, false},
    {"NormalAtVertices", 2, Volume::None, false},
    {"TangentAtVertices", 2, Volume::None, false},
    {"NormalAtTriangleVertices", 3, Volume::None, false},
    {"NormalAtQuadrilateralVertices", 3, Volume::None, false},
    {"TangentAtEdges", 3, Volume::None, false},
    {"SubDomainFromMesh", 4, Volume::None, false},
    {"SubDomainFromGeom", 4, Volume::None, false},
    {"VertexOnGeometricVertex", 2, Volume::None, false},
    {"VertexOnGeometricEdge", 3, Volume::None, false},
    {"VertexOnGeometricTriangle", 4, Volume::None, false},
    {"EdgeOnGeometricEdge", 2, Volume::None, false},
};

}  // namespace

GmshMesh parseGmsh(std::string_view bytes, const std::string& source) {
  return MshParser(bytes, source).parse();
}

GmshMesh parseMedit(std::string_view bytes, const std::string& source) {
  Cursor c(bytes, source, true);
  GmshMesh out;
  bool dimensionSeen = false, verticesSeen = false;
  while (c.more()) {
    const std::string_view word = c.token("a keyword");
    if (equalsIgnoringCase(word, "End")) break;
    if (equalsIgnoringCase(word, "MeshVersionFormatted")) {
      c.integer("MeshVersionFormatted", 0, 4);
      continue;
    }
    if (equalsIgnoringCase(word, "Dimension")) {
      const int64_t dim = c.integer("dimension", 0, kMaxInt);
      if (dim != 3) c.fail("dimension " + std::to_string(dim) + " (only 3 is read)");
      dimensionSeen = true;
      continue;
    }
    if (equalsIgnoringCase(word, "Identifier") || equalsIgnoringCase(word, "Geometry")) {
      c.token("its value");
      continue;
    }
    if (equalsIgnoringCase(word, "Vertices")) {
      if (!dimensionSeen) c.fail("Vertices before 'Dimension 3'");
      if (verticesSeen) c.fail("a second Vertices section");
      verticesSeen = true;
      const int64_t count = c.integer("vertex count", 0, kMaxCount);
      c.checkFits(uint64_t(count), 8, "vertices");
      out.points.resize(size_t(count));
      for (int64_t i = 0; i < count; ++i) {
        for (int k = 0; k < 3; ++k) out.points[i][k] = c.real("vertex coordinate", true);
        c.integer("vertex reference", -kMaxTag, kMaxTag);
      }
      continue;
    }
    const MeditKeyword* keyword = nullptr;
    for (const auto& k : kMeditKeywords)
      if (equalsIgnoringCase(word, k.name)) keyword = &k;
    if (!keyword) c.fail("unknown keyword '" + shown(word) + "'");
    if (keyword->element && !verticesSeen) c.fail(std::string(keyword->name) + " before Vertices");
    const int64_t count = c.integer(std::string(keyword->name) + " count", 0, kMaxCount);
    c.checkFits(uint64_t(count), 2 * uint64_t(keyword->tokens), keyword->name);
    for (int64_t e = 0; e < count; ++e) {
      if (!keyword->element) {
        for (int k = 0; k < keyword->tokens; ++k) c.token(keyword->name);
        continue;
      }
      uint32_t v[8];
      for (int k = 0; k + 1 < keyword->tokens; ++k) {
        const int64_t i = c.integer("vertex number", std::numeric_limits<int64_t>::min(), kMaxTag);
        if (i < 1 || i > int64_t(out.points.size()))
          c.fail(std::string(keyword->name) + " " + std::to_string(e + 1) + " refers to vertex " +
                 std::to_string(i) + ", but there are " + std::to_string(out.points.size()) +
                 " vertices numbered from 1");
        if (k < 8) v[k] = uint32_t(i - 1);
      }
      const int64_t ref = c.integer("reference", -kMaxInt, kMaxInt);
      appendCell(keyword->volume, v, int(ref), out);
    }
  }
  if (!verticesSeen) c.fail("no Vertices section");
  out.nodeTags.resize(out.points.size());
  for (size_t i = 0; i < out.nodeTags.size(); ++i) out.nodeTags[i] = i + 1;
  return out;
}

bool isGmshOrMeditPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".msh" || ext == ".mesh";
}

GmshMesh readGmshFile(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  const std::vector<unsigned char> bytes = readWholeFile(path);
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  return ext == ".mesh" ? parseMedit(text, path) : parseGmsh(text, path);
}

std::vector<MeshRegion> meshRegions(const GmshMesh& mesh) {
  std::map<int, MeshRegion> byTag;
  for (size_t t = 0; t < mesh.tets.size(); ++t) {
    MeshRegion& r = byTag[mesh.tetRegion[t]];
    r.tag = mesh.tetRegion[t];
    ++r.tets;
    const Tet& v = mesh.tets[t];
    r.volume += std::abs(orient3d(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]],
                                  mesh.points[v[3]])) /
                6.0;
  }
  std::vector<MeshRegion> out;
  for (auto& [tag, r] : byTag) {
    if (const auto name = mesh.regionNames.find(tag); name != mesh.regionNames.end())
      r.name = name->second;
    out.push_back(std::move(r));
  }
  return out;
}

TetMesh gmshToTetMesh(GmshMesh mesh, const std::string& field, const std::string& source,
                      bool cellToPoint) {
  if (mesh.tets.empty())
    throw std::runtime_error(source + ": no 3-D cells (tetrahedra, hexahedra, prisms or pyramids)");
  MeshArrays arrays;
  arrays.points = std::move(mesh.points);
  arrays.tets = std::move(mesh.tets);
  arrays.tetCell = std::move(mesh.tetCell);
  arrays.cellCount = mesh.cellCount;
  arrays.pointFields = std::move(mesh.fields);
  arrays.cellFields = std::move(mesh.cellFields);
  return meshFromArrays(std::move(arrays), field, cellToPoint, source);
}

TetMesh readGmshMesh(const std::string& path, const std::string& field, bool cellToPoint) {
  return gmshToTetMesh(readGmshFile(path), field, path, cellToPoint);
}

}  // namespace tet
