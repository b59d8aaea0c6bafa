// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "mesh/option_error.h"
#include "tetrender/scene.h"

namespace tet {

/// The kinds of value a setting takes. Each front end reads its own syntax of a kind — the
/// command line and the viewer's queries text ("1,2,3"), scene files and the Python module
/// JSON values ([1, 2, 3]) — and then every front end checks and stores it by the same code.
enum class SettingKind {
  kNumber,   ///< a finite number: "0.5" / 0.5
  kInteger,  ///< a whole number: "8" / 8
  kVec3,     ///< three finite numbers: "1,2,3" / [1, 2, 3]
  kSize,     ///< an image size in pixels: "640x480" / [640, 480] or "640x480"
  kDims,     ///< grid points: "64x64x64" / [64, 64, 64] or "64x64x64"
  kChoice,   ///< one of the setting's names: "walk"
  kSwitch,   ///< on or off: a flag without value / true or false
  kText,     ///< text: a field name
  kPath,     ///< a file path, not empty (a scene file's are relative to its folder)
};

/// Where a setting can be given (a bit set).
enum SettingPlace : unsigned {
  kOnCommandLine = 1u << 0,  ///< `tetrender render`'s flags (and every subcommand that renders)
  kInSceneFile = 1u << 1,    ///< a scene file's keys
  kInViewer = 1u << 2,       ///< the viewer's per-request query parameters
  kInPython = 1u << 3,       ///< the Python module's keyword arguments
  kEverywhere = kOnCommandLine | kInSceneFile | kInViewer | kInPython,
};

/// A setting's value as read from a front end's syntax: bool (kSwitch), int64_t (kInteger),
/// double (kNumber), dvec3 (kVec3), a pair (kSize), three counts (kDims), text (kChoice,
/// kText, kPath).
using SettingValue = std::variant<bool, int64_t, double, glm::dvec3, std::pair<int64_t, int64_t>,
                                  std::array<int64_t, 3>, std::string>;

/// A value refused. option() is the setting's key; wrongKind() tells a value that is not of
/// the setting's kind at all (text where a number belongs; Python raises TypeError) from one
/// of the right kind but out of its range or not one of its choices (ValueError).
class SettingError : public OptionError {
 public:
  SettingError(std::string key, std::string message, bool wrongKind)
      : OptionError(std::move(key), std::move(message)), m_wrongKind(wrongKind) {}
  bool wrongKind() const { return m_wrongKind; }

 private:
  bool m_wrongKind;
};

/// One render setting: its key, kind, range, default and help, and how it is stored in a
/// SceneSpec. Every front end's spelling comes from the key: a scene file's key, the Python
/// keyword and the viewer's query parameter are the key itself ("unit_distance"), the flag
/// is "--" + key with '-' for '_' ("--unit-distance"; the switch `cull` is "--no-cull").
struct Setting {
  std::string_view key;
  SettingKind kind;
  unsigned places;               ///< SettingPlace bits
  std::string_view valueName;    ///< the value in --help ("U"); empty for a switch
  std::string_view help;
  std::string_view defaultText;  ///< the default as --help shows it; empty for none
  /// kNumber, kInteger: the range, ends included unless open; kSize, kDims: each count's.
  double lo = 0.0, hi = 0.0;
  bool loOpen = false, hiOpen = false;
  std::string_view unit;              ///< after a range in messages ("degrees")
  std::vector<std::string> choices;   ///< kChoice: the names, in the order help lists them
  bool reader = false;                ///< a mesh reader setting (MeshReadOptions)
  void (*store)(SceneSpec&, const SettingValue&) = nullptr;
  /// The value `spec` holds for it, when it holds one (for validateSceneSpec()).
  std::optional<SettingValue> (*held)(const SceneSpec&) = nullptr;

  /// The command-line flag, without dashes: "unit-distance", "no-cull".
  std::string flagName() const;
  /// The choices as a message lists them: "projection, bvh or walk".
  std::string choiceList(std::string_view separator = ", ", std::string_view last = " or ") const;
};

/// Every setting, in the order --help lists them.
const std::vector<Setting>& settings();

/// The setting with this key; nullptr when there is none.
const Setting* findSetting(std::string_view key);

/// The setting whose command-line flag (without dashes) this is; nullptr when none.
const Setting* findSettingByFlag(std::string_view flag);

/// Reads a value in the text syntax (command line, viewer query). Throws SettingError.
SettingValue settingFromText(const Setting& setting, const std::string& text);

/// Reads a value in the JSON syntax (scene file, Python). Throws SettingError.
SettingValue settingFromJson(const Setting& setting, const nlohmann::json& value);

/// Throws SettingError unless `value` lies in the setting's range (or is one of its
/// choices). The one place each range is stated.
void checkSetting(const Setting& setting, const SettingValue& value);

/// checkSetting(), then stores the value in `spec`.
void storeSetting(SceneSpec& spec, const Setting& setting, const SettingValue& value);

/// Every setting of a JSON object (the Python module's keywords, as a dict) stored over
/// `base`: each key must be a setting placed in `place`. Throws SettingError naming the key
/// (an unknown key is a wrong kind: Python's TypeError for an unexpected keyword).
SceneSpec sceneSpecFromJson(const nlohmann::json& object, SettingPlace place, SceneSpec base = {});

/// The reader settings of a JSON object (Python's read()): the same, for MeshReadOptions.
MeshReadOptions readOptionsFromJson(const nlohmann::json& object, MeshReadOptions base = {});

}  // namespace tet
