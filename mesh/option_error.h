// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <stdexcept>
#include <string>

namespace tet {

/// A setting given to the library that is unknown or out of range. `option()` names the
/// setting in the library's own words — the keys of a scene file and the keyword arguments
/// of the Python module ("unit_distance", "quality") — and what() reads
/// "unit_distance: -1 must be positive". Front ends put their own name in front of
/// `message()` (the command line: "--unit-distance: -1 must be positive").
class OptionError : public std::invalid_argument {
 public:
  OptionError(std::string option, std::string message)
      : std::invalid_argument(option + ": " + message),
        m_option(std::move(option)),
        m_message(std::move(message)) {}
  const std::string& option() const { return m_option; }
  const std::string& message() const { return m_message; }

 private:
  std::string m_option;
  std::string m_message;
};

}  // namespace tet
