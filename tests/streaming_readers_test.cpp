// SPDX-License-Identifier: AGPL-3.0-or-later
// The file readers stream through a window of a few MB: on files larger than that they must
// read exactly what the in-memory parsers read, and name the same line and byte in errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/tetgen_files.h"
#include "io/vtk_legacy.h"
#include "test_support.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

template <typename T>
void putBE(std::string& out, T value) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  for (size_t k = 0; k < sizeof(T); ++k) out.push_back(char(b[sizeof(T) - 1 - k]));
}

// A BINARY 5.1 unstructured grid of `n` tets (a strip: tet i uses points i..i+3), ~10 MB
// for n = 200 000, so the reader's window slides many times and cuts values apart.
std::string binaryStrip(uint32_t n, int64_t badId = -1) {
  const uint32_t points = n + 3;
  std::string out = "# vtk DataFile Version 5.1\nstrip\nBINARY\nDATASET UNSTRUCTURED_GRID\n";
  out += "POINTS " + std::to_string(points) + " double\n";
  for (uint32_t i = 0; i < points; ++i) {
    putBE(out, double(i));
    putBE(out, double(i % 2));
    putBE(out, double((i / 2) % 2));
  }
  out +=
      "\nCELLS " + std::to_string(n + 1) + " " + std::to_string(4 * n) + "\nOFFSETS vtktypeint64\n";
  for (uint32_t c = 0; c <= n; ++c) putBE(out, int64_t(4 * c));
  out += "\nCONNECTIVITY vtktypeint64\n";
  for (uint32_t c = 0; c < n; ++c)
    for (uint32_t k = 0; k < 4; ++k)
      putBE(out, c == n - 1 && k == 3 && badId >= 0 ? badId : int64_t(c + k));
  out += "\nCELL_TYPES " + std::to_string(n) + "\n";
  for (uint32_t c = 0; c < n; ++c) putBE(out, int32_t(10));
  out += "\nPOINT_DATA " + std::to_string(points) + "\nSCALARS s float 1\nLOOKUP_TABLE default\n";
  for (uint32_t i = 0; i < points; ++i) putBE(out, float(i) * 0.5f);
  return out + "\n";
}

using testing::errorOf;

TEST(StreamingReaders, LargeBinaryVtkReadsAsInMemory) {
  const std::string bytes = binaryStrip(200000);
  ASSERT_GT(bytes.size(), size_t(9) << 20);
  const fs::path path = testing::writeFileIn(testing::scratchDir("tet_stream_"), "s.vtk", bytes);
  const TetMesh streamed = readVtkLegacy(path.string(), "", GridSplit::kAlt5);
  const TetMesh inMemory =
      vtkDatasetToTetMesh(parseVtkLegacy(reinterpret_cast<const unsigned char*>(bytes.data()),
                                         bytes.size(), path.string()),
                          "", GridSplit::kAlt5, path.string());
  ASSERT_EQ(streamed.tetCount(), 200000u);
  EXPECT_EQ(streamed.positions(), inMemory.positions());
  EXPECT_EQ(streamed.tets(), inMemory.tets());
  EXPECT_EQ(streamed.scalars(), inMemory.scalars());
  EXPECT_EQ(streamed.scalars()[200002], 100001.0);
  EXPECT_EQ(streamed.tets()[199999][0], 199999u);
}

TEST(StreamingReaders, LargeBinaryVtkErrorsAsInMemory) {
  // A bad id in the last cell (found after the whole file streamed past), and a file cut
  // short in the scalars (found at the end of the window).
  for (const std::string& bytes :
       {binaryStrip(200000, 9999999), binaryStrip(200000).substr(0, (size_t(19) << 19) + 7)}) {
    const fs::path path =
        testing::writeFileIn(testing::scratchDir("tet_stream_"), "bad.vtk", bytes);
    const std::string streamed =
        errorOf([&] { readVtkLegacy(path.string(), "", GridSplit::kAlt5); });
    const std::string inMemory = errorOf([&] {
      vtkDatasetToTetMesh(parseVtkLegacy(reinterpret_cast<const unsigned char*>(bytes.data()),
                                         bytes.size(), path.string()),
                          "", GridSplit::kAlt5, path.string());
    });
    EXPECT_FALSE(streamed.empty());
    EXPECT_EQ(streamed, inMemory);
  }
}

