// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/point_fields.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tet {

std::vector<double> selectField(const std::vector<PointField>& fields, const std::string& request,
                                size_t pointCount, const std::string& source,
                                std::string* chosenName) {
  if (fields.empty()) {
    if (!request.empty())
      throw std::runtime_error(source + ": no point array '" + request + "' (the file has none)");
    if (chosenName) *chosenName = "zero";
    return std::vector<double>(pointCount, 0.0);  // geometry only: a constant field
  }
  std::string name = request;
  std::string part;
  if (const size_t colon = request.rfind(':'); colon != std::string::npos) {
    name = request.substr(0, colon);
    part = request.substr(colon + 1);
  }
  const PointField* field = name.empty() ? &fields.front() : nullptr;
  for (const auto& f : fields)
    if (!field && f.name == name) field = &f;
  if (!field) {
    std::ostringstream msg;
    msg << source << ": no point array '" << name << "'; there are:";
    for (const auto& f : fields) msg << " '" << f.name << "'";
    throw std::runtime_error(msg.str());
  }
  if (field->values.size() != pointCount * size_t(field->components)) {
    std::ostringstream msg;
    msg << source << ": point array '" << field->name << "' has " << field->values.size()
        << " values, expected " << pointCount * size_t(field->components);
    throw std::runtime_error(msg.str());
  }
  const int nc = field->components;
  std::vector<double> out(pointCount);
  if (part.empty() || part == "mag") {
    for (size_t i = 0; i < pointCount; ++i) {
      if (nc == 1) {
        out[i] = field->values[i];
        continue;
      }
      double sum = 0.0;
      for (int c = 0; c < nc; ++c) sum += field->values[i * nc + c] * field->values[i * nc + c];
      out[i] = std::sqrt(sum);
    }
    if (chosenName) *chosenName = nc == 1 ? field->name : field->name + ":mag";
    return out;
  }
  int k = -1;
  auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), k);
  if (ec != std::errc() || p != part.data() + part.size() || k < 0 || k >= nc) {
    std::ostringstream msg;
    msg << source << ": '" << request << "': point array '" << field->name << "' has " << nc
        << " component(s); use NAME:0.." << nc - 1 << " or NAME:mag";
    throw std::runtime_error(msg.str());
  }
  for (size_t i = 0; i < pointCount; ++i) out[i] = field->values[i * nc + k];
  if (chosenName) *chosenName = field->name + ":" + part;
  return out;
}

}  // namespace tet
