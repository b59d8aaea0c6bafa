// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/pvd.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <pugixml.hpp>
#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

// The line (from 1) of byte `offset` of `text`.
int lineAt(const std::string& text, ptrdiff_t offset) {
  offset = std::clamp<ptrdiff_t>(offset, 0, ptrdiff_t(text.size()));
  return 1 + int(std::count(text.begin(), text.begin() + offset, '\n'));
}

std::optional<double> number(const std::string& text) {
  double v = 0.0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, v);
  if (b == e || ec != std::errc() || p != e || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::vector<PvdStep> readPvd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();

  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size());
  if (!parsed)
    throw std::runtime_error(path + ": line " + std::to_string(lineAt(text, parsed.offset)) + ": " +
                             parsed.description());
  const pugi::xml_node root = doc.child("VTKFile");
  if (!root || std::string(root.attribute("type").value()) != "Collection")
    throw std::runtime_error(path + ": not a VTKFile of type Collection (a ParaView .pvd)");
  const pugi::xml_node collection = root.child("Collection");
  if (!collection)
    throw std::runtime_error(path + ": line " + std::to_string(lineAt(text, root.offset_debug())) +
                             ": no Collection element");
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::vector<PvdStep> steps;
  for (const pugi::xml_node set : collection.children("DataSet")) {
    const int line = lineAt(text, set.offset_debug());
    const std::string where = path + ": line " + std::to_string(line) + ": ";
    const std::string file = set.attribute("file").value();
    if (file.empty()) throw std::runtime_error(where + "DataSet has no file");
    double time = 0.0;
    if (const pugi::xml_attribute t = set.attribute("timestep")) {
      const auto v = number(t.value());
      if (!v)
        throw std::runtime_error(where + "timestep '" + std::string(t.value()) +
                                 "' is not a number");
      time = *v;
    }
    const std::string resolved = (folder / file).lexically_normal().string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(resolved, ec))
      throw std::runtime_error(where + "file '" + file + "' does not exist (" + resolved + ")");
    auto same =
        std::find_if(steps.begin(), steps.end(), [&](const PvdStep& s) { return s.time == time; });
    if (same == steps.end()) {
      steps.push_back({time, {}, line});
      same = steps.end() - 1;
    }
    same->files.push_back(resolved);
  }
  if (steps.empty())
    throw std::runtime_error(path + ": line " +
                             std::to_string(lineAt(text, collection.offset_debug())) +
                             ": the Collection lists no DataSet");
  std::stable_sort(steps.begin(), steps.end(),
                   [](const PvdStep& a, const PvdStep& b) { return a.time < b.time; });
  return steps;
}

}  // namespace tet
