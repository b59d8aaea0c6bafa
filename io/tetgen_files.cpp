// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/tetgen_files.h"

#include <unistd.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "io/atomic_file.h"
#include "mesh/fresh_memory.h"

namespace tet {
namespace {

constexpr int64_t kMaxCount = 0xFFFFFFFEll;  // indices are uint32_t

std::string fieldName(int k) { return "attribute" + std::to_string(k); }

// Converts a node number in a record to a 0-based index, or fails naming the line.
uint32_t nodeIndex(const TextReader& r, size_t token, const TetGenFiles& files,
                   const std::string& what) {
  const int64_t n = r.integer(token, what, std::numeric_limits<int64_t>::min(),
                              std::numeric_limits<int64_t>::max());
  const int64_t i = n - files.firstIndex;
  if (i < 0 || i >= int64_t(files.points.size())) {
    std::ostringstream msg;
    msg << what << " " << n << " is out of range: there are " << files.points.size()
        << " nodes numbered from " << files.firstIndex;
    r.fail(msg.str());
  }
  return uint32_t(i);
}

// The fast paths (TextReader::FastRecordParser) take only the common form of a record:
// tokens split by separators, node numbers as plain digits; anything else (a comment, a
// sign, a value malformed or out of range, too few tokens) returns 0 and goes to the
// generic path, which parses it or reports the error. They rely on the line's break lying
// inside the text they get, as parseRecords() promises, so they look for it, not the end.

// What a byte is to the fast paths: a digit, another token byte, a separator, the line
// break, or the start of a comment.
constexpr uint8_t kDigit = 0, kOther = 1, kSeparator = 2, kBreak = 3, kHash = 4;
constexpr std::array<uint8_t, 256> kClass = [] {
  std::array<uint8_t, 256> t{};
  for (int c = 0; c < 256; ++c) {
    t[c] = c >= '0' && c <= '9'               ? kDigit
           : c == '\n'                        ? kBreak
           : c == '#'                         ? kHash
           : isTokenSeparator(char(c))        ? kSeparator
                                              : kOther;
  }
  return t;
}();

inline uint8_t classOf(const char* p) { return kClass[static_cast<unsigned char>(*p)]; }

// Skips the separators before a token; false at the line break.
inline bool nextToken(const char*& p) {
  uint8_t c;
  while ((c = classOf(p)) == kSeparator) ++p;
  return c != kBreak;
}

// Skips a token the record does not read; false at a comment.
inline bool skipToken(const char*& p) {
  uint8_t c;
  while ((c = classOf(p)) <= kOther) ++p;
  return c != kHash;
}

// True when the token ended at p (a separator or the line break follows).
inline bool tokenEnds(const char* p) {
  const uint8_t c = classOf(p);
  return c == kSeparator || c == kBreak;
}

// The run of digits at p when 8 bytes can be read there and it is shorter than 8 (the
// common case): its length and value, 8 bytes at a time. Returns the length, 0 when this
// does not apply (then the caller reads byte by byte).
inline int swarDigits(const char* p, const char* end, uint64_t& value) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  if (end - p < 8) return 0;
  uint64_t x;
  std::memcpy(&x, p, 8);  // the first character in the lowest byte
  // A byte's top bit is set in one of the two when it is not a digit; the carries and
  // borrows only ever move to later bytes, past the first non-digit, which is what counts.
  const uint64_t nonDigit =
      ((x + 0x4646464646464646ull) | (x - 0x3030303030303030ull)) & 0x8080808080808080ull;
  if (nonDigit == 0) return 0;
  const int count = __builtin_ctzll(nonDigit) / 8;
  if (count == 0) return 0;
  // The digits into the high bytes, leading zeros below, then pairs, fours, eights.
  uint64_t d = (x - 0x3030303030303030ull) << (8 * (8 - count));
  d = (d * 10 + (d >> 8)) & 0x00FF00FF00FF00FFull;
  d = (d * 100 + (d >> 16)) & 0x0000FFFF0000FFFFull;
  d = (d * 10000 + (d >> 32)) & 0xFFFFFFFFull;
  value = d;
  return count;
#else
  (void)p, (void)end, (void)value;
  return 0;  // the byte order this is written for only
#endif
}

// A node number of at most 10 digits (so it fits in int64 as from_chars reads it) minus the
// index base, if in [0, nodes).
inline bool plainNode(const char*& p, const char* end, int64_t firstIndex, uint64_t nodes,
                      uint32_t& index) {
  uint64_t n = 0;
  if (const int count = swarDigits(p, end, n)) {
    p += count;
    if (!tokenEnds(p)) return false;
  } else {
    const char* const start = p;
    while (classOf(p) == kDigit) n = n * 10 + uint64_t(*p++ - '0');
    if (p == start || p - start > 10 || !tokenEnds(p)) return false;
  }
  const int64_t i = int64_t(n) - firstIndex;
  if (i < 0 || uint64_t(i) >= nodes) return false;
  index = uint32_t(i);
  return true;
}

// One .ele record: number, 4 nodes, then at least `tokens` tokens in all. Returns the bytes
// of the line and its break, or 0.
size_t fastTet(std::string_view rest, size_t tokens, int64_t firstIndex, uint64_t nodes,
               Tet& tet) {
  const char* const begin = rest.data();
  const char* const end = begin + rest.size();
  const char* p = begin;
  Tet t;
  size_t n = 0;
  for (; nextToken(p); ++n) {
    if (n - 1 < 4) {  // tokens 1 to 4
      if (!plainNode(p, end, firstIndex, nodes, t[n - 1])) return 0;
    } else if (!skipToken(p)) {
      return 0;
    }
  }
  if (n < tokens) return 0;
  tet = t;
  return size_t(p - begin) + 1;
}

// A number token as TextReader::number() reads it when from_chars takes it whole and in
// range (and, if `finite`, finite); false otherwise. from_chars never reads a separator or
// a line break, so the token it takes whole is the one TextReader splits.
inline bool plainNumber(const char*& p, const char* end, bool finite, double& v) {
  const auto [q, ec] = std::from_chars(p, end, v);
  if (ec != std::errc() || !tokenEnds(q) || (finite && !std::isfinite(v))) return false;
  p = q;
  return true;
}

// As plainNumber() for an integer token in [lo, hi].
inline bool plainInteger(const char*& p, const char* end, int64_t lo, int64_t hi, int64_t& v) {
  const auto [q, ec] = std::from_chars(p, end, v);
  if (ec != std::errc() || !tokenEnds(q) || v < lo || v > hi) return false;
  p = q;
  return true;
}

void requireEnd(TextReader& r, int64_t count, const std::string& what) {
  if (r.nextLine()) {
    std::ostringstream msg;
    msg << "more " << what << " than the header's " << count;
    r.fail(msg.str());
  }
}

void readEle(TextReader& r, TetGenFiles& out) {
  r.requireLine("the .ele header '<#tets> <nodes per tet> <#attributes>'");
  const int64_t count = r.integer(0, "tetrahedron count", 0, kMaxCount);
  const int64_t corners = r.tokenCount() > 1 ? r.integer(1, "nodes per tetrahedron", 4, 10) : 4;
  if (corners != 4 && corners != 10) r.fail("nodes per tetrahedron must be 4 or 10");
  const int64_t attributes = r.tokenCount() > 2 ? r.integer(2, "attribute count", 0, 1000) : 0;
  const size_t tokens = size_t(1 + corners + attributes);
  r.checkCountFits(uint64_t(count), 2 * tokens, "tetrahedra");
  resizePrefaulted(out.tets, size_t(count));
  const uint64_t nodes = out.points.size();
  r.parseRecords(
      0, uint64_t(count), "tetrahedron",
      [&](const TextReader& line, uint64_t t) {
        line.requireTokens(tokens, "a tetrahedron");
        for (int k = 0; k < 4; ++k) out.tets[t][k] = nodeIndex(line, 1 + k, out, "node");
      },
      [&](std::string_view rest, uint64_t t) {
        return fastTet(rest, tokens, out.firstIndex, nodes, out.tets[t]);
      });
  requireEnd(r, count, "tetrahedra");
}

void readFace(TextReader& r, TetGenFiles& out) {
  r.requireLine("the .face header '<#faces> <boundary markers 0|1>'");
  const int64_t count = r.integer(0, "face count", 0, kMaxCount);
  const int64_t markers = r.tokenCount() > 1 ? r.integer(1, "boundary marker flag", 0, 1) : 0;
  const size_t tokens = size_t(4 + markers);
  r.checkCountFits(uint64_t(count), 2 * tokens, "faces");
  out.faces.resize(size_t(count));
  for (int64_t f = 0; f < count; ++f) {
    r.requireLine("face", uint64_t(f));
    r.requireTokens(tokens, "a face");
    for (int k = 0; k < 3; ++k) out.faces[f][k] = nodeIndex(r, 1 + k, out, "node");
  }
  requireEnd(r, count, "faces");
}

}  // namespace

