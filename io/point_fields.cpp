// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/point_fields.h"

#include <charconv>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

enum class Kind { kPoint, kCell };

const char* kindName(Kind kind) { return kind == Kind::kPoint ? "point" : "cell"; }

const PointField* findArray(const std::vector<PointField>& fields, const std::string& name) {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

void listArrays(std::ostringstream& msg, const char* kind, const std::vector<PointField>& fields) {
  msg << "; " << kind << " arrays:";
  if (fields.empty()) msg << " none";
  for (const auto& f : fields) msg << " '" << f.name << "'";
}

// The component part after NAME: "" or "mag" (−1: magnitude), "K", "x", "y" or "z".
std::optional<int> componentOf(const std::string& part) {
  if (part.empty() || part == "mag") return -1;
  if (part == "x" || part == "X") return 0;
  if (part == "y" || part == "Y") return 1;
  if (part == "z" || part == "Z") return 2;
  int k = -1;
  auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), k);
  if (ec != std::errc() || p != part.data() + part.size() || k < 0) return std::nullopt;
  return k;
}

// One value per tuple of `field`: a component, or the magnitude (a 1-component array as is).
std::vector<double> extract(const PointField& field, const std::string& part, size_t tuples,
                            const char* kind, const std::string& request, const std::string& source,
                            std::string& chosenName) {
  const int nc = field.components;
  if (field.values.size() != tuples * size_t(nc)) {
    std::ostringstream msg;
    msg << source << ": " << kind << " array '" << field.name << "' has " << field.values.size()
        << " values, expected " << tuples * size_t(nc);
    throw std::runtime_error(msg.str());
  }
  const std::optional<int> k = componentOf(part);
  if (!k || *k >= nc) {
    std::ostringstream msg;
    msg << source << ": '" << request << "': " << kind << " array '" << field.name << "' has " << nc
        << " component(s); use NAME:0.." << nc - 1
        << ", NAME:x|y|z (components 0, 1, 2) or NAME:mag";
    throw std::runtime_error(msg.str());
  }
  std::vector<double> out(tuples);
  if (*k < 0) {
    for (size_t i = 0; i < tuples; ++i) {
      if (nc == 1) {
        out[i] = field.values[i];
        continue;
      }
      double sum = 0.0;
      for (int c = 0; c < nc; ++c) sum += field.values[i * nc + c] * field.values[i * nc + c];
      out[i] = std::sqrt(sum);
    }
    chosenName = nc == 1 ? field.name : field.name + ":mag";
    return out;
  }
  for (size_t i = 0; i < tuples; ++i) out[i] = field.values[i * nc + *k];
  chosenName = field.name + ":" + part;
  return out;
}

struct Choice {
  Kind kind = Kind::kPoint;
  const PointField* field = nullptr;
  std::string part;
};

// Resolves a request (without its point:/cell: prefix) among the arrays of the kinds
// allowed, the preferred kind first. A name holding ':' is first tried whole.
Choice resolve(const std::vector<PointField>& pointFields,
               const std::vector<PointField>& cellFields, const std::string& request,
               std::optional<Kind> only, Kind preferred, const std::string& source) {
  const auto arraysOf = [&](Kind k) -> const std::vector<PointField>& {
    return k == Kind::kPoint ? pointFields : cellFields;
  };
  const Kind other = preferred == Kind::kPoint ? Kind::kCell : Kind::kPoint;
  std::vector<Kind> kinds;
  if (!only || *only == preferred) kinds.push_back(preferred);
  if (!only || *only == other) kinds.push_back(other);
  if (request.empty()) {
    for (const Kind k : kinds)
      if (!arraysOf(k).empty()) return {k, &arraysOf(k).front(), ""};
  }
  std::vector<std::pair<std::string, std::string>> splits{{request, ""}};
  if (const size_t colon = request.rfind(':'); colon != std::string::npos)
    splits.push_back({request.substr(0, colon), request.substr(colon + 1)});
  if (!request.empty()) {
    for (const auto& [name, part] : splits) {
      const PointField* first = nullptr;
      Kind firstKind = kinds.front();
      bool both = false;
      for (const Kind k : kinds) {
        if (const PointField* f = findArray(arraysOf(k), name)) {
          if (first) {
            both = true;
          } else {
            first = f;
            firstKind = k;
          }
        }
      }
      if (!first) continue;
      if (both)
        std::cerr << source << ": note: '" << name
                  << "' is both a point and a cell array; using the " << kindName(firstKind)
                  << " array (" << kindName(firstKind == Kind::kPoint ? Kind::kCell : Kind::kPoint)
                  << ":" << name << " for the other)\n";
      return {firstKind, first, part};
    }
  }
  std::ostringstream msg;
  msg << source << ": no " << (only ? std::string(kindName(*only)) + " " : std::string()) << "array"
      << (request.empty() ? "" : " '" + request + "'");
  listArrays(msg, "point", pointFields);
  listArrays(msg, "cell", cellFields);
  throw std::runtime_error(msg.str());
}

uint32_t cellOf(const std::vector<uint32_t>& tetCell, size_t tet) {
  return tetCell.empty() ? uint32_t(tet) : tetCell[tet];
}

}  // namespace

