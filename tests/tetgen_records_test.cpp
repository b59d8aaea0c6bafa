// SPDX-License-Identifier: AGPL-3.0-or-later
// The records of TetGen files are parsed in parallel pieces, most lines by a fast path and
// the rest by the generic tokenizer. Whatever the pieces and the streamed window, and with
// or without the fast path, the same bits must come out and the same first error must be
// thrown. The expected values are the ones the test writes into the text; the expected
// line numbers are counted as the text is written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/tetgen_files.h"
#include "test_support.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

using testing::errorOf;

std::string shortest(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A value of every kind of bits: any finite double, small integers, tiny and huge powers.
double randomDouble(std::mt19937_64& rng) {
  switch (rng() % 4) {
    case 0: {
      double v;
      do {
        const uint64_t bits = rng();
        std::memcpy(&v, &bits, sizeof v);
      } while (!std::isfinite(v));
      return v;
    }
    case 1:
      return double(int64_t(rng() % 2001) - 1000);
    case 2:
      return std::ldexp(1.0, int(rng() % 2000) - 1000) * (rng() % 2 ? 1 : -1);
    default:
      return double(rng() % 1000000) / 1024.0;
  }
}

// The separator between two tokens: mostly a space, sometimes tabs, commas, '\r', runs.
std::string separator(std::mt19937_64& rng) {
  static const char* kForms[] = {" ", " ", " ", " ", "  ", "\t", ",", " , ", "\v", "\f", " \t "};
  return kForms[rng() % (sizeof kForms / sizeof kForms[0])];
}

// A node number written in any of the forms the generic path reads: plain, with leading
// zeros (1 to 12 digits in all, so the 8-byte path, the byte loop and the generic path
// all see some), or with a '+'.
std::string nodeText(uint64_t n, std::mt19937_64& rng) {
  std::string digits = std::to_string(n);
  const int form = int(rng() % 8);
  if (form == 0) return "+" + digits;
  if (form <= 2) {
    const size_t width = 1 + rng() % 12;
    if (digits.size() < width) digits.insert(0, width - digits.size(), '0');
  }
  return digits;
}

struct Written {
  std::string node, ele;
  std::vector<glm::dvec3> points;
  std::vector<double> attribute0, attribute1, markers;
  std::vector<Tet> tets;
  std::vector<uint64_t> nodeLine, eleLine;  // 1-based line of each record
};

// A .node with two attributes and markers and a .ele with one attribute, `firstIndex` 0 or
// 1, every record in a random one of the forms readers meet: indented, extra tokens,
// trailing comments, '\r\n', comment and blank lines between. `finalBreak` false leaves
// each file's last line without a line break.
Written writeFiles(uint32_t points, uint32_t tets, int firstIndex, uint64_t seed,
                   bool finalBreak = true) {
  std::mt19937_64 rng(seed);
  Written w;
  uint64_t line = 0;
  const auto between = [&](std::string& text) {
    const int r = int(rng() % 40);
    if (r == 0) text += "# a comment line\n", ++line;
    if (r == 1) text += "\n", ++line;
    if (r == 2) text += " \t \n", ++line;
  };
  const auto lineEnd = [&](std::string& text) {
    const int r = int(rng() % 12);
    if (r == 0) text += " # trailing";
    if (r == 1) text += "\r";
    if (r == 2) text += " 42 extra";
    if (r == 3) text += " ";
    text += "\n";
  };
  w.node = "# nodes\n" + std::to_string(points) + " 3 2 1\n";
  line = 2;
  for (uint32_t i = 0; i < points; ++i) {
    between(w.node);
    const glm::dvec3 p{randomDouble(rng), randomDouble(rng), randomDouble(rng)};
    double a0 = randomDouble(rng), a1 = randomDouble(rng);
    std::string a1Text = shortest(a1);
    if (rng() % 50 == 0) a1Text = "1e999", a1 = HUGE_VAL;  // out of range: infinite
    const int marker = int(int64_t(rng() % 2000001) - 1000000);
    w.points.push_back(p);
    w.attribute0.push_back(a0);
    w.attribute1.push_back(a1);
    w.markers.push_back(double(marker));
    std::string record = rng() % 20 == 0 ? " " : "";
    record += std::to_string(firstIndex + int64_t(i));
    for (double v : {p.x, p.y, p.z, a0}) {
      std::string t = shortest(v);
      if (rng() % 30 == 0 && t[0] != '-') t = "+" + t;
      record += separator(rng) + t;
    }
    record += separator(rng) + a1Text + separator(rng) + std::to_string(marker);
    w.node += record;
    w.nodeLine.push_back(++line);
    lineEnd(w.node);
  }
  w.ele = std::to_string(tets) + " 4 1\n";
  line = 1;
  for (uint32_t t = 0; t < tets; ++t) {
    between(w.ele);
    Tet tet;
    std::string record = rng() % 20 == 0 ? "\t" : "";
    record += std::to_string(t);
    for (int k = 0; k < 4; ++k) {
      tet[k] = uint32_t(rng() % points);
      record += separator(rng) + nodeText(tet[k] + uint64_t(firstIndex), rng);
    }
    record += separator(rng) + std::to_string(rng() % 7);
    w.tets.push_back(tet);
    w.ele += record;
    w.eleLine.push_back(++line);
    lineEnd(w.ele);
  }
  if (!finalBreak) {
    // The last line's break (and any '\r' before it) taken away.
    for (std::string* text : {&w.node, &w.ele}) {
      text->pop_back();
      if (text->back() == '\r') text->pop_back();
    }
  }
  return w;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectWritten(const TetGenFiles& files, const Written& w, int firstIndex,
                   const std::string& how) {
  ASSERT_EQ(files.points.size(), w.points.size()) << how;
  ASSERT_EQ(files.tets.size(), w.tets.size()) << how;
  ASSERT_EQ(files.fields.size(), 3u) << how;
  EXPECT_EQ(files.firstIndex, firstIndex) << how;
  for (size_t i = 0; i < w.points.size(); ++i) {
    for (int a = 0; a < 3; ++a)
      ASSERT_TRUE(sameBits(files.points[i][a], w.points[i][a])) << how << ", point " << i;
    ASSERT_TRUE(sameBits(files.fields[0].values[i], w.attribute0[i])) << how << ", point " << i;
    ASSERT_TRUE(sameBits(files.fields[1].values[i], w.attribute1[i])) << how << ", point " << i;
    ASSERT_TRUE(sameBits(files.fields[2].values[i], w.markers[i])) << how << ", point " << i;
  }
  for (size_t t = 0; t < w.tets.size(); ++t)
    ASSERT_EQ(files.tets[t], w.tets[t]) << how << ", tet " << t;
}

// Piece sizes from one byte (every line its own piece) to larger than a line, so that the
// pieces start on every kind of line; with and without the fast path.
std::vector<TextReader::RecordTuning> tunings() {
  std::vector<TextReader::RecordTuning> out;
  for (size_t piece : {1, 2, 3, 7, 40, 41, 97, 256, 1000, 4099}) {
    for (bool fast : {true, false}) {
      TextReader::RecordTuning t;
      t.pieceBytes = piece;
      t.fastRecords = fast;
      out.push_back(t);
    }
  }
  return out;
}

std::string describe(const TextReader::RecordTuning& t) {
  return "block " + std::to_string(t.blockBytes) + ", piece " + std::to_string(t.pieceBytes) +
         (t.fastRecords ? ", fast" : ", generic");
}

TEST(TetGenRecords, EveryPieceSizeAndPathReadsTheWrittenBits) {
  for (int firstIndex : {0, 1}) {
    for (bool finalBreak : {true, false}) {
      const Written w = writeFiles(1500, 4000, firstIndex, 7 + uint64_t(firstIndex), finalBreak);
      // The default tuning on a text this small is the generic path, one record at a time.
      expectWritten(parseTetGen(w.node, w.ele, "", "m.node", "m.ele", ""), w, firstIndex,
                    "one by one");
      for (const auto& tuning : tunings()) {
        expectWritten(parseTetGen(w.node, w.ele, "", "m.node", "m.ele", "", tuning), w,
                      firstIndex, describe(tuning));
      }
    }
  }
}

// Streamed through a window of a few hundred bytes to a few KB, the reads and the blocks
// end inside lines everywhere.
TEST(TetGenRecords, StreamedThroughSmallBlocksReadsTheWrittenBits) {
  const Written w = writeFiles(800, 2500, 0, 11);
  const fs::path dir = testing::scratchDir("tet_records_");
  const fs::path nodePath = testing::writeFileIn(dir, "m.node", w.node);
  testing::writeFileIn(dir, "m.ele", w.ele);
  expectWritten(readTetGenFiles(nodePath.string()), w, 0, "streamed, default");
  for (size_t block : {64, 100, 301, 1024, 5000}) {
    for (size_t piece : {1, 13, 50}) {
      for (bool fast : {true, false}) {
        TextReader::RecordTuning t;
        t.blockBytes = block;
        t.pieceBytes = piece;
        t.fastRecords = fast;
        expectWritten(readTetGenFiles(nodePath.string(), t), w, 0, "streamed, " + describe(t));
      }
    }
  }
}

// One bad token put into record `at` of the .node (`node`) or the .ele, in place of the
// token `which` (0 = the record's number).
struct Damage {
  bool node;
  size_t which;
  std::string token;
  std::string message;  // what follows "file:line: "
};

// Replaces token `which` of the line holding record `at`.
std::string damaged(const std::string& text, uint64_t line, size_t which,
                    const std::string& token) {
  size_t start = 0;
  for (uint64_t l = 1; l < line; ++l) start = text.find('\n', start) + 1;
  const size_t end = text.find('\n', start);
  const auto separator = [&](size_t i) { return isTokenSeparator(text[i]); };
  size_t at = start;
  for (size_t k = 0;; ++k) {
    while (at < end && separator(at)) ++at;
    size_t stop = at;
    while (stop < end && !separator(stop) && text[stop] != '#') ++stop;
    if (k == which) return text.substr(0, at) + token + text.substr(stop);
    at = stop;
  }
}

TEST(TetGenRecords, TheFirstErrorNamesItsLineWhateverThePieces) {
  const Written w = writeFiles(1200, 3000, 0, 23);
  const std::vector<Damage> damages = {
      {false, 2, "x", "node 'x' is not a whole number"},
      {false, 3, "1200", "node 1200 is out of range: there are 1200 nodes numbered from 0"},
      {false, 1, "-1", "node -1 is out of range: there are 1200 nodes numbered from 0"},
      {false, 4, "99999999999999999999", "node '99999999999999999999' is not a whole number"},
      {false, 4, "00000000001200",
       "node 1200 is out of range: there are 1200 nodes numbered from 0"},
      {false, 2, "1#", "a tetrahedron needs 6 values, the line has 3"},  // a comment
      {true, 0, "5", "point number 5, expected 800 (numbers run consecutively"},
      {true, 1, "nan", "x is nan (not finite)"},
      {true, 2, "1e999", "y is 1e999 (not finite)"},
      {true, 3, "1.5.5", "z '1.5.5' is not a number"},
      {true, 4, "1e", "attribute0 '1e' is not a number"},
      {true, 6, "3000000000", "boundary marker 3000000000 is out of range"},
  };
  for (const Damage& d : damages) {
    const std::vector<uint64_t>& lines = d.node ? w.nodeLine : w.eleLine;
    const size_t at = lines.size() * 2 / 3, later = lines.size() - 5;
    std::string text = d.node ? w.node : w.ele;
    text = damaged(text, lines[later], d.which, d.which == 0 ? "7" : "x");  // a later error
    text = damaged(text, lines[at], d.which, d.token);
    const std::string& node = d.node ? text : w.node;
    const std::string& ele = d.node ? w.ele : text;
    const std::string file = d.node ? "m.node" : "m.ele";
    const std::string oneByOne =
        errorOf([&] { parseTetGen(node, ele, "", "m.node", "m.ele", ""); });
    EXPECT_EQ(oneByOne.rfind(file + ":" + std::to_string(lines[at]) + ": " + d.message, 0), 0u)
        << oneByOne;
    for (const auto& tuning : tunings()) {
      EXPECT_EQ(errorOf([&] { parseTetGen(node, ele, "", "m.node", "m.ele", "", tuning); }),
                oneByOne)
          << describe(tuning);
    }
  }
}

// After the records the reader goes on from the last one's line: a record too many, after
// blank and comment lines, is named on its own line.
TEST(TetGenRecords, ARecordTooManyIsNamedOnItsLine) {
  const Written w = writeFiles(700, 2000, 0, 31);
  const uint64_t lines = uint64_t(std::count(w.ele.begin(), w.ele.end(), '\n'));
  const std::string ele = w.ele + "\n# more\n2000 1 2 3 4 0\n";
  const std::string node = w.node + "700 0 0 0 0 0 0\n";
  const std::string eleError = "m.ele:" + std::to_string(lines + 3) +
                               ": more tetrahedra than the header's 2000";
  const uint64_t nodeLines = uint64_t(std::count(w.node.begin(), w.node.end(), '\n'));
  const std::string nodeError =
      "m.node:" + std::to_string(nodeLines + 1) + ": more points than the header's 700";
  EXPECT_EQ(errorOf([&] { parseTetGen(w.node, ele, "", "m.node", "m.ele", ""); }), eleError);
  EXPECT_EQ(errorOf([&] { parseTetGen(node, w.ele, "", "m.node", "m.ele", ""); }), nodeError);
  for (const auto& tuning : tunings()) {
    EXPECT_EQ(errorOf([&] { parseTetGen(w.node, ele, "", "m.node", "m.ele", "", tuning); }),
              eleError)
        << describe(tuning);
    EXPECT_EQ(errorOf([&] { parseTetGen(node, w.ele, "", "m.node", "m.ele", "", tuning); }),
              nodeError)
        << describe(tuning);
  }
}

// A 1-based .node whose first number decides the base: the .ele's node numbers are then
// read from 1, and 0 is out of range, on the fast path as on the generic one.
TEST(TetGenRecords, OneBasedNodeNumbersOnEveryPath) {
  const Written w = writeFiles(300, 900, 1, 5);
  const uint64_t line = w.eleLine[600];
  const std::string ele = damaged(w.ele, line, 2, "0");
  for (const auto& tuning : tunings()) {
    EXPECT_EQ(errorOf([&] { parseTetGen(w.node, ele, "", "m.node", "m.ele", "", tuning); }),
              "m.ele:" + std::to_string(line) +
                  ": node 0 is out of range: there are 300 nodes numbered from 1")
        << describe(tuning);
  }
}

}  // namespace
}  // namespace tet