void readNodeSection(TextReader& r, TetGenFiles& out) {
  r.requireLine("the node header '<#points> <dimension> <#attributes> <boundary markers 0|1>'");
  const int64_t count = r.integer(0, "point count", 0, kMaxCount);
  const int64_t dim = r.tokenCount() > 1 ? r.integer(1, "dimension", 0, 3) : 3;
  if (count > 0 && dim != 3) r.fail("dimension " + std::to_string(dim) + " (only 3 is supported)");
  const int64_t attributes = r.tokenCount() > 2 ? r.integer(2, "attribute count", 0, 1000) : 0;
  const int64_t markers = r.tokenCount() > 3 ? r.integer(3, "boundary marker flag", 0, 1) : 0;
  if (count == 0) return;
  const size_t tokens = size_t(4 + attributes + markers);
  r.checkCountFits(uint64_t(count), 2 * tokens, "points");
  resizePrefaulted(out.points, size_t(count));
  std::vector<PointField> fields(size_t(attributes + markers));
  for (int64_t a = 0; a < attributes; ++a) fields[a].name = fieldName(int(a));
  if (markers) fields.back().name = "boundary_marker";
  for (auto& f : fields) {
    resizePrefaulted(f.values, size_t(count));
  }
  const auto point = [&](const TextReader& line, uint64_t i) {
    line.requireTokens(tokens, "a point");
    const int64_t number = line.integer(0, "point number", std::numeric_limits<int64_t>::min(),
                                        std::numeric_limits<int64_t>::max());
    if (number != out.firstIndex + int64_t(i)) {
      std::ostringstream msg;
      msg << "point number " << number << ", expected " << out.firstIndex + int64_t(i)
          << " (numbers run consecutively from the first)";
      line.fail(msg.str());
    }
    out.points[i] = {line.number(1, "x"), line.number(2, "y"), line.number(3, "z")};
    for (int64_t a = 0; a < attributes; ++a)
      fields[a].values[i] = line.number(4 + a, fields[a].name, false);
    if (markers)
      fields.back().values[i] =
          double(line.integer(4 + attributes, "boundary marker", std::numeric_limits<int>::min(),
                              std::numeric_limits<int>::max()));
  };
  // Number, x, y, z, attributes, marker, then any further tokens.
  const auto fastPoint = [&](std::string_view rest, uint64_t i) -> size_t {
    const char* const begin = rest.data();
    const char* const end = begin + rest.size();
    const char* p = begin;
    size_t n = 0;
    glm::dvec3 xyz;
    for (; nextToken(p); ++n) {
      if (n == 0) {
        int64_t number = 0;
        const int64_t expected = out.firstIndex + int64_t(i);
        if (!plainInteger(p, end, expected, expected, number)) return 0;
      } else if (n <= 3) {
        if (!plainNumber(p, end, true, xyz[int(n - 1)])) return 0;
      } else if (n < size_t(4 + attributes)) {
        if (!plainNumber(p, end, false, fields[n - 4].values[i])) return 0;
      } else if (markers && n == size_t(4 + attributes)) {
        int64_t marker = 0;
        if (!plainInteger(p, end, std::numeric_limits<int>::min(), std::numeric_limits<int>::max(),
                          marker))
          return 0;
        fields.back().values[i] = double(marker);
      } else if (!skipToken(p)) {
        return 0;
      }
    }
    if (n < tokens) return 0;
    out.points[i] = xyz;
    return size_t(p - begin) + 1;
  };
  // TetGen's rule: the first point's number decides the base of every index.
  r.requireLine("point", 0);
  r.requireTokens(tokens, "a point");
  out.firstIndex = r.integer(0, "point number", std::numeric_limits<int64_t>::min(),
                             std::numeric_limits<int64_t>::max()) == 0
                       ? 0
                       : 1;
  point(r, 0);
  r.parseRecords(1, uint64_t(count), "point", point, fastPoint);
  out.fields = std::move(fields);
}