// BINARY data may hold any bytes, line breaks too, and the line numbers of errors after it
// count them as the in-memory parser does. Here 24 MB of points are nothing but '\n' bytes
// (runs far longer than the reader's byte counters could hold without wrapping), streamed
// past window by window, and a keyword after them is wrong: its line is 1 + every break
// before it, counted here from the bytes themselves.
TEST(StreamingReaders, LineBreaksInsideBinaryDataCountForLaterLines) {
  const uint32_t points = 1000000;
  std::string bytes = "# vtk DataFile Version 5.1\nbreaks\nBINARY\nDATASET UNSTRUCTURED_GRID\n";
  bytes += "POINTS " + std::to_string(points) + " double\n";
  bytes += std::string(size_t(points) * 24, '\n');
  bytes += "\nBOGUS 1\n";
  const size_t at = bytes.rfind("BOGUS");
  const size_t line = 1 + size_t(std::count(bytes.begin(), bytes.begin() + at, '\n'));
  const fs::path path =
      testing::writeFileIn(testing::scratchDir("tet_stream_"), "breaks.vtk", bytes);
  const std::string streamed = errorOf([&] { readVtkLegacy(path.string(), "", GridSplit::kAlt5); });
  const std::string inMemory = errorOf([&] {
    parseVtkLegacy(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                   path.string());
  });
  EXPECT_NE(streamed.find(": line " + std::to_string(line) + ", "), std::string::npos) << streamed;
  EXPECT_NE(streamed.find("unknown keyword 'BOGUS'"), std::string::npos) << streamed;
  EXPECT_EQ(streamed, inMemory);
}

TEST(StreamingReaders, LargeTetGenFilesReadAsInMemory) {
  const uint32_t n = 150000;  // ~6 MB of .ele, ~5 MB of .node
  std::string node = "# big\n" + std::to_string(n + 3) + " 3 1 0\n", ele;
  for (uint32_t i = 0; i < n + 3; ++i)
    node += std::to_string(i) + " " + std::to_string(i) + ".125 " + std::to_string(i % 2) + " " +
            std::to_string((i / 2) % 2) + " " + std::to_string(i * 0.25) + "\n";
  ele = std::to_string(n) + " 4 0\n";
  for (uint32_t c = 0; c < n; ++c)
    ele += std::to_string(c) + "  " + std::to_string(c) + " " + std::to_string(c + 1) + " " +
           std::to_string(c + 2) + " " + std::to_string(c + 3) + "\n";
  const fs::path dir = testing::scratchDir("tet_stream_");
  const fs::path nodePath = testing::writeFileIn(dir, "m.node", node);
  testing::writeFileIn(dir, "m.ele", ele);
  const TetGenFiles streamed = readTetGenFiles(nodePath.string());
  const TetGenFiles inMemory =
      parseTetGen(node, ele, "", nodePath.string(), (dir / "m.ele").string(), "");
  ASSERT_EQ(streamed.tets.size(), n);
  EXPECT_EQ(streamed.points, inMemory.points);
  EXPECT_EQ(streamed.tets, inMemory.tets);
  ASSERT_EQ(streamed.fields.size(), 1u);
  EXPECT_EQ(streamed.fields[0].values, inMemory.fields[0].values);
  EXPECT_EQ(streamed.points[n + 2].x, double(n + 2) + 0.125);

  // An error on the last line names the same line as the in-memory parser.
  const std::string badEle = ele.substr(0, ele.size() - 2) + "x\n";
  testing::writeFileIn(dir, "m.ele", badEle);
  const std::string streamedError = errorOf([&] { readTetGenFiles(nodePath.string()); });
  const std::string inMemoryError = errorOf(
      [&] { parseTetGen(node, badEle, "", nodePath.string(), (dir / "m.ele").string(), ""); });
  EXPECT_NE(streamedError.find(":" + std::to_string(n + 1) + ": "), std::string::npos)
      << streamedError;
  EXPECT_EQ(streamedError, inMemoryError);
}

