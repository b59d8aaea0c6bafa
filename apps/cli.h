// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <glm/glm.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tet::cli {

/// One option of a subcommand: `--name VALUE`, `--name=VALUE`, or a bare `--name` flag.
struct OptionSpec {
  std::string name;       ///< without the leading dashes
  std::string valueName;  ///< empty for a flag that takes no value
  std::string help;
  std::string defaultText;  ///< shown in --help; empty for none
};

/// Parsed arguments: option values by name, and positional arguments in order.
/// A value may start with '-' (`--target -10,-10,-10`): after an option that takes a
/// value, the next word is always its value.
class Args {
 public:
  /// Throws std::runtime_error on an unknown option or a missing value.
  Args(const std::vector<std::string>& words, const std::vector<OptionSpec>& specs,
       size_t maxPositional);

  bool has(const std::string& name) const { return m_values.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  const std::vector<std::string>& positional() const { return m_positional; }

  /// Typed accessors: throw std::runtime_error "--name: 'value' is not ..." on bad values.
  std::optional<double> getDouble(const std::string& name) const;
  std::optional<int> getInt(const std::string& name, int lo, int hi) const;
  std::optional<glm::dvec3> getVec3(const std::string& name) const;
  /// "WxH"
  std::optional<std::pair<int, int>> getSize(const std::string& name) const;
  /// "X,Y"
  std::optional<std::pair<int, int>> getPair(const std::string& name) const;

 private:
  std::map<std::string, std::string> m_values;
  std::vector<std::string> m_positional;
};

/// Parses a finite double; the whole text must be the number.
std::optional<double> parseDouble(const std::string& text);

/// A --help text: usage line, description, then every option with its default.
std::string helpText(const std::string& usage, const std::string& description,
                     const std::vector<OptionSpec>& specs);

}  // namespace tet::cli