namespace {

TetGenFiles parseTetGen(TextReader& node, TextReader& ele, TextReader* face) {
  TetGenFiles out;
  readNodeSection(node, out);
  if (out.points.empty()) node.fail("no points (a .node file needs at least one)");
  requireEnd(node, int64_t(out.points.size()), "points");
  readEle(ele, out);
  if (face) readFace(*face, out);
  return out;
}

// A file opened for a streaming TextReader.
struct InputFile {
  explicit InputFile(const std::string& path) : file(std::fopen(path.c_str(), "rb")) {
    std::error_code ec;
    if (file) size = size_t(std::filesystem::file_size(path, ec));
    if (!file || ec) {
      if (file) std::fclose(file);
      throw std::runtime_error(path + ": cannot read");
    }
  }
  ~InputFile() { std::fclose(file); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  std::FILE* file;
  size_t size = 0;
};

}  // namespace

TetGenFiles parseTetGen(std::string_view node, std::string_view ele, std::string_view face,
                        const std::string& nodeName, const std::string& eleName,
                        const std::string& faceName, const TextReader::RecordTuning& tuning) {
  TextReader nodeReader(node, nodeName), eleReader(ele, eleName), faceReader(face, faceName);
  nodeReader.setRecordTuning(tuning);
  eleReader.setRecordTuning(tuning);
  return parseTetGen(nodeReader, eleReader, face.empty() ? nullptr : &faceReader);
}

TetGenFiles readTetGenFiles(const std::string& nodePath, const TextReader::RecordTuning& tuning) {
  std::filesystem::path ele = nodePath, face = nodePath;
  ele.replace_extension(".ele");
  face.replace_extension(".face");
  if (!std::filesystem::exists(ele))
    throw std::runtime_error(nodePath + ": no " + ele.filename().string() + " beside it");
  // Streamed: only a few MB of each file are held at a time.
  const InputFile nodeFile(nodePath), eleFile(ele.string());
  std::optional<InputFile> faceFile;
  if (std::filesystem::exists(face)) faceFile.emplace(face.string());
  TextReader nodeReader(nodeFile.file, nodeFile.size, nodePath);
  TextReader eleReader(eleFile.file, eleFile.size, ele.string());
  nodeReader.setRecordTuning(tuning);
  eleReader.setRecordTuning(tuning);
  std::optional<TextReader> faceReader;
  if (faceFile && faceFile->size > 0)
    faceReader.emplace(faceFile->file, faceFile->size, face.string());
  return parseTetGen(nodeReader, eleReader, faceReader ? &*faceReader : nullptr);
}

TetMesh tetGenToMesh(TetGenFiles files, const std::string& field, const std::string& source) {
  std::string chosen;
  auto scalars = selectField(files.fields, field, files.points.size(), source, &chosen);
  try {
    return TetMesh(std::move(files.points), std::move(files.tets), std::move(scalars), chosen);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
}

TetMesh readTetGenMesh(const std::string& nodePath, const std::string& field) {
  return tetGenToMesh(readTetGenFiles(nodePath), field, nodePath);
}

void writeTetGen(const std::string& path, const TetMesh& mesh,
                 const std::vector<PointField>& extraFields) {
  const std::filesystem::path nodePath = path;
  std::filesystem::path elePath = nodePath;
  elePath.replace_extension(".ele");
  for (const auto& f : extraFields) {
    if (f.components != 1 || f.values.size() != mesh.vertexCount())
      throw std::runtime_error(path + ": field '" + f.name +
                               "' does not have one value per vertex");
  }
  const auto nodeTmp = temporaryBeside(nodePath);
  const auto eleTmp = temporaryBeside(elePath);
  try {
    {
      std::ofstream out(nodeTmp);
      if (!out) throw std::runtime_error(nodePath.string() + ": cannot write");
      out.precision(17);
      out << "# written by tetrender; attributes:";
      out << " 0 = " << mesh.scalarName();
      for (size_t k = 0; k < extraFields.size(); ++k)
        out << ", " << k + 1 << " = " << extraFields[k].name;
      out << "\n" << mesh.vertexCount() << " 3 " << 1 + extraFields.size() << " 0\n";
      for (size_t i = 0; i < mesh.vertexCount(); ++i) {
        const auto& p = mesh.positions()[i];
        out << i << " " << p.x << " " << p.y << " " << p.z << " " << mesh.scalars()[i];
        for (const auto& f : extraFields) out << " " << f.values[i];
        out << "\n";
      }
      if (!out) throw std::runtime_error(nodePath.string() + ": write failed");
    }
    {
      std::ofstream out(eleTmp);
      if (!out) throw std::runtime_error(elePath.string() + ": cannot write");
      out << mesh.tetCount() << " 4 0\n";
      for (size_t i = 0; i < mesh.tetCount(); ++i) {
        const Tet& t = mesh.tets()[i];
        out << i << " " << t[0] << " " << t[1] << " " << t[2] << " " << t[3] << "\n";
      }
      if (!out) throw std::runtime_error(elePath.string() + ": write failed");
    }
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(nodeTmp, ec);
    std::filesystem::remove(eleTmp, ec);
    throw;
  }
  commitTemporary(nodeTmp, nodePath);
  commitTemporary(eleTmp, elePath);
}

}  // namespace tet