// The records of a large file are parsed in parallel, in pieces: each must still know its
// line numbers and record indices, and the error thrown must be the first one a line-by-line
// reader meets. Expected values and line numbers are worked out here from how the file is
// written (a comment after every 997th record, a blank line after every 1009th), not from
// the reader.
TEST(StreamingReaders, ParallelRecordsKeepLinesIndicesAndTheFirstError) {
  const uint32_t n = 500000;  // ~20 MB of .ele: more than one 16 MB block
  const std::string node = "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n";
  std::vector<uint64_t> lineOf(n);  // 1-based line of tet record c
  const auto ele = [&](int64_t badAt, const std::string& badToken, int64_t tailOff) {
    std::string text = std::to_string(n + tailOff) + " 4 0\n";
    uint64_t line = 1;
    for (uint32_t c = 0; c < n; ++c) {
      lineOf[c] = ++line;
      const std::string last = int64_t(c) == badAt ? badToken : std::to_string((c + 3) % 4);
      text += std::to_string(c) + " " + std::to_string(c % 4) + " " + std::to_string((c + 1) % 4) +
              " " + std::to_string((c + 2) % 4) + " " + last + "\n";
      if (c % 997 == 0) text += "# a comment, line " + std::to_string(++line) + "\n";
      if (c % 1009 == 0) text += "\n", ++line;
    }
    return text;
  };
  const fs::path dir = testing::scratchDir("tet_parallel_");
  const fs::path nodePath = testing::writeFileIn(dir, "m.node", node);
  const std::string elePath = (dir / "m.ele").string();
  testing::writeFileIn(dir, "m.ele", ele(-1, "", 0));
  const TetGenFiles files = readTetGenFiles(nodePath.string());
  ASSERT_EQ(files.tets.size(), n);
  for (uint32_t c = 0; c < n; ++c)
    ASSERT_EQ(files.tets[c], (Tet{c % 4, (c + 1) % 4, (c + 2) % 4, (c + 3) % 4})) << c;

  // Two bad records far apart: the earlier one is reported, on its own line.
  std::string text = ele(123457, "x", 0);
  const size_t second = text.find("\n" + std::to_string(400001) + " ");
  text.replace(text.find(' ', second + 1), 2, " 9");  // node 9 of 4: out of range
  testing::writeFileIn(dir, "m.ele", text);
  EXPECT_EQ(errorOf([&] { readTetGenFiles(nodePath.string()); }),
            elePath + ":" + std::to_string(lineOf[123457]) + ": node 'x' is not a whole number");
  text = ele(-1, "", 0);
  text.replace(text.find(' ', text.find("\n" + std::to_string(400001) + " ") + 1), 2, " 9");
  testing::writeFileIn(dir, "m.ele", text);
  EXPECT_EQ(errorOf([&] { readTetGenFiles(nodePath.string()); }),
            elePath + ":" + std::to_string(lineOf[400001]) +
                ": node 9 is out of range: there are 4 nodes numbered from 0");

  // A header promising more records than the file holds: the first missing one is named.
  testing::writeFileIn(dir, "m.ele", ele(-1, "", 3));
  const std::string missing = errorOf([&] { readTetGenFiles(nodePath.string()); });
  EXPECT_NE(missing.find("unexpected end of file, expected tetrahedron " + std::to_string(n)),
            std::string::npos)
      << missing;
}

}  // namespace
}  // namespace tet
