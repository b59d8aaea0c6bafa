// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace tet {

/// One entry of an enum's name table. Every enum that users name (backends, integrators,
/// grid splits, raw types) has exactly one table, next to its declaration; parsing,
/// printing, --help texts and error messages are all derived from it.
template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// The value called `name` in `table`, or nullopt.
template <class E>
std::optional<E> parseEnum(std::span<const EnumName<E>> table, std::string_view name) {
  for (const auto& entry : table)
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

/// The name of `value` in `table` ("?" for a value missing from it, which is a bug).
template <class E>
const char* enumName(std::span<const EnumName<E>> table, E value) {
  for (const auto& entry : table)
    if (entry.value == value) return entry.name;
  return "?";
}

/// Every name of `table`, for help texts and errors: "a | b | c" with `last` = " | ", or
/// "a, b or c" with the defaults.
template <class E>
std::string enumChoices(std::span<const EnumName<E>> table, std::string_view separator = ", ",
                        std::string_view last = " or ") {
  std::string out;
  for (size_t i = 0; i < table.size(); ++i) {
    if (i > 0) out += (i + 1 == table.size()) ? last : separator;
    out += table[i].name;
  }
  return out;
}

}  // namespace tet
