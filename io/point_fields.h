// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>
#include <vector>

namespace tet {

/// A named point array as files hold it: `components` values per point, interleaved.
struct PointField {
  std::string name;
  int components = 1;
  std::vector<double> values;  ///< pointCount · components
};

/// Picks the scalar of docs/conventions.md §8 `--field`: "" (the first array), "NAME" (a
/// 1-component array, or a vector array by magnitude), "NAME:mag" (magnitude), "NAME:K" (component
/// K). Throws std::runtime_error naming `source`, the request and the arrays there are.
std::vector<double> selectField(const std::vector<PointField>& fields, const std::string& request,
                                size_t pointCount, const std::string& source,
                                std::string* chosenName = nullptr);

}  // namespace tet