std::vector<double> selectField(const std::vector<PointField>& fields, const std::string& request,
                                size_t pointCount, const std::string& source,
                                std::string* chosenName) {
  if (fields.empty()) {
    if (!request.empty())
      throw std::runtime_error(source + ": no point array '" + request + "' (the file has none)");
    if (chosenName) *chosenName = "zero";
    return std::vector<double>(pointCount, 0.0);  // geometry only: a constant field
  }
  std::string rest = request;
  if (rest.rfind("point:", 0) == 0) rest = rest.substr(6);
  const Choice c = resolve(fields, {}, rest, Kind::kPoint, Kind::kPoint, source);
  std::string name;
  auto out = extract(*c.field, c.part, pointCount, "point", request, source, name);
  if (chosenName) *chosenName = name;
  return out;
}

std::vector<double> cellToPointAverage(const std::vector<Tet>& tets,
                                       const std::vector<uint32_t>& tetCell,
                                       const std::vector<double>& cellValues, size_t pointCount) {
  std::vector<double> sum(pointCount, 0.0);
  std::vector<uint32_t> count(pointCount, 0);
  std::vector<uint32_t> lastCell(pointCount, std::numeric_limits<uint32_t>::max());
  // A cell's tets are consecutive, so "the last cell that added to this point" tells a
  // cell already counted at a point; cells arrive in ascending order, as VTK sums them.
  for (size_t t = 0; t < tets.size(); ++t) {
    const uint32_t c = cellOf(tetCell, t);
    for (const uint32_t v : tets[t]) {
      if (lastCell[v] == c) continue;
      lastCell[v] = c;
      sum[v] += cellValues[c];
      ++count[v];
    }
  }
  for (size_t v = 0; v < pointCount; ++v)
    if (count[v] > 0) sum[v] /= double(count[v]);
  return sum;
}

TetMesh meshFromArrays(MeshArrays arrays, const std::string& field, bool cellToPoint,
                       const std::string& source) {
  const size_t pointCount = arrays.points.size();
  if (!arrays.tetCell.empty() && arrays.tetCell.size() != arrays.tets.size())
    throw std::runtime_error(source + ": internal: tet-to-cell map of the wrong size");
  try {
    if (arrays.pointFields.empty() && arrays.cellFields.empty()) {
      if (!field.empty())
        throw std::runtime_error(source + ": no array '" + field +
                                 "' (the file has no point or cell arrays)");
      std::cerr << source
                << ": note: the file has no point or cell arrays; the scalar is 0 everywhere\n";
      return TetMesh(std::move(arrays.points), std::move(arrays.tets),
                     std::vector<double>(pointCount, 0.0), "zero");
    }
    std::optional<Kind> only;
    std::string rest = field;
    if (rest.rfind("point:", 0) == 0) {
      only = Kind::kPoint;
      rest = rest.substr(6);
    } else if (rest.rfind("cell:", 0) == 0) {
      only = Kind::kCell;
      rest = rest.substr(5);
    }
    const Kind preferred = cellToPoint ? Kind::kCell : Kind::kPoint;
    const Choice c = resolve(arrays.pointFields, arrays.cellFields, rest, only, preferred, source);
    std::string name;
    if (c.kind == Kind::kPoint) {
      auto values = extract(*c.field, c.part, pointCount, "point", field, source, name);
      return TetMesh(std::move(arrays.points), std::move(arrays.tets), std::move(values), name);
    }
    for (const uint32_t cell : arrays.tetCell)
      if (cell >= arrays.cellCount)
        throw std::runtime_error(source + ": internal: a tet of cell " + std::to_string(cell) +
                                 " of " + std::to_string(arrays.cellCount));
    if (arrays.tetCell.empty() && arrays.tets.size() != arrays.cellCount)
      throw std::runtime_error(source + ": internal: tets and cells differ");
    if (cellToPoint) {
      // As ParaView: the array's every component is converted, then the component or the
      // magnitude of the converted vectors is taken.
      const PointField& cellField = *c.field;
      const int nc = cellField.components;
      if (cellField.values.size() != arrays.cellCount * size_t(nc)) {
        std::ostringstream msg;
        msg << source << ": cell array '" << cellField.name << "' has " << cellField.values.size()
            << " values, expected " << arrays.cellCount * size_t(nc);
        throw std::runtime_error(msg.str());
      }
      PointField converted{cellField.name, nc, std::vector<double>(pointCount * size_t(nc))};
      std::vector<double> component(arrays.cellCount);
      for (int k = 0; k < nc; ++k) {
        for (size_t i = 0; i < arrays.cellCount; ++i) component[i] = cellField.values[i * nc + k];
        const auto averaged =
            cellToPointAverage(arrays.tets, arrays.tetCell, component, pointCount);
        for (size_t v = 0; v < pointCount; ++v) converted.values[v * nc + k] = averaged[v];
      }
      auto values = extract(converted, c.part, pointCount, "cell", field, source, name);
      return TetMesh(std::move(arrays.points), std::move(arrays.tets), std::move(values), name);
    }
    auto perCell = extract(*c.field, c.part, arrays.cellCount, "cell", field, source, name);
    std::vector<double> perTet(arrays.tets.size());
    for (size_t t = 0; t < perTet.size(); ++t) perTet[t] = perCell[cellOf(arrays.tetCell, t)];
    return TetMesh::withCellScalars(std::move(arrays.points), std::move(arrays.tets),
                                    std::move(perTet), name);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
}

}  // namespace tet
